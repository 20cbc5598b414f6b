"""Bad input on every surface ends in a documented exit code and at most one line.

Property tests (hypothesis) over what a user hands walker: scenario files, recorded
drives (scenarios written by ``walker drive --record``), sweep files, robot
descriptions, drive scripts, command-line arguments, and logs cut short or with flipped
bits. Each example goes through the command line in this process
(:func:`walker.cli.main.main`): a file through ``walker check``, which reads it as a
run would and runs nothing; a log through ``walker report``. Every example must end in
exit 0 (valid), 1 (a log read up to its damage) or 2 (bad input), with nothing or one
``walker: ...`` line on stderr, and never an internal error (exit 3) or a traceback.

The inputs are mutations of the shipped files: one value replaced by a value of another
kind or range (huge integers, NaN, strings, nesting), a key renamed or dropped, or the
text cut short.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import string
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from walker.cli.main import main
from walker.data import models_dir, scenarios_dir
from walker.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK
from walker.scenario_toml import dump_scenario

pytestmark = pytest.mark.sim

EXAMPLES = int(os.environ.get("WALKER_PROPERTY_EXAMPLES", "40"))
"""Examples per surface; ``WALKER_PROPERTY_EXAMPLES=500`` runs a longer search."""
PROFILE = settings(
    max_examples=EXAMPLES, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)  # fmt: skip

# -------------------------------------------------------------------- strategies

LEAF = st.one_of(
    st.integers(min_value=-(2**80), max_value=2**80),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e6, max_value=1e6),
    st.text(alphabet=string.printable + "\x00é", max_size=12),
    st.booleans(),
    st.lists(st.floats(min_value=-10, max_value=10), max_size=4),
    st.integers(min_value=1, max_value=40).map(lambda n: _nested(n)),
    st.just([]),
    st.just({}),
)


def _nested(depth: int) -> Any:
    value: Any = 0
    for _ in range(depth):
        value = [value]
    return value


def _leaves(data: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in _leaves(v, (*path, k))] or [path]
    if isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        return [p for i, v in enumerate(data) for p in _leaves(v, (*path, i))]
    return [path]


def _set(data: Any, path: tuple[Any, ...], value: Any) -> None:
    for key in path[:-1]:
        data = data[key]
    data[path[-1]] = value


def _drop(data: Any, path: tuple[Any, ...]) -> None:
    for key in path[:-1]:
        data = data[key]
    del data[path[-1]]


@st.composite
def mutated_toml(draw: st.DrawFn, text: str) -> str:
    """The TOML ``text`` with one mutation: a value replaced, a key renamed or dropped,
    or the text cut short."""
    how = draw(st.sampled_from(["value", "value", "value", "rename", "drop", "cut", "deep"]))
    if how == "cut":
        return text[: draw(st.integers(min_value=0, max_value=len(text)))]
    if how == "deep":  # nesting deeper than any TOML writer here would write
        depth = draw(st.integers(min_value=10, max_value=5000))
        return f"deep = {'[' * depth}{']' * depth}\n" + text
    data = tomllib.loads(text)
    leaves = [p for p in _leaves(data) if p]
    path = draw(st.sampled_from(leaves))
    if how == "value":
        _set(data, path, draw(LEAF))
    elif how == "drop":
        _drop(data, path)
    else:
        parent: Any = data
        for key in path[:-1]:
            parent = parent[key]
        if not isinstance(path[-1], str):
            return text
        parent[path[-1] + draw(st.sampled_from(["_", "s", "x"]))] = parent.pop(path[-1])
    try:
        return dump_scenario(data)
    except (TypeError, ValueError):
        assume(False)
        raise AssertionError from None


# -------------------------------------------------------------------- the check


def _documented(capsys: pytest.CaptureFixture[str], argv: list[str], codes: tuple[int, ...]) -> int:
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse refused an argument
        code = int(exc.code or 0)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code in codes, f"{argv}: exit {code}: {err}"
    assert "internal error" not in err and "Traceback" not in err, err
    assert len(lines) <= 1, f"{argv}: {len(lines)} lines on stderr: {err}"
    if code == EXIT_BAD_INPUT:
        assert lines and lines[0].startswith("walker: error: "), err
    return code


SCENARIOS = ["forward", "push_forward", "terrain/stairs_known", "terrain/rough_unknown"]


@PROFILE
@given(data=st.data())
def test_scenario_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    data: Any,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the cwd
    name = data.draw(st.sampled_from(SCENARIOS))
    text = (scenarios_dir() / f"{name}.toml").read_text()
    path = tmp_path / "scenario.toml"
    path.write_text(data.draw(mutated_toml(text)), encoding="utf-8")
    _documented(capsys, ["check", "--kind", "scenario", str(path)], (EXIT_OK, EXIT_BAD_INPUT))


@pytest.fixture(scope="module")
def recorded_drive(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A drive recorded by ``walker drive --headless --record``: a scenario file."""
    root = tmp_path_factory.mktemp("drive")
    script = root / "events.json"
    script.write_text(json.dumps([
        {"period": 10, "kind": "key", "code": "ENTER"}, {"period": 60, "kind": "key", "code": "UP"},
        {"period": 200, "kind": "key", "code": "ENTER"},
    ]))  # fmt: skip
    record = root / "drive.toml"
    code = main(["drive", "--headless", "--script", str(script), "--record", str(record),
                 "--log", str(root / "drive.mcap"), "--duration", "1.5"])  # fmt: skip
    assert code == EXIT_OK and record.is_file()
    return record.read_text()


