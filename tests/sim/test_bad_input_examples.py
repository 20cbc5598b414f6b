"""The bad inputs a careless user tries, each refused with exit 2 and one line that names
the file (or the argument) and the key, before any simulation runs; and a damaged log
reported up to its damage with exit 1."""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from walker.cli.main import main
from walker.data import models_dir, scenarios_dir
from walker.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK

pytestmark = pytest.mark.sim

FORWARD = (scenarios_dir() / "forward.toml").read_text()
PUSHED = (scenarios_dir() / "push_forward.toml").read_text()


def _one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], code: int = EXIT_BAD_INPUT
) -> str:
    capsys.readouterr()
    try:
        got = main(argv)
    except SystemExit as exc:
        got = int(exc.code or 0)
    err = capsys.readouterr().err.strip().splitlines()
    assert got == code, f"{argv}: exit {got}: {err}"
    assert len(err) == 1, err
    return err[0]


def _write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


SCENARIO_CASES: dict[str, tuple[Callable[[str], str], str]] = {
    "deep nesting": (lambda t: "deep = " + "[" * 3000 + "]" * 3000 + "\n" + t,
                     "nested more than 16 tables or arrays deep"),
    "a 400-digit integer": (lambda t: t.replace("duration_s = 12.0", "duration_s = " + "9" * 400),
                            "duration_s: integer beyond +-2^53"),
    "a 5000-digit integer": (lambda t: t.replace("duration_s = 12.0", "duration_s = " + "9" * 5000),
                             "a number too long to read"),
    "a NUL in the name": (lambda t: t.replace('name = "forward"', 'name = "a\\u0000b"'),
                          "name: names the default log"),
    "a 5000-character name": (lambda t: t.replace('name = "forward"', f'name = "{"x" * 5000}"'),
                              "name: names the default log"),
    "nan": (lambda t: t.replace("duration_s = 12.0", "duration_s = nan"),
            "duration_s: must be a finite number, got nan"),
    "a push on the world": (lambda t: PUSHED.replace('body = "pelvis"', 'body = "world"'),
                            "push[0].body: the world body cannot be pushed"),
    "stairs shorter than the sole": (
        lambda t: t + '\n[[terrain.feature]]\nkind = "stairs"\nstart_x_m = 0.8\nrise_m = 0.05\n'
        "run_m = 0.15\ncount = 2\nlanding_m = 0.5\nknown = true\n",
        "terrain.feature[0].run_m: got 0.15 m; a tread holds the whole sole: at least 0.24 m"),
    "a 20 m rough patch at 1 cm": (
        lambda t: t + '\n[[terrain.feature]]\nkind = "rough"\nstart_x_m = 0.8\nlength_m = 20.0\n'
        "width_m = 20.0\namplitude_m = 0.01\ncell_m = 0.01\n",
        "terrain.feature[0].cell_m: 2001 x 2001 grid nodes"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(SCENARIO_CASES))
def test_a_bad_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str) -> None:
    edit, message = SCENARIO_CASES[case]
    path = _write(tmp_path, "bad.toml", edit(FORWARD))
    for command in (["run", path], ["plan", path], ["check", path]):
        line = _one_line(capsys, command)
        assert line.startswith(f"walker: error: {path}: ") and message in line, line
    assert not (tmp_path / "logs").exists()


def _sweep(tmp_path: Path, body: str) -> str:
    shutil.copy(scenarios_dir() / "forward.toml", tmp_path / "forward.toml")
    return _write(tmp_path, "sweep.toml", 'base = "forward.toml"\n' + body)


