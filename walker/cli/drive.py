"""``walker drive [SCENARIO]``: walk the robot live in the MuJoCo viewer."""

from __future__ import annotations

import argparse
import os
import socket
from typing import Any

from walker.cli.mujoco_import import import_mujoco
from walker.errors import WalkerError


def _drive_robot(args: argparse.Namespace) -> Any:
    """The robot of ``walker drive``: ``--robot``, else the scenario's, else the HRP-2L."""
    from walker.model import RobotModel
    from walker.scenario import load_scenario

    name = args.robot
    if name is None and args.scenario is not None:
        name = load_scenario(args.scenario).robot
    return RobotModel(args.model, robot=name)


def x_display_answers(display: str, timeout_s: float = 2.0) -> bool:
    """Whether an X server accepts a connection at ``display`` (``:0``, ``host:1.0``),
    asked before GLFW, which would print a warning and leave MUJOCO_LOG.TXT behind."""
    host, _, rest = display.rpartition(":")
    number = rest.split(".")[0]
    if not number.isdigit():
        return False
    try:
        if host in ("", "unix"):
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
                s.settimeout(timeout_s)
                s.connect(f"/tmp/.X11-unix/X{number}")
        else:
            with socket.create_connection((host, 6000 + int(number)), timeout=timeout_s):
                pass
    except OSError:
        return False
    return True


def cmd_drive(args: argparse.Namespace) -> int:
    if args.headless and args.script is None:
        raise WalkerError("walker drive --headless needs --script EVENTS.json")
    if not args.headless and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise WalkerError(
            "walker drive opens a window and needs a display ($DISPLAY); without one, run "
            "it under xvfb-run, or replay a script with --headless --script EVENTS.json"
        )
    display = os.environ.get("DISPLAY", "")
    if (
        not args.headless
        and not os.environ.get("WAYLAND_DISPLAY")
        and not x_display_answers(display)
    ):
        raise WalkerError(
            f"DISPLAY={display}: no X server answers there; run walker drive under xvfb-run, "
            "or replay a script with --headless --script EVENTS.json"
        )
    import_mujoco()
    from walker.frontends.drive.main import main_drive

    robot = _drive_robot(args)
    return main_drive(args, robot)
