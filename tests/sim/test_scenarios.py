"""CI simulation checks: every short scenario runs closed loop and meets its [expect] table.

Each scenario is a pass/fail regression test of physical outcomes (no fall, measured ZMP
against the plan, F/T against contact ZMP, distance walked); ``stroll`` (60 s) is left to
``walker run`` and the soak test.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from walker.frontends.run import run_scenario
from walker.scenario import load_scenario

pytestmark = pytest.mark.sim

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHORT = sorted(p.stem for p in SCENARIOS.glob("*.toml") if p.stem != "stroll")


@pytest.mark.parametrize("name", SHORT)
def test_scenario_meets_its_expectations(name: str, robot, tmp_path: Path) -> None:
    scenario = load_scenario(SCENARIOS / f"{name}.toml", robot.body_names)
    result = run_scenario(scenario, robot=robot, log_path=tmp_path / f"{name}.mcap")
    failed = [e for e in result.expectations if not e.passed]
    assert not result.fell, f"{name}: fell ({result.end_reason})"
    assert result.end_reason == "completed"
    summary = "; ".join(f"{e.name}={e.value} (limit {e.limit})" for e in failed)
    assert not failed, f"{name}: {summary}"
    assert result.passed


def test_closed_loop_beats_open_loop_on_forward(robot, tmp_path: Path) -> None:
    """The stabilizer must reduce the measured ZMP error of the forward walk."""
    scenario = load_scenario(SCENARIOS / "forward.toml", robot.body_names)
    closed = run_scenario(scenario, robot=robot, log_path=tmp_path / "closed.mcap")
    opened = run_scenario(scenario, robot=robot, log_path=tmp_path / "open.mcap", stabilizer=False)
    assert not closed.fell and not opened.fell
    assert closed.zmp_error_rms_mm < opened.zmp_error_rms_mm
