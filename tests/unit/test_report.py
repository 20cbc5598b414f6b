"""``walker report`` on a synthetic log (no MuJoCo)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from walker.errors import LogError
from walker.frontends.report import plot_report, report_metrics
from walker.logs.reader import read_log
from walker.logs.writer import McapLogWriter
from walker.metrics import StateSeries, compute_metrics

SOLE_SIZE_M = (0.24, 0.14)
METADATA = {"scenario": "", "version": "0", "model_sha256": "0", "sole_size_m": "[0.24, 0.14]"}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def fake_state(i: int) -> dict:
    t = 0.01 * i
    phase = (i // 60) % 3  # double, left, right
    support = ("double", "left", "right")[phase]
    contact = {"left": support != "right", "right": support != "left"}
    x = 0.1 * t
    return {
        "t": t,
        "com": [x, 0.02 * math.sin(3 * t), 0.8],
        "com_planned": [x, 0.02 * math.sin(3 * t), 0.8],
        "zmp_reference": [x, 0.0],
        "zmp_planned": [x, 0.001],
        "zmp_measured": [x + 0.004, 0.002],
        "zmp_ft": [x + 0.005, 0.002],
        "support": support,
        "contact": contact,
        "feet": {
            "left": {"pos": [x, 0.1, 0.0], "yaw": 0.0},
            "right": {"pos": [x, -0.1, 0.0], "yaw": 0.0},
        },
    }


@pytest.fixture
def log_path(tmp_path: Path) -> Path:
    path = tmp_path / "run.mcap"
    steps = [
        {"side": side, "x": 0.1 * k, "y": 0.1 if side == "left" else -0.1, "yaw": 0.0,
         "t_touchdown": 0.6 * k}
        for k, side in enumerate(["left", "right", "left", "right"])
    ]  # fmt: skip
    with McapLogWriter(path, METADATA) as log:
        log.event(0.0, "start", "")
        log.footsteps(0.0, steps, solve_ms=0.3)
        log.footsteps(1.0, steps[1:], solve_ms=0.2)  # a replan
        for i in range(300):
            log.state(fake_state(i))
        log.event(2.5, "fall", "pelvis below 0.4 m")
        log.event(2.99, "end", "fall")
    return path


def test_report_metrics_agree_with_compute_metrics(log_path: Path) -> None:
    log = read_log(log_path)
    result = report_metrics(log)
    expected = compute_metrics(
        StateSeries.from_log([fake_state(i) for i in range(300)]), SOLE_SIZE_M
    ).as_dict()
    assert {k: result[k] for k in expected} == expected
    assert result["fell"] is True
    assert result["end_reason"] == "fall"
    assert result["log"] == str(log_path)
    json.dumps(result)  # the CLI prints it as JSON


def test_report_without_sole_size_raises(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, {"version": "0"}) as log:
        log.state(fake_state(0))
    with pytest.raises(LogError, match="sole_size_m"):
        report_metrics(read_log(path))


def test_plot_report_writes_png(log_path: Path, tmp_path: Path) -> None:
    png_path = tmp_path / "report.png"
    assert plot_report(read_log(log_path), png_path) == png_path
    assert png_path.read_bytes()[:8] == PNG_MAGIC
    assert png_path.stat().st_size > 20_000


SCENARIO = """name = "synthetic"
description = "A synthetic walk."
duration_s = 3.0
[expect]
no_fall = true
zmp_error_rms_mm_max = 1.0
distance_m_min = 0.1
"""


def _log_with(tmp_path: Path, plans: list[tuple[float, list[dict]]], n: int = 300) -> Path:
    path = tmp_path / "plans.mcap"
    with McapLogWriter(path, {**METADATA, "scenario": SCENARIO}) as log:
        log.event(0.0, "start", "synthetic")
        for i in range(n):
            t = 0.01 * i
            for t_plan, steps in plans:
                if abs(t_plan - t) < 0.005:
                    log.footsteps(t_plan, steps, solve_ms=0.1)
            log.state(fake_state(i))
        log.event(0.01 * n, "end", "completed")
    return path


def _step(side: str, x: float, t_touchdown: float) -> dict:
    return {"side": side, "x": x, "y": 0.1 if side == "left" else -0.1, "yaw": 0.0,
            "t_touchdown": t_touchdown}  # fmt: skip


def test_executed_footsteps_are_the_steps_that_landed(tmp_path: Path) -> None:
    from walker.frontends.report import executed_footsteps

    plans = [
        (0.0, [_step("left", 0.1, 0.8), _step("right", 0.2, 1.6), _step("left", 0.3, 2.4)]),
        # made at the touchdown (a float hair before it): lists the next steps only
        (0.8 - 1e-13, [_step("right", 0.25, 1.6), _step("left", 0.35, 2.4)]),
        # a replan before the right step lands moves it; the old right step never lands
        (1.2, [_step("right", 0.22, 1.6), _step("left", 0.4, 2.4), _step("right", 0.5, 3.2)]),
    ]
    landed = executed_footsteps(read_log(_log_with(tmp_path, plans)))
    # the last state is at 2.99 s: the step at 3.2 s never landed
    assert [(s["side"], s["x"], s["t_touchdown"]) for s in landed] == [
        ("left", 0.1, 0.8),
        ("right", 0.22, 1.6),
        ("left", 0.4, 2.4),
    ]


def test_report_checks_the_scenario_expectations_again(tmp_path: Path) -> None:
    path = _log_with(tmp_path, [(0.0, [])])
    result = report_metrics(read_log(path))
    assert result["scenario"] == "synthetic"
    by_name = {e["name"]: e for e in result["expectations"]}
    assert by_name["no_fall"]["passed"] is True
    assert by_name["zmp_error_rms_mm_max"]["passed"] is False  # the RMS is about 4 mm
    assert by_name["distance_m_min"]["passed"] is True
    assert result["passed"] is False
    json.dumps(result)


def test_report_of_a_log_without_a_scenario_has_no_verdict(log_path: Path) -> None:
    result = report_metrics(read_log(log_path))
    assert result["passed"] is None and result["expectations"] == []


def test_plot_path_without_suffix_gets_png(log_path: Path, tmp_path: Path) -> None:
    written = plot_report(read_log(log_path), tmp_path / "figure")
    assert written == tmp_path / "figure.png" and written.read_bytes()[:8] == PNG_MAGIC


def test_push_spans_come_from_the_push_events(tmp_path: Path) -> None:
    from walker.frontends.report import push_spans

    path = tmp_path / "push.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        log.event(1.5, "push", "pelvis [30, 0, 0] N for 0.2 s")
    assert push_spans(read_log(path)) == [(1.5, pytest.approx(1.7))]
