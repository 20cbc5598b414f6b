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
