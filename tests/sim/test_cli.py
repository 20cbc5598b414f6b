"""The ``walker`` command line end to end: exit codes, JSON output, logs and signals.

Each test runs ``python -m walker.cli`` in a subprocess, as a user would. The runs are
short standing scenarios (a few seconds of simulated time), so the whole file stays
well under a minute.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import pytest

import walker
from walker.logs.reader import read_log

if TYPE_CHECKING:
    from walker.model import RobotModel

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
FORWARD = ROOT / "scenarios" / "forward.toml"
METRIC_TOL = 1e-9  # the run's and the report's metrics come from the same records
CORRECTION_RATIO = 10.0  # the multi-body correction must cut the RMS ZMP error tenfold
CORRECTION_RMS_MM = 2.0
SIGNAL_AFTER_S = 4.0  # wall time into the run before the signal is sent
RUN_TIMEOUT_S = 120.0
STAND_FOR_SIGNAL_S = 300.0  # simulated; the run is signalled a few seconds in

RUN_FIELDS = (
    "scenario", "passed", "fell", "end_reason", "sim_time_s", "wall_time_s",
    "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm", "ft_zmp_rms_mm",
    "distance_m", "distance_planned_m", "distance_error_ratio", "steps",
    "max_step_offset_m", "ik_error_max_mm", "regeneration_ms_median", "log",
    "expectations", "stabilizer", "warnings",
)  # fmt: skip
REPORTED_METRICS = (
    "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm", "ft_zmp_rms_mm",
    "distance_m", "distance_planned_m", "distance_error_ratio", "sim_time_s",
)  # fmt: skip
PLAN_FIELDS = (
    "steps", "samples", "solve_ms", "regeneration_ms", "correction", "correction_all",
    "footsteps", "adjustment_max_mm", "cart_table_3steps_us",
)  # fmt: skip


def standing_scenario(tmp_path: Path, duration_s: float, name: str = "stand") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f'name = "{name}"\ndescription = "Stand still."\nduration_s = {duration_s}\n',
        encoding="utf-8",
    )
    return path


def walker_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "walker.cli", *args],
        capture_output=True, text=True, timeout=RUN_TIMEOUT_S, cwd=cwd,
    )  # fmt: skip


def assert_one_error_line(proc: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("walker: error: ")
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in lines[0]


def test_version() -> None:
    proc = walker_cli("--version")
    assert proc.returncode == 0
    line = proc.stdout.strip()
    assert line.startswith(f"walker {walker.__version__} (mujoco {mujoco.__version__}, mink ")
    assert "example-robot-data " in line and len(proc.stdout.splitlines()) == 1


def test_help_lists_the_subcommands() -> None:
    proc = walker_cli("--help")
    assert proc.returncode == 0
    for command in ("run", "plan", "report"):
        assert command in proc.stdout


def test_plan_json_and_correction(tmp_path: Path) -> None:
    proc = walker_cli("plan", str(FORWARD), "--json", "--plot", str(tmp_path / "plan.png"))
    assert proc.returncode == 0, proc.stderr
    plan = json.loads(proc.stdout)
    for field in PLAN_FIELDS:
        assert field in plan
    assert plan["steps"] == 11  # ten steps and the stop step
    n = len(plan["samples"]["t"])
    for key in ("zmp_reference", "zmp_planned", "com", "zmp_multibody_after"):
        assert len(plan["samples"][key]) == n
    iterations = plan["correction"]
    assert [c["iteration"] for c in iterations] == [0, 1, 2, 3]
    before, after = iterations[0]["zmp_error_rms_mm"], iterations[-1]["zmp_error_rms_mm"]
    assert after <= before / CORRECTION_RATIO
    assert after <= CORRECTION_RMS_MM
    assert plan["regeneration_ms"] > 0 and plan["cart_table_3steps_us"] > 0
    assert (tmp_path / "plan.png").read_bytes()[:4] == b"\x89PNG"


def test_plan_both_generators(tmp_path: Path) -> None:
    png = tmp_path / "both.png"
    proc = walker_cli("plan", str(FORWARD), "--generator", "both", "--json", "--plot", str(png))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    lip, cart = out["generators"]["lip"], out["generators"]["cart_table"]
    for g in (lip, cart):
        for key in ("before_rms_mm", "before_max_mm"):
            assert math.isfinite(g["zmp_error"][key]) and g["zmp_error"][key] > 0
        assert math.isfinite(g["generation_ms"]) and g["generation_ms"] > 0
        assert g["steps"] == 11
    assert math.isfinite(cart["zmp_error"]["after_rms_mm"])
    assert lip["zmp_error"]["after_rms_mm"] is None  # the book's generator is uncorrected
    # Uncorrected, the pendulum's ZMP is far from the multi-body one; corrected, the
    # cart-table's is not.
    assert lip["zmp_error"]["before_rms_mm"] > CORRECTION_RATIO * cart["zmp_error"]["after_rms_mm"]
    assert lip["zmp_error"]["before_max_mm"] > cart["zmp_error"]["after_max_mm"]
    assert lip["modification_max_mm"] > 0 and cart["modification_max_mm"] == 0
    assert 0 <= lip["modification_median_mm"] <= lip["modification_max_mm"]
    assert out["evaluation_com_height_m"] == out["com_height_m"]
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_plan_book_parameters_report_the_reach() -> None:
    proc = walker_cli("plan", str(FORWARD), "--generator", "lip", "--book")
    assert proc.returncode == 0, proc.stderr
    assert "z_c = 0.800 m" in proc.stdout
    assert "the legs do not reach" in proc.stdout


def test_bad_scenario_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "typo.toml"
    path.write_text('name = "x"\ndescription = "x"\nduration_s = 1.0\nduraton = 2\n')
    proc = walker_cli("run", str(path), "--log", str(tmp_path / "x.mcap"))
    assert_one_error_line(proc, "typo.toml", "duraton")


@pytest.mark.parametrize("where", ["missing_dir", "is_dir", "read_only_dir"])
def test_bad_log_path_fails_before_simulating(tmp_path: Path, where: str) -> None:
    if where == "read_only_dir" and os.geteuid() == 0:
        pytest.skip("root writes into read-only directories")
    scenario = standing_scenario(tmp_path, 30.0)
    log = {
        "missing_dir": tmp_path / "no" / "such" / "dir" / "run.mcap",
        "is_dir": tmp_path,
        "read_only_dir": tmp_path / "ro" / "run.mcap",
    }[where]
    if where == "read_only_dir":
        log.parent.mkdir()
        log.parent.chmod(0o500)
    start = time.perf_counter()
    proc = walker_cli("run", str(scenario), "--log", str(log))
    assert_one_error_line(proc, str(log))
    assert time.perf_counter() - start < 20.0  # 30 s of standing would take longer
    assert not log.is_file()


def test_report_rejects_a_non_mcap_file(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("not a log\n")
    assert_one_error_line(walker_cli("report", str(path)), "notes.mcap")
    assert_one_error_line(walker_cli("report", str(tmp_path / "missing.mcap")), "missing.mcap")


def test_short_run_logs_and_reports_the_same_metrics(tmp_path: Path) -> None:
    scenario = standing_scenario(tmp_path, 3.0)
    log = tmp_path / "stand.mcap"
    proc = walker_cli("run", str(scenario), "--log", str(log), "--json")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)  # exactly one JSON object
    for field in RUN_FIELDS:
        assert field in result
    assert result["passed"] and not result["fell"] and result["end_reason"] == "completed"
    assert result["steps"] == 0 and result["warnings"] == {}

    read = read_log(log)
    assert not read.truncated
    assert read.events[-1]["kind"] == "end" and read.events[-1]["detail"] == "completed"
    assert read.metadata["scenario_path"] == str(scenario)
    assert json.loads(read.metadata["sole_size_m"])
    assert len(read.joints) == len(read.states)

    proc = walker_cli("report", str(log), "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["end_reason"] == "completed" and report["fell"] is False
    for name in REPORTED_METRICS:
        assert math.isclose(report[name], result[name], rel_tol=0, abs_tol=METRIC_TOL), name


def test_default_log_path(tmp_path: Path) -> None:
    scenario = standing_scenario(tmp_path, 0.05, name="tiny")
    proc = walker_cli("run", str(scenario), "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["log"] == str(Path("logs") / "tiny.mcap")
    assert read_log(tmp_path / "logs" / "tiny.mcap").events[-1]["detail"] == "completed"


@pytest.mark.parametrize(
    ("signum", "exit_code", "reason"),
    [(signal.SIGINT, 130, "sigint"), (signal.SIGTERM, 143, "sigterm")],
)
def test_signal_ends_the_run_with_a_closed_log(
    tmp_path: Path, signum: int, exit_code: int, reason: str
) -> None:
    # Long enough that the signal lands inside the loop (the loop runs at 10x real time).
    scenario = standing_scenario(tmp_path, STAND_FOR_SIGNAL_S)
    log = tmp_path / "stand.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "walker.cli", "run", str(scenario), "--log", str(log), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        start = time.perf_counter()
        size = 0
        # Wait until the loop runs: the log exists and its chunks have started to land.
        while time.perf_counter() - start < 60.0 and proc.poll() is None:
            size_now = log.stat().st_size if log.exists() else 0
            if size_now > size > 0 and time.perf_counter() - start >= SIGNAL_AFTER_S:
                break
            size = size_now
            time.sleep(0.2)
        assert proc.poll() is None, "the run ended before the signal"
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=30.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == exit_code, stderr
    assert "Traceback" not in stderr
    result = json.loads(stdout)
    assert result["end_reason"] == reason and not result["passed"]
    read = read_log(log)
    assert not read.truncated
    assert read.events[-1]["kind"] == "end" and read.events[-1]["detail"] == reason
    assert 0.0 < read.states[-1]["t"] < STAND_FOR_SIGNAL_S


def _marker_pixels(video: Path) -> int:
    """Pixels of the last frame in the ZMP markers' red or green."""
    import imageio.v3 as iio

    last = np.asarray(iio.imread(video, index=None)[-1]).astype(int)
    r, g, b = last[..., 0], last[..., 1], last[..., 2]
    return int((((r > 150) & (g < 80) & (b < 80)) | ((g > 150) & (r < 100) & (b < 100))).sum())


