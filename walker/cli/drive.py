"""``walker drive [SCENARIO]``: walk the robot live in the MuJoCo viewer."""

from __future__ import annotations

import argparse
import os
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


def cmd_drive(args: argparse.Namespace) -> int:
    if args.headless and args.script is None:
        raise WalkerError("walker drive --headless needs --script EVENTS.json")
    if not args.headless and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise WalkerError(
            "walker drive opens a window and needs a display ($DISPLAY); without one, run "
            "it under xvfb-run, or replay a script with --headless --script EVENTS.json"
        )
    import_mujoco()
    from walker.frontends.drive.main import main_drive

    robot = _drive_robot(args)
    return main_drive(args, robot)