@PROFILE
@given(data=st.data())
def test_recorded_drives(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], recorded_drive: str, data: Any
) -> None:
    path = tmp_path / "drive.toml"
    path.write_text(data.draw(mutated_toml(recorded_drive)), encoding="utf-8")
    _documented(capsys, ["check", "--kind", "scenario", str(path)], (EXIT_OK, EXIT_BAD_INPUT))


@PROFILE
@given(data=st.data())
def test_sweep_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], data: Any) -> None:
    name = data.draw(st.sampled_from(["smoke", "push_table", "random_joystick"]))
    text = (scenarios_dir() / "sweeps" / f"{name}.toml").read_text()
    sweeps = tmp_path / "sweeps"
    sweeps.mkdir(exist_ok=True)
    for base in ("stroll", "forward"):
        shutil.copy(scenarios_dir() / f"{base}.toml", tmp_path / f"{base}.toml")
    path = sweeps / "sweep.toml"
    path.write_text(data.draw(mutated_toml(text)), encoding="utf-8")
    _documented(capsys, ["check", "--kind", "sweep", str(path)], (EXIT_OK, EXIT_BAD_INPUT))


@PROFILE
@given(data=st.data())
def test_robot_descriptions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    data: Any,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the cwd
    name = data.draw(st.sampled_from(["hrp2l", "g1"]))
    folder = tmp_path / name
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(models_dir() / name, folder)
    text = (folder / "robot.toml").read_text()
    (folder / "robot.toml").write_text(data.draw(mutated_toml(text)), encoding="utf-8")
    _documented(capsys, ["check", "--kind", "robot", str(folder)], (EXIT_OK, EXIT_BAD_INPUT))


EVENT = st.fixed_dictionaries(
    {"period": st.one_of(st.integers(-5, 10**7), st.floats(allow_nan=True), st.text(max_size=3)),
     "kind": st.one_of(st.sampled_from(["key", "button", "axis", "mouse"]), st.integers()),
     "code": st.one_of(st.integers(-300, 1000), st.floats(allow_nan=True),
                       st.sampled_from(["UP", "ENTER", "NOPE", ""]))},
    optional={"value": st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                                 st.text(max_size=3)),
              "extra": st.integers()},
)  # fmt: skip


@PROFILE
@given(
    events=st.one_of(
        st.lists(EVENT, max_size=4),
        st.just("not json"),
        st.just({"period": 1}),
        st.integers(min_value=1, max_value=5000).map(lambda n: "[" * n + "]" * n),
    )
)
def test_drive_scripts(tmp_path: Path, capsys: pytest.CaptureFixture[str], events: Any) -> None:
    path = tmp_path / "events.json"
    text = events if isinstance(events, str) else json.dumps(events)
    path.write_text(text, encoding="utf-8")
    _documented(capsys, ["check", "--kind", "script", str(path)], (EXIT_OK, EXIT_BAD_INPUT))


NUMBER_TEXT = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e30", "99999999999999999999", "x", ""]),
    st.integers(-(10**6), 10**6).map(str),
)


@PROFILE
@given(
    workers=NUMBER_TEXT, limit=st.sampled_from(["0", "-1", "x", "nan"]),
    robot=st.sampled_from(["hrp2l", "nope", "./nowhere", "", "../../etc"]),
    out=st.sampled_from(["", "/proc/walker", "sweep-out"]),
)  # fmt: skip
def test_sweep_arguments(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    workers: str, limit: str, robot: str, out: str,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "sweeps/smoke", "--workers", workers, "--limit", limit, "--robot", robot,
            "--out", out]  # fmt: skip
    # --limit 0: an accepted sweep runs no case and exits 0.
    _documented(capsys, argv, (EXIT_OK, EXIT_BAD_INPUT))


@PROFILE
@given(duration=NUMBER_TEXT, impulse=NUMBER_TEXT)
def test_drive_arguments(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], duration: str, impulse: str
) -> None:
    try:
        value = float(duration)
    except ValueError:
        value = math.nan
    assume(not value > 0.05)  # a valid duration would drive for that long
    script = tmp_path / "events.json"
    script.write_text("[]")
    argv = ["drive", "--headless", "--script", str(script), "--duration", duration,
            "--push-impulse", impulse, "--log", str(tmp_path / "d.mcap")]  # fmt: skip
    _documented(capsys, argv, (EXIT_OK, EXIT_BAD_INPUT))


@pytest.fixture(scope="module")
def log_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A closed log of a short run (a path: hypothesis would print bytes in full)."""
    path = tmp_path_factory.mktemp("log") / "walk.mcap"
    assert main(["run", "push_standing", "--log", str(path)]) in (EXIT_OK, EXIT_FAILED)
    return path


@PROFILE
@given(data=st.data())
def test_logs_cut_short_or_with_flipped_bits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], log_file: Path, data: Any
) -> None:
    damaged = bytearray(log_file.read_bytes())
    if data.draw(st.booleans()):
        damaged = damaged[: data.draw(st.integers(0, len(damaged) - 1))]
    else:
        for position in data.draw(st.lists(st.integers(0, len(damaged) - 1), min_size=1,
                                           max_size=8)):  # fmt: skip
            damaged[position] ^= 1 << data.draw(st.integers(0, 7))
    path = tmp_path / "damaged.mcap"
    path.write_bytes(bytes(damaged))
    _documented(capsys, ["report", str(path)], (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT))
