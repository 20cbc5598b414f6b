"""Exception classes and the exit codes the command line maps them to.

Every error that a user can cause (a bad scenario, a bad log path, a model that
does not compile) is a :class:`WalkerError`; the CLI prints its one-line message
and exits with :attr:`WalkerError.exit_code`, without a traceback. Any other
exception is a bug in walker: the CLI prints it in one line too and exits with
:data:`EXIT_INTERNAL`.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_FAILED = 1  # an expectation failed or the robot fell
EXIT_BAD_INPUT = 2  # bad scenario, bad log path, bad log file, bad model
EXIT_INTERNAL = 3  # an unexpected exception: a bug in walker (the log is still closed)
EXIT_PLUGIN = 4  # an installed component (a plugin) failed to load or raised (the log is closed)
EXIT_SIGINT = 130  # 128 + SIGINT: Ctrl-C stopped the run (or the sweep)
EXIT_SIGTERM = 143  # 128 + SIGTERM: a scheduler, a CI timeout or `kill` stopped it
EXIT_BY_END_REASON = {"sigint": EXIT_SIGINT, "sigterm": EXIT_SIGTERM}
"""The exit code of a run (or a sweep) that a signal stopped, by its end reason."""


class WalkerError(Exception):
    """Base class of the errors walker reports to the user in one line."""

    exit_code = EXIT_BAD_INPUT


class FileKeyError(WalkerError):
    """A TOML file of walker's (a scenario, a robot description) at one dotted key.

    Args:
        path: The file.
        key: The dotted key at fault (``"walk.single_support_s"``), or ``None``
            when the whole file is at fault.
        message: What is wrong and what is allowed.
    """

    def __init__(self, path: str, key: str | None, message: str) -> None:
        self.path = str(path)
        self.key = key
        self.message = message
        where = f"{self.path}: {key}" if key else self.path
        super().__init__(f"{where}: {message}")


class ScenarioError(FileKeyError):
    """A scenario file is missing, malformed or holds an invalid value."""


class DescriptionError(FileKeyError):
    """A robot description (``models/<name>/robot.toml``) is missing or invalid, or
    names something its model lacks."""


class WalkParameterError(WalkerError, ValueError):
    """Walk parameters (sx, sy, stheta) beyond the robot's reach."""


class ConfigError(WalkerError, ValueError):
    """A configuration dataclass was built with an invalid value."""


class FieldError(ConfigError):
    """One field of a configuration dataclass holds an invalid value.

    Args:
        key: The field's name (the scenario parser prefixes its table: ``walk.dt_s``).
        message: What is wrong and what is allowed.
    """

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


class ModelError(WalkerError):
    """The MJCF model failed to compile or lacks a required element."""


class LogError(WalkerError):
    """A log path cannot be written, or a log file cannot be read back."""


class ActionError(WalkerError, ValueError):
    """The gymnasium environment received a NaN, infinite or misshaped action."""


class UnknownComponentError(ConfigError):
    """A component (stabilizer, pattern generator, push recovery) named in a scenario or
    on the command line is not installed; the message lists the installed ones."""


class PluginError(WalkerError):
    """An installed component of another package failed: its entry point does not load,
    or it raised. The message names the stage, the name and where it comes from."""

    exit_code = EXIT_PLUGIN
