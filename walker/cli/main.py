"""The ``walker`` command's entry point: parse, dispatch, and map errors to exit codes."""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Sequence

from walker.cli.parser import build_parser
from walker.errors import EXIT_INTERNAL, EXIT_OK, EXIT_PLUGIN, EXIT_SIGINT, WalkerError


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: The arguments after the program name; ``sys.argv[1:]`` when ``None``.

    Returns:
        The exit code.
    """
    args = build_parser().parse_args(argv)
    debug = bool(getattr(args, "debug", False))
    try:
        return int(args.func(args))
    except BrokenPipeError:
        return _broken_pipe()
    except WalkerError as err:
        if debug:
            traceback.print_exc()
        message = " ".join(str(err).split())
        print(f"walker: error: {message}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("walker: interrupted", file=sys.stderr)
        return EXIT_SIGINT
    except Exception as exc:  # a bug in walker, or in a plugin: still one line, unless --debug
        if debug:
            traceback.print_exc()
        parts = [f"{type(exc).__name__}: {exc}", *getattr(exc, "__notes__", ())]
        message = " ".join("; ".join(parts).split())
        plugin = _plugin_of(exc)
        if plugin is not None:
            print(f"walker: error: the {plugin} raised {message} (--debug shows the "
                  "traceback)", file=sys.stderr)  # fmt: skip
            return EXIT_PLUGIN
        print(f"walker: internal error: {message} (--debug shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def _plugin_of(exc: BaseException) -> str | None:
    """The plugin whose code raised ``exc``, if any (walker's own code: ``None``)."""
    try:
        from walker.components.registry import plugin_in_traceback

        return plugin_in_traceback(exc.__traceback__)
    except Exception:  # the registry itself is not readable: walker's error, not theirs
        return None


def _broken_pipe() -> int:
    """The reader of stdout went away (``walker report LOG | head -1``): end quietly.

    Python would print a traceback, and another one when it flushes stdout at exit;
    point stdout at /dev/null instead, and exit 0: what was asked was done, and the
    reader chose to stop reading.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout has no file descriptor (a test's capture)
        pass
    return EXIT_OK