def test_a_sweep_with_an_unknown_robot_is_refused_before_any_worker(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line(capsys, ["sweep", "sweeps/smoke", "--robot", "nope", "--out",
                              str(tmp_path / "out")])  # fmt: skip
    assert "--robot nope: no such robot; installed: g1, hrp2l, talos" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--out", ""], "--out: an empty path"),
        (["--out", "/proc/walker-sweep"], "/proc/walker-sweep: cannot create the --out folder"),
        (["--workers", "99999999999999999999"], "--workers 99999999999999999999: at most 1024"),
        (["--limit", "x"], "walker sweep: argument --limit: invalid int value: 'x'"),
    ],
)
def test_a_sweep_argument(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert message in _one_line(capsys, ["sweep", "sweeps/smoke", *argv])


def test_a_huge_random_campaign_is_refused_and_a_large_one_costs_its_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    huge = _sweep(tmp_path, "[random_joystick]\nruns = 1000000000\n")
    assert "random_joystick.runs: 1000000000 cases; a sweep holds at most 100000" in _one_line(
        capsys, ["sweep", huge]
    )
    large = _sweep(tmp_path, "[random_joystick]\nruns = 100000\nduration_s = 2.0\n"
                   "interval_s = [0.5, 1.0]\n")  # fmt: skip
    start = time.perf_counter()
    code = main(["sweep", large, "--limit", "0", "--out", str(tmp_path / "out")])
    assert code == EXIT_OK  # --limit 0: no case run, none failed
    assert time.perf_counter() - start < 30.0  # 100 000 cases, none built but the first
    assert json.loads((tmp_path / "out" / "sweep.json").read_text())["cases"] == 100_000


def test_a_video_path_that_cannot_be_written_is_refused_before_the_run(
    capsys: pytest.CaptureFixture[str],
) -> None:
    line = _one_line(capsys, ["run", "forward", "--video", "/proc/walker.mp4"])
    assert "/proc/walker.mp4: cannot write the video file" in line


@pytest.mark.parametrize(
    ("events", "message"),
    [
        ([{"period": -1, "kind": "key", "code": "UP"}], "[0].period: must be an integer"),
        ([{"period": 1.5, "kind": "key", "code": "UP"}], "[0].period: must be an integer"),
        ([{"period": 1, "kind": "key", "code": -5}], "[0].code: must be an integer in [0, 348]"),
        ([{"period": 1, "kind": "key", "code": 257.5}], "[0].code: must be an integer"),
        ([{"period": 1, "kind": "axis", "code": 0, "value": float("nan")}],
         "[0].value: must be a finite number, got nan"),
    ],
)  # fmt: skip
def test_a_bad_drive_script(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], events: list, message: str
) -> None:
    script = _write(tmp_path, "events.json", json.dumps(events))
    line = _one_line(capsys, ["drive", "--headless", "--script", script,
                              "--log", str(tmp_path / "d.mcap")])  # fmt: skip
    assert line.startswith(f"walker: error: {script}: ") and message in line


@pytest.mark.parametrize("duration", ["nan", "inf", "-1", "0"])
def test_a_bad_headless_duration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], duration: str
) -> None:
    script = _write(tmp_path, "events.json", "[]")
    line = _one_line(capsys, ["drive", "--headless", "--script", script, "--duration", duration,
                              "--log", str(tmp_path / "d.mcap")])  # fmt: skip
    assert f"--duration {duration}" in line and "(0, 3600]" in line


def test_a_robot_folder_by_path_is_checked_and_walked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "mine"
    shutil.copytree(models_dir() / "hrp2l", folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text().replace('name = "hrp2l"', 'name = "mine"'))
    assert main(["check", str(folder)]) == EXIT_OK
    assert "robot mine, 12 leg joints" in capsys.readouterr().out
    assert main(["run", "push_standing", "--robot", f"{folder}/",
                 "--log", str(tmp_path / "m.mcap")]) == EXIT_OK  # fmt: skip
    toml.write_text(toml.read_text() + "\n[walk.stabilizer]\nbogus = 1\n")
    line = _one_line(capsys, ["run", "forward", "--robot", f"{folder}/"])
    assert line.startswith(f"walker: error: {toml.resolve()}: walk.stabilizer.bogus: unknown key")


def test_a_damaged_log_is_reported_up_to_its_damage(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "walk.mcap"
    assert main(["run", "push_standing", "--log", str(log)]) == EXIT_OK
    data = bytearray(log.read_bytes())
    magic_only = _write(tmp_path, "magic.mcap", "")
    Path(magic_only).write_bytes(bytes(data[:8]))
    line = _one_line(capsys, ["report", magic_only])
    assert "damaged MCAP file (cut short): nothing readable (8 bytes, no channel)" in line
    for k in range(len(data) // 3, len(data) // 3 + 40):  # garble a stretch of the chunks
        data[k] ^= 0x55
    flipped = tmp_path / "flipped.mcap"
    flipped.write_bytes(bytes(data))
    capsys.readouterr()
    assert main(["report", str(flipped)]) == EXIT_FAILED
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and f"walker: {flipped}: damaged at byte " in err
    assert "states before it" in err and "(damaged at byte" in out.splitlines()[0]
