"""Reliability: bad input, failing runs, divergence and determinism, through the CLI.

Every kind of bad input gives exactly one line on stderr (``walker: error: <file>:
<key>: <what is wrong and what is allowed>``), exit code 2 and no traceback; every way
a run can end leaves a log that reads to the end, whose last ``/walker/events`` message
says why. The CLI runs in-process (``walker.cli.main``) on tiny scenarios of a few
simulated seconds; signals are covered by ``tests/sim/test_cli.py``, in a subprocess.
See ``docs_exit_codes.md`` for the table this file checks.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from mcap.writer import Writer

from walker.cli import main
from walker.control.records import ControlPeriod as ControlRecord
from walker.control.simulation import WalkingSimulation
from walker.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERNAL, ActionError, ModelError
from walker.logs.reader import read_log
from walker.model import RobotModel, default_model_dir

pytestmark = pytest.mark.sim

FAST_FAILURE_S = 2.0  # a bad path is reported before the 30 s of standing would start
STAND_30S = 'name = "stand"\ndescription = "Stand still."\nduration_s = 30.0\n'
STAND_1S = 'name = "stand"\ndescription = "Stand still."\nduration_s = 1.0\n'
WALK_2S = """\
name = "walk"
description = "Two seconds of short forward steps."
duration_s = 2.0

[walk]
initial_double_support_s = 0.5

[[command]]
t_s = 0.0
sx_m = 0.1
"""
SHOVE = """\
name = "shove"
description = "A shove the stabilizer cannot absorb."
duration_s = 3.0

[[push]]
body = "pelvis"
force_n = [2000.0, 0.0, 0.0]
t_s = 0.5
duration_s = 0.3