def test_video(tmp_path: Path, robot: RobotModel, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("imageio")
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    import walker.frontends.video as video_module
    from walker.errors import WalkerError
    from walker.frontends.run import run_scenario
    from walker.scenario import load_scenario

    scenario = load_scenario(standing_scenario(tmp_path, 0.1))
    video = tmp_path / "stand.mp4"
    try:
        result = run_scenario(scenario, robot=robot, log_path=tmp_path / "v.mcap", video_path=video)
    except WalkerError as err:
        if "cannot render offscreen" in str(err):
            pytest.skip(str(err))
        raise
    assert result.passed
    assert video.stat().st_size > 0
    first = np.asarray(iio.imread(video, index=None)[0])
    # The time stamp: white text on a black box in the top left corner.
    corner = first[4:22, 4:200]
    assert (corner.min(axis=-1) > 200).sum() > 50 and (corner.max(axis=-1) < 40).sum() > 500
    # The ZMP markers: compared with the same frame drawn without them (a sole is red too).
    plain = tmp_path / "plain.mp4"
    monkeypatch.setattr(video_module, "_add_zmp_markers", lambda scene, record: None)
    run_scenario(scenario, robot=robot, log_path=tmp_path / "p.mcap", video_path=plain)
    assert _marker_pixels(video) > _marker_pixels(plain) + 20


def test_error_in_the_loop_is_logged_and_raised(
    tmp_path: Path, robot: RobotModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    from walker.control.simulation import WalkingSimulation
    from walker.frontends.run import run_scenario
    from walker.scenario import load_scenario

    calls = {"n": 0}
    step = WalkingSimulation.step

    def failing_step(self: WalkingSimulation, command: object) -> object:
        calls["n"] += 1
        if calls["n"] > 10:
            raise RuntimeError("boom\nsecond line")
        return step(self, command)  # type: ignore[arg-type]

    monkeypatch.setattr(WalkingSimulation, "step", failing_step)
    handlers = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
    log = tmp_path / "err.mcap"
    with pytest.raises(RuntimeError, match="boom"):
        run_scenario(load_scenario(standing_scenario(tmp_path, 1.0)), robot=robot, log_path=log)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == handlers
    read = read_log(log)
    assert not read.truncated
    assert len(read.states) == 10
    assert read.events[-1]["kind"] == "end"
    assert read.events[-1]["detail"] == "error: boom second line"
