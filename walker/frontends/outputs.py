"""Where a front end writes its files, checked before any simulation runs."""

from __future__ import annotations

import os
from pathlib import Path

from walker.errors import LogError, WalkerError

LOG_DIRECTORY = "logs"
"""Run logs land here, under the current directory, unless a path is given."""


def default_log_path(name: str) -> Path:
    """``logs/<name>.mcap`` under the current directory (``logs/`` is created).

    Raises:
        LogError: ``logs/`` cannot be created.
    """
    directory = Path.cwd() / LOG_DIRECTORY
    try:
        directory.mkdir(exist_ok=True)
    except OSError as exc:
        raise LogError(f"{directory}: cannot create the log directory ({exc.strerror})") from exc
    return Path(LOG_DIRECTORY) / f"{name}.mcap"


def check_output_path(path: Path, what: str = "log") -> None:
    """Raise unless ``path`` can be created or overwritten.

    Args:
        path: The file to write.
        what: ``"log"``, ``"video"`` or ``"plot"``, for the message.

    Raises:
        LogError: For a log path: it is a directory, its directory is missing, or
            either is not writable.
        WalkerError: The same for any other output.
    """
    error = LogError if what == "log" else WalkerError
    if path.is_dir():
        raise error(f"{path}: is a directory; expected a {what} file path")
    directory = path.parent
    if directory.exists() and not directory.is_dir():
        raise error(f"{path}: {directory} is not a directory")
    if not directory.is_dir():
        raise error(f"{path}: {what} directory {directory} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise error(f"{path}: {what} file is not writable")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise error(f"{path}: {what} directory {directory} is not writable")
    _try_open(path, what, error)


def _try_open(path: Path, what: str, error: type[WalkerError]) -> None:
    """Open ``path`` for appending and close it (removing it if it was not there): the
    permission bits say nothing for root, or on a file system such as /proc."""
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise error(f"{path}: cannot write the {what} file ({exc.strerror})") from exc
    if not existed:
        path.unlink(missing_ok=True)


def check_output_dir(path: str | os.PathLike[str], what: str) -> Path:
    """Create the output folder ``path`` (and its parents) unless it exists, and check
    that files can be written in it.

    Raises:
        WalkerError: The path is empty, is not a folder, or cannot be created or
            written.
    """
    if not os.fspath(path):
        raise WalkerError(f"{what}: an empty path; give a folder")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise WalkerError(f"{out}: is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WalkerError(f"{out}: cannot create the {what} folder ({exc.strerror})") from exc
    _try_open(out / ".walker-write-check", f"{what} folder's", WalkerError)
    return out