[expect]
no_fall = true
"""
WALL_CLOCK_FIELDS = frozenset({"wall_time_s", "regeneration_ms_median"})
"""The ``walker run --json`` fields that measure wall-clock time, not the simulation."""


# ------------------------------------------------------------------------------ helpers


def cli(capsys: pytest.CaptureFixture[str], *args: object) -> tuple[int, str, str]:
    """Run ``walker ARGS`` in this process: (exit code, stdout, stderr)."""
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def error_line(code: int, err: str, *needles: str) -> str:
    """Check the one-line error contract and return the line."""
    assert code == EXIT_BAD_INPUT, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("walker: error: ")
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def count_steps(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """Count the control periods simulated while the test runs."""
    calls = {"n": 0}
    step = WalkingSimulation.step

    def counted(self: WalkingSimulation, command: Any) -> ControlRecord:
        calls["n"] += 1
        return step(self, command)

    monkeypatch.setattr(WalkingSimulation, "step", counted)
    return calls


def patch_step(
    monkeypatch: pytest.MonkeyPatch,
    after: int,
    action: Callable[[WalkingSimulation, ControlRecord | None], None],
    *,
    before_step: bool = False,
) -> None:
    """Call ``action`` at control period ``after`` (before or after the real step)."""
    calls = {"n": 0}
    step = WalkingSimulation.step

    def patched(self: WalkingSimulation, command: Any) -> ControlRecord:
        calls["n"] += 1
        if before_step and calls["n"] == after:
            action(self, None)
        record = step(self, command)
        if not before_step and calls["n"] == after:
            action(self, record)
        return record

    monkeypatch.setattr(WalkingSimulation, "step", patched)


# ------------------------------------------------------------------- bad scenario files

# Each case: (file text, or None for "no file" and "" for "a directory", the dotted key
# the message must name or None, fragments the message must hold: what is allowed).
BAD_SCENARIOS: dict[str, tuple[str | None, str | None, tuple[str, ...]]] = {
    "invalid_toml": ('name = "x"\nduration_s = = 3\n', None, ("invalid TOML", "line 2")),
    "unknown_key": (
        STAND_1S + "[walk]\nsingel_support_s = 0.7\n",
        "walk.singel_support_s",
        ("did you mean 'single_support_s'?", "allowed: single_support_s"),
    ),
    "wrong_type": (
        STAND_1S.replace("duration_s = 1.0", 'duration_s = "1.0"'),
        "duration_s",
        ("must be a number", "string '1.0'"),
    ),
    "missing_required": (
        STAND_1S.replace('description = "Stand still."\n', ""),
        "description",
        ("missing required key", "a string"),
    ),
    "zero_duration": (
        STAND_1S.replace("duration_s = 1.0", "duration_s = 0"),
        "duration_s",
        ("allowed (0, 3600] s",),
    ),
    "negative_duration": (
        STAND_1S.replace("duration_s = 1.0", "duration_s = -1.0"),
        "duration_s",
        ("got -1 s", "allowed (0, 3600] s"),
    ),
    "negative_single_support": (
        STAND_1S + "[walk]\nsingle_support_s = -0.7\n",
        "walk.single_support_s",
        ("allowed (0, 2] s",),
    ),
    "zero_push_duration": (
        STAND_1S + '[[push]]\nbody = "pelvis"\nforce_n = [0, 50, 0]\nt_s = 0.2\nduration_s = 0\n',
        "push[0].duration_s",
        ("allowed (0, 2] s",),
    ),
    "sx_beyond_reach": (
        STAND_1S + "[[command]]\nt_s = 0.0\nsx_m = 0.5\n",
        "command[0].sx_m",
        ("beyond the reach", "allowed [-0.2, 0.3] m"),
    ),
    "sy_beyond_reach": (
        STAND_1S + "[[command]]\nt_s = 0.0\nsy_m = 0.4\n",
        "command[0].sy_m",
        ("beyond the reach", "allowed [0.14, 0.3] m"),
    ),
    "stheta_beyond_reach": (
        STAND_1S + "[[command]]\nt_s = 0.0\nstheta_deg = 45\n",
        "command[0].stheta_deg",
        ("beyond the reach", "allowed +-30 deg"),
    ),
    "com_height_out_of_reach": (
        STAND_1S + "[walk]\ncom_height_m = 0.9\n",
        "walk.com_height_m",
        ("allowed [0.6, 0.76] m",),
    ),
    "double_support_longer_than_single": (
        STAND_1S + "[walk]\nsingle_support_s = 0.5\ndouble_support_s = 0.6\n",
        "walk.double_support_s",
        ("must be shorter than single_support_s = 0.5 s",),
    ),
    "push_on_unknown_body": (
        STAND_1S + '[[push]]\nbody = "torso"\nforce_n = [0, 50, 0]\nt_s = 0.2\nduration_s = 0.1\n',
        "push[0].body",
        ("no body 'torso' in the model", "allowed: pelvis", "left_foot"),
    ),
    "no_such_file": (None, None, ("no such file, nor a shipped scenario", "shipped: backward")),
    "directory": ("", None, ("is a directory", "scenario .toml file")),
}


def bad_scenario_path(tmp_path: Path, text: str | None) -> Path:
    path = tmp_path / "bad.toml"
    if text is None:
        return path
    if text == "":
        path.mkdir()
        return path
    return write(path, text)


@pytest.mark.parametrize("command", ["run", "plan"])
@pytest.mark.parametrize(
    ("text", "key", "fragments"), BAD_SCENARIOS.values(), ids=BAD_SCENARIOS.keys()
)
def test_bad_scenario_is_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    command: str,
    text: str | None,
    key: str | None,
    fragments: tuple[str, ...],
) -> None:
    path = bad_scenario_path(tmp_path, text)
    log = tmp_path / "run.mcap"
    args = ["run", path, "--log", log] if command == "run" else ["plan", path]
    code, out, err = cli(capsys, *args)
    where = f"{path}: {key}: " if key is not None else f"{path}: "
    error_line(code, err, where, *fragments)
    assert out == ""
    assert not log.exists()


@pytest.mark.parametrize("position", ["before", "after"])
def test_debug_shows_the_traceback(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, position: str
) -> None:
    path = write(tmp_path / "bad.toml", STAND_1S.replace("duration_s = 1.0", "duration_s = 0"))
    args = ["--debug", "plan", path] if position == "before" else ["plan", path, "--debug"]
    code, _, err = cli(capsys, *args)
    assert code == EXIT_BAD_INPUT
    assert "Traceback" in err and "ScenarioError" in err
    assert err.strip().splitlines()[-1].startswith(f"walker: error: {path}: duration_s: ")


# ------------------------------------------------------------------------------ log paths


def _unwritable_log(tmp_path: Path) -> Path:
    if os.geteuid() == 0:  # root writes into read-only directories, but not into /proc
        return Path("/proc/walker-reliability-test.mcap")
    directory = tmp_path / "read_only"
    directory.mkdir()
    directory.chmod(0o500)
    return directory / "run.mcap"


BAD_LOGS: dict[str, tuple[Callable[[Path], Path], str]] = {
    "missing_dir": (lambda tmp: tmp / "no" / "such" / "run.mcap", "does not exist"),
    "is_a_directory": (lambda tmp: tmp, "is a directory"),
    "not_writable": (_unwritable_log, "writ"),
    "parent_is_a_file": (lambda tmp: write(tmp / "file", "") / "run.mcap", "is not a directory"),
}


@pytest.mark.parametrize(("make_log", "fragment"), BAD_LOGS.values(), ids=BAD_LOGS.keys())
def test_bad_log_path_is_reported_before_simulating(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    count_steps: dict[str, int],
    make_log: Callable[[Path], Path],
    fragment: str,
) -> None:
    scenario = write(tmp_path / "stand.toml", STAND_30S)
    log = make_log(tmp_path)
    start = time.perf_counter()
    code, out, err = cli(capsys, "run", scenario, "--log", log)
    elapsed_s = time.perf_counter() - start
    error_line(code, err, str(log), fragment)
    assert out == ""
    assert count_steps["n"] == 0
    assert elapsed_s < FAST_FAILURE_S
    assert not log.is_file()


def test_default_log_directory_that_cannot_be_created(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    count_steps: dict[str, int],
) -> None:
    scenario = write(tmp_path / "stand.toml", STAND_30S)
    write(tmp_path / "logs", "a file where the logs directory should go\n")
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(capsys, "run", scenario)
    error_line(code, err, "logs", "cannot create the log directory")
    assert count_steps["n"] == 0


# -------------------------------------------------------------------------- walker report


@pytest.fixture(scope="module")
def short_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The log of a real 1 s standing run."""
    directory = tmp_path_factory.mktemp("short_log")
    scenario = write(directory / "stand.toml", STAND_1S)
    assert main(["run", str(scenario), "--log", str(directory / "stand.mcap")]) == 0
    return directory / "stand.mcap"


