"""``walker drive``'s command: the scenario, the files, the sources, and the loop."""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from pathlib import Path

from walker.control.records import EndReason
from walker.errors import EXIT_OK, EXIT_SIGINT, EXIT_SIGTERM, ConfigError, WalkerError
from walker.frontends.drive.controls import ControlSettings
from walker.frontends.drive.events import CombinedSource, EventSource, KeyboardSource, load_script
from walker.frontends.drive.recorder import DriveOrigin
from walker.frontends.drive.session import DriveSession, TakeSummary, run_drive
from walker.frontends.outputs import check_output_path, default_log_path
from walker.frontends.signals import interruption
from walker.model import RobotModel
from walker.retarget import scenario_for_robot
from walker.scenario import Scenario, load_scenario

_EXIT = {EndReason.SIGINT: EXIT_SIGINT, EndReason.SIGTERM: EXIT_SIGTERM}
HEADLESS_TAIL_S = 1.0
"""A headless script runs this long past its last event unless told otherwise, s."""


HEADLESS_MAX_S = 3600.0
"""The longest headless drive, s (``--duration``)."""


def drive_scenario(path: str | None, robot: RobotModel, name: str) -> tuple[Scenario, DriveOrigin]:
    """The scenario a drive runs with, and its settings as the record writes them.

    Without a file: the defaults (``scenarios/README.md``), stabilizer on.
    """
    if path is None:
        scenario = Scenario(
            name=name, description="A live drive.", duration_s=3600.0, robot=robot.name
        )
        return scenario, DriveOrigin(name, None, robot=robot.name)
    # A scenario written for another robot: its walk mapped onto this one (its CoM
    # height), and the record written in this robot's terms.
    scenario = scenario_for_robot(load_scenario(path), robot)
    data = tomllib.loads(scenario.text)
    walk = {
        key: getattr(scenario.walk, key) if key == "com_height_m" else value
        for key, value in data.get("walk", {}).items()
    }
    origin = DriveOrigin(
        name, str(path), scenario.seed, walk, dict(data.get("stabilizer", {})), robot.name,
        data.get("terrain"),
    )  # fmt: skip
    return scenario, origin


def main_drive(args: argparse.Namespace, robot: RobotModel) -> int:
    """Run ``walker drive``; returns the exit code."""
    record = Path(args.record) if args.record is not None else None
    name = record.stem if record is not None else "drive"
    log = Path(args.log) if args.log is not None else default_log_path(name)
    check_output_path(log, "log")
    if record is not None:
        check_output_path(record, "record")
    screenshot = Path(args.screenshot) if args.screenshot is not None else None
    if screenshot is not None:
        check_output_path(screenshot, "screenshot")
    try:
        settings = ControlSettings(push_impulse_ns=args.push_impulse)
    except ConfigError as exc:
        raise WalkerError(f"--push-impulse: {exc}") from exc
    scenario, origin = drive_scenario(args.scenario, robot, name)
    robot = robot.with_terrain(scenario.terrain)  # the scenario's ground, if any
    script = load_script(args.script) if args.script is not None else None
    stabilizer = False if args.no_stabilizer else None
    session = DriveSession(scenario, robot, origin, log, record, settings, stabilizer)
    if args.headless:
        assert script is not None
        dt = session.sim.control_dt_s
        duration = args.duration
        if duration is not None and not 0.0 < duration <= HEADLESS_MAX_S:
            raise WalkerError(
                f"--duration {duration:g}: must be a number of seconds in (0, {HEADLESS_MAX_S:g}]"
            )
        if duration is None:
            duration = (script.last_period + 1) * dt + HEADLESS_TAIL_S
        with interruption() as interrupted:
            takes = run_drive(session, script, int(math.ceil(duration / dt - 1e-9)), interrupted)
        return _finish(takes)
    return _drive_live(args, session, script, screenshot)


def _drive_live(
    args: argparse.Namespace,
    session: DriveSession,
    script: EventSource | None,
    screenshot: Path | None,
) -> int:
    from walker.frontends.drive.viewer import drive_in_viewer

    keyboard = KeyboardSource()
    sources: list[EventSource] = [keyboard]
    gamepad = False
    if args.gamepad is not None:
        from walker.frontends.drive.gamepad import find_gamepad

        found = find_gamepad(args.gamepad)
        print(f"walker drive: {found.message}", file=sys.stderr)
        if found.source is not None:
            sources.append(found.source)
            gamepad = True
    if script is not None:
        sources.append(script)
    source = CombinedSource(sources)
    try:
        with interruption() as interrupted:
            takes = drive_in_viewer(
                session, source, keyboard.key_callback, duration_s=args.duration,
                screenshot=screenshot, gamepad=gamepad, interrupted=interrupted,
            )  # fmt: skip
    finally:
        source.close()
    if screenshot is not None:
        print(f"screenshot: {screenshot}")
    return _finish(takes)


def _finish(takes: list[TakeSummary]) -> int:
    for take in takes:
        print(take.line())
    last = takes[-1].end.reason if takes else EndReason.CLOSED
    return _EXIT.get(last, EXIT_OK)
