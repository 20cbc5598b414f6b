"""walker drive without a window: a scripted drive is logged, recorded, and replayed by
``walker run`` to the same states.

The script goes through the same :meth:`DriveSession.advance` as the keyboard and the
gamepad in the viewer (keys, a stick, buttons, pushes), unpaced.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from walker.cli import main
from walker.control.records import EndReason
from walker.frontends.drive.bindings import ABS_Y, BTN_TL, KEY_CODES
from walker.frontends.drive.controls import ControlSettings
from walker.frontends.drive.events import DriveEvent, EventKind, ScriptedSource
from walker.frontends.drive.main import drive_scenario
from walker.frontends.drive.recorder import period_stamp
from walker.frontends.drive.session import DriveSession, run_drive
from walker.frontends.run import run_scenario
from walker.logs.reader import read_log
from walker.scenario import command_at, load_scenario

pytestmark = pytest.mark.sim

SCENARIOS = Path(__file__).parents[2] / "scenarios"
STATE_TOLERANCE_M = 1e-9
"""Replayed against driven states (CoM, ZMP, soles), m: round-off only."""


def key(name: str, period: int) -> DriveEvent:
    return DriveEvent(EventKind.KEY, KEY_CODES[name], 1.0, period)


SCRIPT = [
    key("ENTER", 20), key("UP", 20), key("UP", 20),  # walk at 0.1 m
    key("LEFT", 400), key("LEFT", 400),  # turn left 10 deg a step
    key("8", 600),  # push forward along the heading
    DriveEvent(EventKind.AXIS, ABS_Y, -0.8, 800),  # the stick takes over: faster
    DriveEvent(EventKind.BUTTON, BTN_TL, 1.0, 1000),  # push left
    DriveEvent(EventKind.AXIS, ABS_Y, 0.0, 1100),  # stick back: slow down
    key("PAGE_UP", 1300),  # wider
    key("ENTER", 1500),  # stop
]  # fmt: skip
TICKS = 1800


def _session(robot, tmp_path: Path, name: str = "drive", **kwargs) -> DriveSession:
    scenario, origin = drive_scenario(str(SCENARIOS / "forward.toml"), robot, name)
    return DriveSession(
        scenario, robot, origin, tmp_path / f"{name}.mcap", tmp_path / f"{name}.toml", **kwargs
    )


def _states(path: Path) -> dict[str, np.ndarray]:
    states = read_log(path).states
    return {
        "t": np.array([s["t"] for s in states]),
        "com": np.array([s["com"] for s in states]),
        "zmp_planned": np.array([s["zmp_planned"] for s in states]),
        "zmp_command": np.array([s["zmp_command"] for s in states]),
        "soles": np.array([s["feet"][side]["pos"] for s in states for side in ("left", "right")]),
    }


def test_a_recorded_drive_replays_to_the_same_states(robot, tmp_path: Path) -> None:
    session = _session(robot, tmp_path)
    takes = run_drive(session, ScriptedSource(SCRIPT), TICKS)
    assert len(takes) == 1 and takes[0].end.reason is EndReason.CLOSED
    take = takes[0]
    assert take.periods == TICKS and take.pushes == 2 and take.commands > 5

    scenario = load_scenario(tmp_path / "drive.toml", robot.body_names)
    assert scenario.duration_s == pytest.approx(TICKS * 0.005)
    assert [e.key for e in scenario.expect] == ["no_fall"]
    assert len(scenario.pushes) == 2
    assert scenario.walk == session.scenario.walk
    # Each command takes effect at the very period it took effect at in the drive.
    for recorded in session.recorder.commands:
        assert command_at(scenario, recorded.t_s) == recorded.params

    result = run_scenario(scenario, robot=robot, log_path=tmp_path / "replay.mcap")
    assert result.end_reason == "completed" and result.passed
    driven, replayed = _states(tmp_path / "drive.mcap"), _states(tmp_path / "replay.mcap")
    assert len(driven["t"]) == len(replayed["t"]) == TICKS
    for name, values in driven.items():
        assert np.abs(values - replayed[name]).max() <= STATE_TOLERANCE_M, name
    # The drive walked, turned and was pushed: there is something to reproduce.
    assert np.ptp(driven["com"][:, 0]) > 0.5
    events = read_log(tmp_path / "drive.mcap").events
    assert [e["kind"] for e in events].count("push") == 2
    assert events[-1]["kind"] == "end" and events[-1]["detail"] == "closed"


def test_a_fall_is_recorded_as_a_failing_check(robot, tmp_path: Path) -> None:
    settings = ControlSettings(push_impulse_ns=150.0)
    session = _session(robot, tmp_path, "fall", settings=settings)
    takes = run_drive(session, ScriptedSource([key("9", 100)]), 1200)
    assert takes[0].end.fell
    text = (tmp_path / "fall.toml").read_text()
    assert "no_fall = true" in text and "# The drive fell at" in text
    # The record is a check that fails until the robot survives it: exit 1.
    code = main(["run", str(tmp_path / "fall.toml"), "--log", str(tmp_path / "again.mcap")])
    assert code == 1


def test_pause_steps_nothing_and_reset_starts_a_new_take(robot, tmp_path: Path) -> None:
    session = _session(robot, tmp_path)
    script = [key("ENTER", 0), key("SPACE", 50), key("SPACE", 150), key("HOME", 300)]
    takes = run_drive(session, ScriptedSource(script), 400)
    assert [t.end.reason for t in takes] == [EndReason.RESET, EndReason.CLOSED]
    assert takes[0].periods == 300 - 100  # 100 ticks paused
    assert takes[1].periods == 100
    assert takes[1].log == tmp_path / "drive-2.mcap"
    assert takes[1].record == tmp_path / "drive-2.toml"
    for take in takes:
        assert read_log(take.log).events[-1]["kind"] == "end"
        assert take.record is not None
        load_scenario(take.record, robot.body_names)


def test_an_interrupted_drive_keeps_everything_up_to_then(robot, tmp_path: Path) -> None:
    session = _session(robot, tmp_path)
    calls = iter(range(10**6))
    takes = run_drive(
        session,
        ScriptedSource([key("ENTER", 0), key("UP", 0), key("7", 200)]),
        10_000,
        interrupted=lambda: EndReason.SIGTERM if next(calls) == 500 else None,
    )
    assert takes[0].end.reason is EndReason.SIGTERM and takes[0].periods == 500
    log = read_log(tmp_path / "drive.mcap")
    assert not log.truncated and log.events[-1]["detail"] == "sigterm"
    scenario = load_scenario(tmp_path / "drive.toml", robot.body_names)
    assert len(scenario.commands) == 1 and len(scenario.pushes) == 1
    assert scenario.duration_s == pytest.approx(2.5)


def test_period_stamp_is_the_shortest_decimal_of_the_period() -> None:
    assert period_stamp(1.23, 1.2350000000000003, 3) == 1.235
    assert period_stamp(1.23, 1.2349999999999999, 3) == 1.234
    assert period_stamp(-math.inf, 0.0, 3) == 0.0
    t_prev, t = 0.1 + 0.2, 0.1 + 0.2 + 0.005
    stamp = period_stamp(t_prev, t, 3)
    assert t_prev < stamp <= t


def test_walker_drive_headless_cli(robot, tmp_path: Path, capsys) -> None:
    script = tmp_path / "script.json"
    script.write_text('[{"period": 0, "kind": "key", "code": "ENTER"},'
                      ' {"period": 0, "kind": "key", "code": "UP"}]')  # fmt: skip
    record, log = tmp_path / "cli.toml", tmp_path / "cli.mcap"
    argv = ["drive", str(SCENARIOS / "forward.toml"), "--headless", "--script", str(script),
            "--duration", "2", "--record", str(record), "--log", str(log)]  # fmt: skip
    assert main(argv) == 0
    assert "take 1: closed at 2.00 s" in capsys.readouterr().out
    assert load_scenario(record).commands[0].params.sx_m == 0.05
    assert main(["drive", "--headless"]) == 2  # needs a script


def test_a_drive_on_terrain_climbs_it_and_its_record_replays_on_it(robot, tmp_path: Path) -> None:
    """Driven from a terrain scenario, the model has the terrain, the walk climbs the
    stairs on fitted landings, and the record carries the [terrain] table so that
    ``walker run`` replays the drive on the same ground to the same states."""
    scenario, origin = drive_scenario(
        str(SCENARIOS / "terrain" / "stairs_fitted.toml"), robot, "up"
    )
    on_stairs = robot.with_terrain(scenario.terrain)
    assert on_stairs.model.ngeom > robot.model.ngeom
    session = DriveSession(scenario, on_stairs, origin, tmp_path / "up.mcap", tmp_path / "up.toml")
    script = [key("ENTER", 0), *(key("UP", 0) for _ in range(4))]  # 0.2 m a step
    ticks = 1600  # 8 s: up the four risers
    takes = run_drive(session, ScriptedSource(script), ticks)
    assert not takes[0].end.fell
    recorded = load_scenario(tmp_path / "up.toml")
    assert recorded.terrain == scenario.terrain
    states = _states(tmp_path / "up.mcap")
    assert states["soles"][:, 2].max() > 0.35  # a sole on the fourth tread (0.4 m)
    result = run_scenario(
        recorded, robot=robot.with_terrain(recorded.terrain), log_path=tmp_path / "again.mcap"
    )
    assert result.end_reason == "completed"
    replayed = _states(tmp_path / "again.mcap")
    for name, values in states.items():
        assert np.abs(values - replayed[name]).max() <= STATE_TOLERANCE_M, name


def test_the_overlay_says_when_the_scenarios_max_steps_are_taken(robot, tmp_path: Path) -> None:
    from walker.frontends.drive.overlay import Pacing, status_text

    session = _session(robot, tmp_path, "limited")
    session.sim.planner.max_steps = 2
    source = ScriptedSource([key("ENTER", 5), key("UP", 5)])
    seen = []
    for tick in range(700):
        session.advance(source.poll(tick))
        seen.append(status_text(session, Pacing())[1].splitlines())
    session.close()
    texts = [" ".join(lines) for lines in seen]
    assert any("walking (step 1 of 2)" in t for t in texts)
    assert "the scenario's max_steps (2) are taken" in texts[-1]


def test_a_push_is_drawn_as_an_arrow_into_the_pushed_body(robot, tmp_path: Path) -> None:
    import mujoco

    from walker.frontends.drive.viewer import active_pushes, draw_markers

    session = _session(robot, tmp_path, "arrow")
    source = ScriptedSource([key("8", 40)])  # a push along the heading (+x) at period 40
    for tick in range(45):
        session.advance(source.poll(tick))
    (push,) = active_pushes(session)
    scene = mujoco.MjvScene(robot.model, maxgeom=200)
    draw_markers(scene, session)
    kinds = [scene.geoms[i].type for i in range(scene.ngeom)]
    assert mujoco.mjtGeom.mjGEOM_ARROW in kinds
    arrow = scene.geoms[kinds.index(mujoco.mjtGeom.mjGEOM_ARROW)]
    pelvis = session.sim.data.xpos[robot.model.body(push.body).id]
    # It starts 1 mm a newton behind the body, against the force, and ends at the body.
    start = pelvis - 1e-3 * np.asarray(push.force_n)
    np.testing.assert_allclose(np.asarray(arrow.pos), start, atol=1e-5)
    assert push.force_n[0] > 0
    session.close()