def _foreign_mcap(path: Path) -> Path:
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema = writer.register_schema(name="Chatter", encoding="jsonschema", data=b"{}")
        channel = writer.register_channel("/chatter", message_encoding="json", schema_id=schema)
        writer.add_message(channel, log_time=0, data=b'{"text": "hi"}', publish_time=0)
        writer.finish()
    return path


def _cut(source: Path, path: Path, size: int) -> Path:
    shutil.copyfile(source, path)
    with open(path, "r+b") as stream:
        stream.truncate(size)
    return path


def _junk_after_magic(tmp_path: Path) -> Path:
    path = tmp_path / "junk.mcap"
    path.write_bytes(b"\x89MCAP0\r\n" + b"junk " * 50)
    return path


BAD_REPORTS: dict[str, tuple[Callable[[Path, Path], Path], str]] = {
    "not_mcap": (lambda tmp, log: write(tmp / "notes.mcap", "not a log\n"), "not an MCAP file"),
    "empty": (lambda tmp, log: write(tmp / "empty.mcap", ""), "not an MCAP file"),
    "directory": (lambda tmp, log: tmp, "is a directory"),
    "missing": (lambda tmp, log: tmp / "missing.mcap", "no such log file"),
    "no_walker_channels": (
        lambda tmp, log: _foreign_mcap(tmp / "foreign.mcap"),
        "not a walker log (no /walker/state channel)",
    ),
    "cut_before_any_state": (
        lambda tmp, log: _cut(log, tmp / "cut.mcap", 40),
        "damaged MCAP file",
    ),
    "damaged_after_the_magic": (lambda tmp, log: _junk_after_magic(tmp), "damaged MCAP file"),
}


