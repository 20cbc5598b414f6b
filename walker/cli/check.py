"""``walker check FILE...``: read files as a run would, and run nothing.

Each file is a scenario, a sweep, a robot description (a ``robot.toml`` or its folder)
or a drive script (``.json``); the kind is told from the name and content, or given
with ``--kind``. A scenario is read onto its robot (``--robot`` maps it onto another)
and its pushes checked against the model's bodies; a robot description's model is built
and checked; a sweep's every axis value is checked against its base. Exit 0 when every
file is valid; otherwise exit 2 with one line naming the first bad file and key.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from walker.cli.mujoco_import import import_mujoco
from walker.errors import EXIT_OK, ScenarioError

KINDS = ("scenario", "sweep", "robot", "script")
SWEEP_KEYS = ("base", "axis", "random_joystick", "set")
"""Top-level keys only a sweep file has."""


def kind_of(path: str) -> str:
    """What ``path`` holds: ``robot`` (a folder or a ``robot.toml``), ``script``
    (``.json``), ``sweep`` (a TOML file with a sweep's keys) or ``scenario``."""
    from walker.data import resolve
    from walker.tomlfile import MAX_BYTES, load_toml

    if os.path.isdir(path) or path.endswith("robot.toml"):
        return "robot"
    if path.endswith(".json"):
        return "script"
    resolved = resolve(path)
    try:
        with open(resolved, encoding="utf-8") as f:
            data = load_toml(f.read(MAX_BYTES + 1), resolved, ScenarioError)
    except (OSError, UnicodeDecodeError):
        return "scenario"  # the scenario reader names the problem
    return "sweep" if any(key in data for key in SWEEP_KEYS) else "scenario"


def check_file(path: str, kind: str, robot: str | None) -> str:
    """Read one file as a run would; return what was checked, for the summary line.

    Raises:
        WalkerError: The file is invalid (its subclass names the file and the key).
    """
    if kind == "robot":
        from walker.model import RobotModel
        from walker.robots import find_description, is_robot_path

        where = path if is_robot_path(path) else f"./{path}"  # a folder named like a robot
        model = RobotModel(robot=find_description(where))
        return f"robot {model.name}, {len(model.joint_names)} leg joints, model built"
    if kind == "script":
        from walker.frontends.drive.events import load_script

        return f"drive script, {len(load_script(path).events)} events"
    if kind == "sweep":
        from walker.frontends.sweep import load_sweep
        from walker.robots import find_description

        if robot is not None:
            find_description(robot)
        sweep = load_sweep(path)
        return f"sweep {sweep.name}, {len(sweep.cases)} cases"
    from walker.retarget import load_scenario_on

    target, scenario = load_scenario_on(path, robot)
    return f"scenario {scenario.name} on {target.name}"


def cmd_check(args: argparse.Namespace) -> int:
    import_mujoco()
    for path in args.files:
        kind = args.kind or kind_of(path)
        print(f"{Path(path)}: ok ({check_file(path, kind, args.robot)})")
    return EXIT_OK
