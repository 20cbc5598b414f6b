"""The robots and scenarios shipped with walker, found where the package is installed.

``models/`` holds one folder per robot (a ``robot.toml`` and what it points to);
``scenarios/`` the shipped scenarios, with ``terrain/`` and ``sweeps/`` below it. Both
travel in the wheel as package data, so an installed walker walks without a checkout:
``walker run forward`` and ``walker run terrain/stairs_known`` name shipped scenarios,
and a path to a file works as well. A checkout's top-level ``models`` and ``scenarios``
are links to these folders.

The folders are read in place (:func:`importlib.resources.files` of a package installed
as files, not from a zip archive).
"""

from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path, PurePosixPath


def data_dir() -> Path:
    """This package's folder."""
    return Path(str(files(__name__)))


def models_dir() -> Path:
    """The shipped robots' folder."""
    return data_dir() / "models"


def scenarios_dir() -> Path:
    """The shipped scenarios' folder."""
    return data_dir() / "scenarios"


def shipped_names(under: str = "") -> tuple[str, ...]:
    """The shipped ``.toml`` files below ``scenarios/<under>``, named as
    :func:`resolve` takes them (``"forward"``, ``"terrain/stairs_known"``), sorted."""
    root = scenarios_dir()
    base = root / under if under else root
    names = (p.relative_to(root).with_suffix("").as_posix() for p in base.rglob("*.toml"))
    return tuple(sorted(names))


def resolve(arg: str | os.PathLike[str]) -> str:
    """A file the user named: the path itself when it exists, else the shipped file of
    that name (with or without ``.toml``), else the argument unchanged, for the reader
    to report as missing.

    A name is looked up only when it is a plain relative name: no ``..``, not absolute.
    """
    path = os.fspath(arg)
    if os.path.exists(path) or not path:
        return path
    name = PurePosixPath(path)
    if name.is_absolute() or ".." in name.parts:
        return path
    candidate = scenarios_dir() / name.with_suffix(".toml")
    return str(candidate) if candidate.is_file() else path


__all__ = ["data_dir", "models_dir", "resolve", "scenarios_dir", "shipped_names"]