@pytest.mark.parametrize(("make_file", "fragment"), BAD_REPORTS.values(), ids=BAD_REPORTS.keys())
def test_report_on_a_bad_file_is_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    short_log: Path,
    make_file: Callable[[Path, Path], Path],
    fragment: str,
) -> None:
    path = make_file(tmp_path, short_log)
    code, out, err = cli(capsys, "report", path, "--json")
    error_line(code, err, str(path), fragment)
    assert out == ""


def test_report_on_a_truncated_log_reports_what_it_holds(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, short_log: Path
) -> None:
    full = read_log(short_log)
    cut = _cut(short_log, tmp_path / "half.mcap", short_log.stat().st_size // 2)
    half = read_log(cut)
    assert half.truncated
    assert 0 < len(half.states) < len(full.states)
    assert half.states == full.states[: len(half.states)]

    code, out, err = cli(capsys, "report", cut, "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["truncated"] is True
    assert report["end_reason"] is None  # the end event was in the part cut off
    assert report["sim_time_s"] == pytest.approx(half.states[-1]["t"])

    code, out, err = cli(capsys, "report", cut)
    assert code == 0, err
    assert out.splitlines()[0] == f"{cut} (truncated)"

    code, out, _ = cli(capsys, "report", short_log, "--json")
    assert code == 0 and json.loads(out)["truncated"] is False


# ---------------------------------------------------------------------------- gymnasium


def test_env_rejects_bad_actions_and_keeps_going() -> None:
    from walker.frontends.env import HRP2LWalkEnv

    env = HRP2LWalkEnv()
    env.reset(seed=0)
    for shape in ((2,), (1, 3), (), (12,)):
        with pytest.raises(ActionError, match=r"shape .*; expected \(3,\)"):
            env.step(np.zeros(shape))
    with pytest.raises(ActionError, match="numeric"):
        env.step(["a", "b", "c"])
    # A rejected action does not advance the simulation.
    assert env.sim.time_s == 0.0
    obs, *_ = env.step(np.zeros(3, dtype=np.float32))
    assert np.all(np.isfinite(obs))
    env.close()

    residual = HRP2LWalkEnv(action_mode="joint_residual")
    residual.reset(seed=0)
    for bad in (math.nan, math.inf, -math.inf):
        action = np.zeros(12)
        action[5] = bad  # a single bad joint
        with pytest.raises(ActionError, match="NaN or inf"):
            residual.step(action)
    residual.close()


# --------------------------------------------------------------------------------- model


def _model_copy(tmp_path: Path) -> Path:
    directory = tmp_path / "hrp2l"
    shutil.copytree(default_model_dir(), directory)
    return directory


def _break_first_joint_range(robot_xml: Path) -> int:
    """Misspell ``range`` on the first joint that has one; return its line number."""
    lines = robot_xml.read_text(encoding="utf-8").splitlines(keepends=True)
    for i, line in enumerate(lines):
        if "<joint" in line and 'range="' in line:
            lines[i] = line.replace('range="', 'rnge="', 1)
            robot_xml.write_text("".join(lines), encoding="utf-8")
            return i + 1
    raise AssertionError("no joint with a range in the model")


def test_model_that_fails_to_compile_names_the_file_and_line(tmp_path: Path) -> None:
    directory = _model_copy(tmp_path)
    line = _break_first_joint_range(directory / "hrp2l.xml")
    with pytest.raises(ModelError) as info:
        RobotModel(directory / "scene.xml")
    message = str(info.value)
    assert message.startswith(
        f"{directory / 'hrp2l.xml'} (included from {directory / 'scene.xml'})"
    )
    assert "unrecognized attribute: 'rnge'" in message  # MuJoCo's own words
    assert f"line {line}" in message
    assert "\n" not in message


def test_model_error_in_the_scene_itself(tmp_path: Path) -> None:
    directory = _model_copy(tmp_path)
    scene = directory / "scene.xml"
    scene.write_text(scene.read_text(encoding="utf-8").replace("<worldbody>", "<worldbody x='1'>"))
    with pytest.raises(ModelError, match=r"scene\.xml: MuJoCo could not compile") as info:
        RobotModel(scene)
    assert "unrecognized attribute: 'x'" in str(info.value)
    assert "included from" not in str(info.value)


def test_model_lacking_a_sensor_gets_the_builders(tmp_path: Path) -> None:
    """An MJCF without walker's F/T sensor: the builder adds it (by walker's name)."""
    directory = _model_copy(tmp_path)
    robot_xml = directory / "hrp2l.xml"
    text = robot_xml.read_text(encoding="utf-8")
    assert 'name="left_ankle_force"' in text
    robot_xml.write_text(text.replace('name="left_ankle_force"', 'name="renamed"'))
    robot = RobotModel(directory / "scene.xml")
    m = robot.model
    added = m.sensor("left_ankle_force")
    assert m.sensor("renamed").id < added.id  # the source's own, then the builder's
    assert m.sensor_type[added.id] == mujoco.mjtSensor.mjSENS_FORCE
    assert int(m.sensor_objid[added.id]) == robot.ft_site["left"]


@pytest.mark.parametrize("command", ["run", "plan"])
def test_cli_model_option_reports_a_broken_model(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, command: str
) -> None:
    directory = _model_copy(tmp_path)
    _break_first_joint_range(directory / "hrp2l.xml")
    scenario = write(tmp_path / "stand.toml", STAND_1S)
    extra = ["--log", tmp_path / "run.mcap"] if command == "run" else []
    code, _, err = cli(capsys, command, scenario, "--model", directory / "scene.xml", *extra)
    error_line(code, err, str(directory / "hrp2l.xml"), "rnge")
    code, _, err = cli(capsys, command, scenario, "--model", directory, *extra)
    error_line(code, err, str(directory), "is a directory")


def test_cli_model_option_runs_a_copy_and_checks_its_timestep(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    directory = _model_copy(tmp_path)
    scene = directory / "scene.xml"
    scenario = write(tmp_path / "stand.toml", STAND_1S)
    log = tmp_path / "run.mcap"
    code, out, err = cli(capsys, "run", scenario, "--model", scene, "--log", log, "--json")
    assert code == 0, err
    assert json.loads(out)["passed"]
    # A timestep that does not divide the 5 ms control period is the model's fault.
    robot_xml = directory / "hrp2l.xml"
    text = robot_xml.read_text(encoding="utf-8")
    assert re.search(r'timestep="[0-9.]+"', text)
    robot_xml.write_text(re.sub(r'timestep="[0-9.]+"', 'timestep="0.003"', text, count=1))
    code, _, err = cli(capsys, "run", scenario, "--model", scene, "--log", log)
    error_line(code, err, str(scene), "whole multiple of the physics timestep 0.003 s")


# ---------------------------------------------------------------------- failing runs


def test_fall_ends_the_run_cleanly(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    scenario = write(tmp_path / "shove.toml", SHOVE)
    log = tmp_path / "shove.mcap"
    code, out, err = cli(capsys, "run", scenario, "--log", log, "--json")
    assert code == EXIT_FAILED, err
    result = json.loads(out)
    assert result["fell"] is True and result["passed"] is False
    assert result["end_reason"] == "fall"
    assert result["sim_time_s"] < 3.0
    assert [e["passed"] for e in result["expectations"]] == [False]

    read = read_log(log)
    assert not read.truncated
    assert [e["kind"] for e in read.events[-2:]] == ["fall", "end"]
    assert read.events[-1]["detail"] == "fall"
    assert read.events[-1]["t"] >= read.states[-1]["t"]
    assert any(e["kind"] == "push" and "pelvis" in e["detail"] for e in read.events)

    code, out, _ = cli(capsys, "report", log, "--json")
    assert code == 0
    report = json.loads(out)
    assert report["fell"] is True and report["end_reason"] == "fall"


@pytest.mark.parametrize("debug", [False, True])
def test_exception_in_the_loop_is_exit_3_with_a_closed_log(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    debug: bool,
) -> None:
    def boom(sim: WalkingSimulation, record: ControlRecord | None) -> None:
        raise RuntimeError("boom in the loop")

    patch_step(monkeypatch, 20, boom, before_step=True)
    scenario = write(tmp_path / "stand.toml", STAND_1S)
    log = tmp_path / "err.mcap"
    code, out, err = cli(capsys, "run", scenario, "--log", log, "--json", *(["--debug"] * debug))
    assert code == EXIT_INTERNAL
    assert out == ""
    last = err.strip().splitlines()[-1]
    assert last.startswith("walker: internal error: RuntimeError: boom in the loop")
    assert str(log) in last
    if debug:
        assert "Traceback" in err
    else:
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    read = read_log(log)
    assert not read.truncated
    assert len(read.states) == 19
    assert read.events[-1]["kind"] == "end"
    assert read.events[-1]["detail"] == "error: boom in the loop"


def _nan_velocity(sim: WalkingSimulation, record: ControlRecord | None) -> None:
    sim.data.qvel[:] = math.nan  # MuJoCo warns (mjWARN_BADQVEL) and resets the data


def _nan_state(sim: WalkingSimulation, record: ControlRecord | None) -> None:
    assert record is not None
    record.p_world_com[0] = math.nan


DIVERGENCES = {
    "nan_velocity": (_nan_velocity, True, "mjWARN_BADQVEL x1 (Nan, Inf or huge value in QVEL"),
    "nan_state": (_nan_state, False, "the state became NaN"),
}


@pytest.mark.parametrize(
    ("action", "before_step", "detail"), DIVERGENCES.values(), ids=DIVERGENCES.keys()
)
def test_divergence_is_detected_and_ends_the_run_cleanly(
    capfd: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    action: Callable[[WalkingSimulation, ControlRecord | None], None],
    before_step: bool,
    detail: str,
) -> None:
    patch_step(monkeypatch, 50, action, before_step=before_step)
    monkeypatch.chdir(tmp_path)
    scenario = write(tmp_path / "stand.toml", STAND_1S)
    log = tmp_path / "diverged.mcap"
    code, out, err = cli(capfd, "run", scenario, "--log", log, "--json")
    assert code == EXIT_FAILED, err
    result = json.loads(out)
    assert result["end_reason"] == "divergence"
    assert result["fell"] is False and result["passed"] is False
    assert err == ""  # MuJoCo's warning goes into the log, not onto stderr (fd 2)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert mujoco.get_mju_user_warning() is None  # the handler was put back

    read = read_log(log)
    assert not read.truncated
    assert [e["kind"] for e in read.events[-2:]] == ["divergence", "end"]
    assert detail in read.events[-2]["detail"]
    assert read.events[-1]["detail"] == "divergence"
    times = [e["t"] for e in read.events]
    assert times == sorted(times)  # the end is not stamped with MuJoCo's reset clock
    assert read.events[-1]["t"] >= read.states[-1]["t"]


# --------------------------------------------------------------------------- determinism


def test_same_scenario_gives_identical_states_and_json(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    scenario = write(tmp_path / "walk.toml", WALK_2S)
    results, logs = [], []
    for i in range(2):
        log = tmp_path / f"walk{i}.mcap"
        code, out, err = cli(capsys, "run", scenario, "--log", log, "--json")
        assert code == 0, err
        results.append(json.loads(out))
        logs.append(read_log(log))
    # A fresh process too: nothing may hang on hash seeds or on state left in a module.
    log = tmp_path / "walk2.mcap"
    proc = subprocess.run(
        [sys.executable, "-m", "walker.cli", "run", str(scenario), "--log", str(log), "--json"],
        capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONHASHSEED": "7"},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    results.append(json.loads(proc.stdout))
    logs.append(read_log(log))

    first = logs[0]
    assert first.states and results[0]["steps"] >= 1  # the robot walked
    for other in logs[1:]:
        assert other.states == first.states  # decoded records, compared exactly
        assert other.joints == first.joints
        assert [(e["t"], e["kind"]) for e in other.events] == [
            (e["t"], e["kind"]) for e in first.events
        ]
        # solve_ms is wall-clock time; the planned steps are not.
        assert [f["steps"] for f in other.footsteps] == [f["steps"] for f in first.footsteps]

    timing = {k for k in results[0] if "_ms" in k or k.startswith("wall")}
    assert timing == WALL_CLOCK_FIELDS  # keep the list in step with RunResult
    for other in results[1:]:
        assert other.keys() == results[0].keys()
        differing = {k for k in other if other[k] != results[0][k]}
        assert differing <= WALL_CLOCK_FIELDS | {"log"}, differing
