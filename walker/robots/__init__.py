"""The robots walker can walk: one folder under ``models/`` each, with a ``robot.toml``.

``robot_names()`` lists them; ``find_description(name)`` reads one. A name that is not
there gets one line listing the installed robots.
"""

from __future__ import annotations

import os
from pathlib import Path

from walker.data import models_dir as shipped_models_dir
from walker.errors import DescriptionError
from walker.robots.description import RobotDescription, load_description

DEFAULT_ROBOT = "hrp2l"
"""The reference robot: the HRP-2L-like biped of the book's experiments."""


def models_dir() -> Path:
    """The shipped robots (:func:`walker.data.models_dir`), or ``$WALKER_MODELS`` when set."""
    env = os.environ.get("WALKER_MODELS")
    if env:
        return Path(env)
    return shipped_models_dir()


def robot_names() -> tuple[str, ...]:
    """The robots with a description under :func:`models_dir`, sorted."""
    root = models_dir()
    if not root.is_dir():
        return ()
    return tuple(sorted(p.parent.name for p in root.glob("*/robot.toml")))


def is_robot_path(name: str) -> bool:
    """Whether ``--robot`` names a folder (or its ``robot.toml``) rather than an installed
    robot: it holds a path separator, or ends in ``robot.toml``."""
    return "/" in name or os.sep in name or name.endswith("robot.toml")


def find_description(name: str) -> RobotDescription:
    """The description of the robot called ``name``, or of the robot folder (with a
    ``robot.toml``) at the path ``name`` (``./my_robot``, ``~/robots/biped/``).

    Raises:
        DescriptionError: No such robot (the message lists the installed ones), no
            ``robot.toml`` at the path, or an invalid description.
    """
    if is_robot_path(name):
        path = Path(name).expanduser()
        toml = path if path.name == "robot.toml" else path / "robot.toml"
        if not toml.is_file():
            raise DescriptionError(
                f"--robot {name}", None, f"no robot.toml at {toml} (a robot folder holds one)"
            )
        return load_description(toml)
    names = robot_names()
    if name not in names:
        raise DescriptionError(
            f"--robot {name}", None, f"no such robot; installed: {', '.join(names) or 'none'}"
        )
    return load_description(models_dir() / name / "robot.toml")


__all__ = [
    "DEFAULT_ROBOT",
    "RobotDescription",
    "find_description",
    "is_robot_path",
    "load_description",
    "models_dir",
    "robot_names",
]
