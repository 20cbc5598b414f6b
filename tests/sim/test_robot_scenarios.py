"""The shipped scenarios on Talos and G1: the same figures as the HRP-2L's, and baselines.

Each scenario is written for the HRP-2L and mapped onto the robot (its reach, its CoM
band, its mass: :mod:`walker.retarget`). The default suite runs
:data:`baselines.ROBOT_DEFAULT_SET` on each robot, stabilizer on and off; ``make
test-robots`` (the ``robots`` marker) runs every short scenario. Closed loop, every walk
must meet the figures below; every run stays within its committed baseline
(``tests/baselines/baselines_<robot>.json``, ``python -m tests.baselines --robot NAME
--update`` rewrites one), with the tolerances of :func:`baselines.compare`.
"""

from __future__ import annotations

import pytest
from baselines import OTHER_ROBOTS, ROBOT_DEFAULT_SET, SETTINGS, SHORT, compare, load, run

pytestmark = pytest.mark.sim

WALK_LIMITS = {
    "zmp_error_rms_mm": 20.0,
    "zmp_error_max_mm": 75.0,
    "ft_zmp_rms_mm": 5.0,
}
"""Upper bounds of every closed-loop walk on every robot, mm."""
MARGIN_MIN_MM = 10.0
"""The measured ZMP stays this far inside the support polygon, mm."""
PUSHES = ("push_swing_side", "push_forward", "push_lateral", "push_standing")
"""Scenarios whose point is a push: judged on surviving it, not on the walk's figures."""
PUSH_NOT_SURVIVED = {("talos", "push_lateral"), ("g1", "push_lateral")}
"""Mass-scaled pushes the robot does not survive yet, both in ``make test-robots`` only
(strict xfail: a pass is news, and the README's robot table is to be updated)."""


def _cases(with_settings: bool) -> list:
    cases = []
    for robot in OTHER_ROBOTS:
        for name in SHORT:
            marks = [] if name in ROBOT_DEFAULT_SET else [pytest.mark.robots]
            for setting in SETTINGS if with_settings else ("on",):
                args = (robot, name, setting) if with_settings else (robot, name)
                cases.append(pytest.param(*args, marks=marks, id="-".join(args)))
    return cases


@pytest.mark.parametrize(("robot_name", "name", "setting"), _cases(with_settings=True))
def test_run_stays_within_its_baseline(robot_name: str, name: str, setting: str) -> None:
    base = load(robot_name).get(name, {}).get(setting)
    if base is None:
        pytest.fail(
            f"{robot_name} {name}/{setting}: no baseline; run `python -m tests.baselines "
            f"--robot {robot_name} --update` and commit the diff"
        )
    _, figures = run(name, SETTINGS[setting], robot_name=robot_name)
    failures = compare(figures, base)
    assert not failures, f"{robot_name} {name} (stabilizer {setting}): " + "; ".join(failures)


@pytest.mark.parametrize(("robot_name", "name"), _cases(with_settings=False))
def test_closed_loop_walk_meets_the_figures(
    robot_name: str, name: str, request: pytest.FixtureRequest
) -> None:
    if (robot_name, name) in PUSH_NOT_SURVIVED:
        request.applymarker(
            pytest.mark.xfail(strict=True, reason=f"{robot_name} falls under {name}'s push")
        )
    result, _ = run(name, True, robot_name=robot_name)
    assert not result.fell, f"{robot_name} {name}: fell ({result.end_reason})"
    assert result.end_reason == "completed"
    if name in PUSHES:
        return
    for metric, limit in WALK_LIMITS.items():
        value = getattr(result, metric)
        assert value <= limit, f"{robot_name} {name}: {metric} = {value:.1f} > {limit}"
    margin = result.zmp_margin_min_mm
    assert margin >= MARGIN_MIN_MM, f"{robot_name} {name}: ZMP margin {margin:.1f} mm"


@pytest.mark.parametrize("robot_name", OTHER_ROBOTS)
def test_the_closed_loop_beats_the_open_loop_on_a_forward_walk(robot_name: str) -> None:
    closed, _ = run("forward", True, robot_name=robot_name)
    opened, _ = run("forward", False, robot_name=robot_name)
    assert not closed.fell
    assert opened.fell or closed.zmp_error_rms_mm <= 0.8 * opened.zmp_error_rms_mm, (
        f"{robot_name}: closed {closed.zmp_error_rms_mm:.1f} mm, "
        f"open {opened.zmp_error_rms_mm:.1f} mm"
    )
