"""A short seeded random joystick campaign over the whole envelope, with the worst
seeds found so far: no fall, the IK on target, the soles never touching.

The full campaign (``scenarios/sweeps/random_joystick_1000.toml``, 1000 runs x 30 s) is
run by hand, not here; this is its regression check. ``WORST_CASES`` are the cases of
``scenarios/sweeps/random_joystick.toml`` that fell before the pelvis came down for a
stretched leg (:mod:`walker.control.leg_stretch`), each run for its whole 30 s.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from walker.frontends.run import run_scenario
from walker.frontends.sweep.file import load_sweep
from walker.scenario import parse_scenario

CAMPAIGN = Path(__file__).resolve().parents[2] / "scenarios/sweeps/random_joystick.toml"
WORST_CASES = (37, 43, 54, 72, 92)
"""Fell at 23.6, 14.9, 20.2, 5.2 and 27.9 s (the support knee straightened)."""
SHORT_RUNS = 10
SHORT_DURATION_S = 10.0
IK_ERROR_MAX_MM = 5.0


@pytest.fixture(scope="module")
def sweep():
    return load_sweep(CAMPAIGN)


def _check(robot, scenario, tmp_path: Path) -> None:
    result = run_scenario(scenario, robot=robot, log_path=tmp_path / f"{scenario.name}.mcap")
    assert not result.fell, f"{scenario.name} (seed {scenario.seed}): {result.end_reason}"
    assert result.ik_error_max_mm < IK_ERROR_MAX_MM
    assert result.foot_contacts == 0


@pytest.mark.parametrize("index", WORST_CASES)
def test_the_worst_seeds_found_walk_their_whole_run(robot, sweep, tmp_path, index) -> None:
    _check(robot, parse_scenario(sweep.cases[index].text), tmp_path)


@pytest.mark.parametrize("index", range(SHORT_RUNS))
def test_a_short_seeded_campaign_does_not_fall(robot, sweep, tmp_path, index) -> None:
    scenario = parse_scenario(sweep.cases[index].text)
    commands = tuple(c for c in scenario.commands if c.t_s < SHORT_DURATION_S)
    short = replace(scenario, duration_s=SHORT_DURATION_S, commands=commands)
    _check(robot, short, tmp_path)
