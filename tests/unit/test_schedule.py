"""Contact schedule and sampled ZMP reference."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    Footstep,
    Side,
    StepLimits,
    WalkParameters,
    plan_footsteps,
    stance_footsteps,
)
from walker.planning.schedule import (
    SUPPORT_DOUBLE,
    SUPPORT_LEFT,
    SUPPORT_RIGHT,
    Schedule,
    build_schedule,
    midpoint,
    sample_schedule,
)

CONFIG = WalkConfig(com_height_m=0.74)
TIME_TOLERANCE_S = 1e-9
POSITION_TOLERANCE_M = 1e-12
N_STEPS = 3


def walking_schedule(
    landed: Side | None = None, stheta_deg: float = 10.0
) -> tuple[Schedule, list[Footstep], tuple[Footstep, Footstep]]:
    left, right = stance_footsteps(width_m=0.16)
    support = right if landed in (None, "right") else left
    params = [WalkParameters(0.2, 0.16, math.radians(stheta_deg))] * N_STEPS
    steps = plan_footsteps(support, params, StepLimits())
    zmp0 = midpoint(left, right) if landed is None else support.xy
    schedule = build_schedule(0.5, left, right, landed, zmp0, steps, CONFIG)
    return schedule, steps, (left, right)


def test_phase_durations_sum_and_phases_are_contiguous() -> None:
    schedule, _, _ = walking_schedule()
    c = CONFIG
    expected_s = (
        c.initial_double_support_s
        + N_STEPS * c.single_support_s
        + (N_STEPS - 1) * c.double_support_s
        + c.stop_transition_s
        + c.tail_s
    )
    assert schedule.t_end_s - schedule.phases[0].t_start_s == pytest.approx(
        expected_s, abs=TIME_TOLERANCE_S
    )
    for before, after in itertools.pairwise(schedule.phases):
        assert after.t_start_s == pytest.approx(before.t_end_s, abs=TIME_TOLERANCE_S)
        assert after.zmp_start_xy == pytest.approx(before.zmp_end_xy, abs=POSITION_TOLERANCE_M)
    kinds = [p.kind for p in schedule.phases]
    assert kinds == ["double", "single", "double", "single", "double", "single", "double", "double"]


def test_walking_lead_in_is_one_double_support() -> None:
    schedule, _, _ = walking_schedule(landed="right")
    first = schedule.phases[0]
    assert first.kind == "double"
    assert first.t_end_s - first.t_start_s == pytest.approx(
        CONFIG.double_support_s, abs=TIME_TOLERANCE_S
    )


def test_a_lengthened_lead_in_delays_every_later_phase_by_its_excess() -> None:
    """The late touchdown's wait: the first double support lasts ``lead_in_s`` and moves
    the ZMP from where it is to the foot that landed (the next step's support) over
    that time; every later phase keeps its duration, shifted by the excess."""
    left, right = stance_footsteps(width_m=0.16)
    steps = plan_footsteps(right, [WalkParameters(0.2, 0.16)] * N_STEPS, StepLimits())
    zmp0 = np.array([0.0, 0.14])  # on the outer edge of the left sole, not at its centre
    base = build_schedule(0.5, left, right, "right", zmp0, steps, CONFIG)
    wait = build_schedule(0.5, left, right, "right", zmp0, steps, CONFIG, lead_in_s=0.3)
    first = wait.phases[0]
    assert first.kind == "double"
    assert first.t_end_s - first.t_start_s == pytest.approx(0.3, abs=TIME_TOLERANCE_S)
    assert first.zmp_start_xy == pytest.approx(zmp0) and first.zmp_end_xy == pytest.approx(right.xy)
    excess = 0.3 - CONFIG.double_support_s
    for a, b in zip(base.phases[1:], wait.phases[1:], strict=True):
        assert b.kind == a.kind
        assert b.t_start_s - a.t_start_s == pytest.approx(excess, abs=TIME_TOLERANCE_S)
        assert b.t_end_s - b.t_start_s == pytest.approx(a.t_end_s - a.t_start_s, abs=1e-9)
    for a, b in zip(base.steps, wait.steps, strict=True):
        assert b.t_touchdown_s - a.t_touchdown_s == pytest.approx(excess, abs=TIME_TOLERANCE_S)


def test_a_lead_in_never_shortens_the_first_double_support() -> None:
    # Setting off from standing the lead-in is the initial double support (1 s): a
    # wait of 0.3 s leaves it as it is, as a wait below the walk's 0.1 s does walking.
    left, right = stance_footsteps(width_m=0.16)
    steps = plan_footsteps(right, [WalkParameters(0.2, 0.16)], StepLimits())
    for landed, lead_in, expected in (
        (None, 0.3, CONFIG.initial_double_support_s),
        ("right", 0.05, CONFIG.double_support_s),
    ):
        zmp0 = midpoint(left, right)
        first = build_schedule(0.0, left, right, landed, zmp0, steps, CONFIG, lead_in).phases[0]
        assert first.t_end_s - first.t_start_s == pytest.approx(expected, abs=TIME_TOLERANCE_S)


def test_the_landed_foot_must_support_the_next_step() -> None:
    left, right = stance_footsteps()
    steps = plan_footsteps(right, [WalkParameters(0.2)], StepLimits())  # left swings
    with pytest.raises(ValueError, match="must support"):
        build_schedule(0.0, left, right, "left", left.xy, steps, CONFIG)


def test_touchdown_times_and_swing_landing() -> None:
    schedule, steps, _ = walking_schedule()
    sampled = sample_schedule(schedule, CONFIG)
    c = CONFIG
    for k, planned in enumerate(schedule.steps):
        expected = 0.5 + c.initial_double_support_s + (k + 1) * c.single_support_s
        expected += k * c.double_support_s
        assert planned.t_touchdown_s == pytest.approx(expected, abs=TIME_TOLERANCE_S)
        assert planned.step == steps[k]
        i = int(round((planned.t_touchdown_s - sampled.t[0]) / c.dt_s))
        foot = sampled.left_foot if planned.step.side == "left" else sampled.right_foot
        assert foot[i] == pytest.approx(
            [planned.step.x_m, planned.step.y_m, 0.0, planned.step.yaw_rad],
            abs=POSITION_TOLERANCE_M,
        )


def test_single_support_zmp_sits_at_the_support_sole_centre() -> None:
    schedule, _, _ = walking_schedule()
    s = sample_schedule(schedule, CONFIG)
    for code, foot in ((SUPPORT_LEFT, s.left_foot), (SUPPORT_RIGHT, s.right_foot)):
        mask = s.support == code
        assert mask.sum() > 0
        assert np.max(np.abs(s.zmp_reference[mask] - foot[mask, :2])) < POSITION_TOLERANCE_M
        assert np.max(np.abs(foot[mask, 2])) == 0.0  # the support foot is on the floor
    # Single-support samples: 0.7 s each, three steps.
    single = np.isin(s.support, (SUPPORT_LEFT, SUPPORT_RIGHT)).sum()
    assert single == N_STEPS * CONFIG.samples(CONFIG.single_support_s)


def test_double_support_zmp_is_continuous() -> None:
    """The C1 blend 3u^2 - 2u^3: no jumps, its rate at most 1.5 |dp| / T per phase."""
    schedule, _, _ = walking_schedule()
    s = sample_schedule(schedule, CONFIG)
    steps = np.linalg.norm(np.diff(s.zmp_reference, axis=0), axis=1)
    bound_m = 0.0
    for phase in schedule.phases:
        distance = float(np.linalg.norm(phase.zmp_end_xy - phase.zmp_start_xy))
        bound_m = max(bound_m, 1.5 * distance * CONFIG.dt_s / (phase.t_end_s - phase.t_start_s))
    assert np.max(steps) <= bound_m + POSITION_TOLERANCE_M
    # At a phase boundary the blend's rate is zero: the first increment is tiny.
    i = CONFIG.samples(CONFIG.initial_double_support_s)
    assert np.linalg.norm(s.zmp_reference[i] - s.zmp_reference[i - 1]) < 1e-3


def test_horizon_ends_in_double_support_between_the_feet() -> None:
    schedule, steps, _ = walking_schedule()
    s = sample_schedule(schedule, CONFIG)
    last = schedule.phases[-1]
    assert last.kind == "double"
    left = next(st for st in reversed(steps) if st.side == "left")
    right = next(st for st in reversed(steps) if st.side == "right")
    between = midpoint(left, right)
    assert last.zmp_end_xy == pytest.approx(between, abs=POSITION_TOLERANCE_M)
    tail = CONFIG.samples(CONFIG.tail_s)
    assert np.all(s.support[-tail:] == SUPPORT_DOUBLE)
    assert np.max(np.abs(s.zmp_reference[-tail:] - between)) < POSITION_TOLERANCE_M
    assert s.t[-1] == pytest.approx(schedule.t_end_s, abs=TIME_TOLERANCE_S)


def test_standing_schedule_moves_the_zmp_between_the_feet() -> None:
    left, right = stance_footsteps(width_m=0.16)
    schedule = build_schedule(0.0, left, right, None, np.array([0.03, 0.05]), [], CONFIG)
    s = sample_schedule(schedule, CONFIG)
    assert not schedule.steps
    assert np.all(s.support == SUPPORT_DOUBLE)
    assert s.zmp_reference[0] == pytest.approx([0.03, 0.05], abs=POSITION_TOLERANCE_M)
    assert s.zmp_reference[-1] == pytest.approx(midpoint(left, right), abs=POSITION_TOLERANCE_M)
