"""Feasible footsteps: clearance, reach and yaw bounds, turning, and what stays unclipped."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from walker.errors import ConfigError
from walker.planning.footsteps import (
    ClipReason,
    Footstep,
    StepLimits,
    WalkParameters,
    clip_footstep,
    next_footstep,
    next_footstep_clipped,
    offset_footstep,
    other_side,
    plan_footsteps,
    plan_footsteps_clipped,
    pose_in_support,
    sole_separation_m,
    stance_footsteps,
    turn_kind,
)

LIMITS = StepLimits()
CLEARANCE_TOLERANCE_M = 1e-6
POSITION_TOLERANCE_M = 1e-9
ANGLE_TOLERANCE_RAD = 1e-9
# The toe-in a closing step gets at the stance width in place: 4.9 deg (1 cm clearance).
CLOSING_TOE_IN_MAX_RAD = math.radians(5.5)
EXAMPLES = settings(max_examples=200, deadline=None)


def book_footstep(support: Footstep, params: WalkParameters) -> Footstep:
    """The unclipped book formula, as next_footstep computed it before clipping."""
    swing = other_side(support.side)
    sign = 1.0 if swing == "left" else -1.0
    yaw = support.yaw_rad + params.stheta_rad
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = params.sx_m, sign * params.sy_m
    return Footstep(swing, support.x_m + c * dx - s * dy, support.y_m + s * dx + c * dy, yaw)


def assert_feasible(support: Footstep, landing: Footstep, limits: StepLimits = LIMITS) -> None:
    assert landing.side == other_side(support.side)
    assert sole_separation_m(support, landing, limits) >= (
        limits.sole_clearance_m - CLEARANCE_TOLERANCE_M
    )
    pose = pose_in_support(support, landing)
    assert limits.sx_min_m - POSITION_TOLERANCE_M <= pose.forward_m
    assert pose.forward_m <= limits.sx_max_m + POSITION_TOLERANCE_M
    assert limits.lateral_min_m - POSITION_TOLERANCE_M <= pose.lateral_out_m
    assert pose.lateral_out_m <= limits.sy_max_m + POSITION_TOLERANCE_M
    assert abs(pose.yaw_out_rad) <= limits.stheta_max_rad + ANGLE_TOLERANCE_RAD


supports = st.builds(
    Footstep,
    side=st.sampled_from(["left", "right"]),
    x_m=st.floats(-5.0, 5.0),
    y_m=st.floats(-5.0, 5.0),
    yaw_rad=st.floats(-math.pi, math.pi),
)
commands = st.builds(
    WalkParameters,
    sx_m=st.floats(-0.3, 0.4),
    sy_m=st.floats(0.0, 0.4),
    stheta_rad=st.floats(-math.radians(40.0), math.radians(40.0)),
    stop=st.booleans(),
)


@EXAMPLES
@given(
    support=supports,
    params=commands,
    deficit=st.floats(-LIMITS.stheta_max_rad, LIMITS.stheta_max_rad),
)
def test_every_landing_is_clear_within_reach_and_yaw_bound(
    support: Footstep, params: WalkParameters, deficit: float
) -> None:
    step, clip = next_footstep_clipped(support, params, LIMITS, yaw_deficit_rad=deficit)
    assert_feasible(support, step)
    if clip is not None:
        assert clip.reasons and clip.requested == params
        assert abs(clip.yaw_deficit_rad) <= LIMITS.stheta_max_rad + ANGLE_TOLERANCE_RAD
        # The record's applied parameters rebuild the landing with the book formula.
        rebuilt = book_footstep(support, clip.applied)
        assert rebuilt.xy == pytest.approx(step.xy, abs=POSITION_TOLERANCE_M)
        assert math.remainder(rebuilt.yaw_rad - step.yaw_rad, 2 * math.pi) == pytest.approx(
            0.0, abs=ANGLE_TOLERANCE_RAD
        )
    else:
        # Unclipped: the book's step, turned by the deficit too.
        book = book_footstep(
            support, WalkParameters(params.sx_m, params.sy_m, params.stheta_rad + deficit)
        )
        if not params.stop:
            assert step.xy == pytest.approx(book.xy, abs=POSITION_TOLERANCE_M)
            assert step.yaw_rad == pytest.approx(book.yaw_rad, abs=ANGLE_TOLERANCE_RAD)


@EXAMPLES
@given(support=supports, sequence=st.lists(commands, min_size=1, max_size=10))
def test_every_step_of_a_sequence_is_feasible_from_the_one_before(
    support: Footstep, sequence: list[WalkParameters]
) -> None:
    plan = plan_footsteps_clipped(support, sequence, LIMITS)
    assert plan.steps == plan_footsteps(support, sequence, LIMITS)
    assert len(plan.clips) == len(sequence)
    for previous, step in zip([support, *plan.steps[:-1]], plan.steps, strict=True):
        assert_feasible(previous, step)


@EXAMPLES
@given(
    support=supports,
    # In place, a pair of steps turns at most stheta_max + the closing toe-in (30 + 4.9
    # deg): up to 17 deg a step is kept up; faster, the owed turn reaches its cap.
    stheta_deg=st.floats(1.0, 17.0),
    direction=st.sampled_from([1.0, -1.0]),
    n_turn=st.integers(1, 8),
)
def test_turning_in_place_alternates_open_close_and_reaches_the_heading(
    support: Footstep, stheta_deg: float, direction: float, n_turn: int
) -> None:
    stheta = direction * math.radians(stheta_deg)
    width = LIMITS.stance_width_m
    turn_side = "left" if stheta > 0 else "right"
    sequence = [WalkParameters(0.0, width, stheta)] * n_turn + [WalkParameters(0.0, width)] * 3
    plan = plan_footsteps_clipped(support, sequence, LIMITS)
    previous = support
    for k, step in enumerate(plan.steps):
        assert_feasible(previous, step)
        kind = turn_kind(previous, step)
        toe_in = -pose_in_support(previous, step).yaw_out_rad
        if step.side == turn_side:
            assert kind in ("opening", "parallel")
        else:
            assert kind in ("closing", "parallel")
            assert toe_in <= CLOSING_TOE_IN_MAX_RAD
        if k < n_turn:
            # Heading kept: what has been turned plus what is owed is what was asked.
            owed = plan.clips[k].yaw_deficit_rad if plan.clips[k] else 0.0
            turned = step.yaw_rad - support.yaw_rad + owed
            assert turned == pytest.approx((k + 1) * stheta, abs=ANGLE_TOLERANCE_RAD)
        previous = step
    # After the in-place steps the feet are parallel again at the commanded heading.
    last, before = plan.steps[-1], plan.steps[-2]
    for step in (last, before):
        assert math.remainder(
            step.yaw_rad - support.yaw_rad - n_turn * stheta, 2 * math.pi
        ) == pytest.approx(0.0, abs=ANGLE_TOLERANCE_RAD)
    assert plan.yaw_deficit_rad == 0.0


@pytest.mark.parametrize(
    "params",
    [
        WalkParameters(0.25, 0.2, 0.0),  # the documented nominal command
        WalkParameters(0.25, 0.16, 0.0),
        WalkParameters(0.0, 0.16, 0.0),
        WalkParameters(-0.15, 0.16, 0.0),
        WalkParameters(0.3, 0.3, 0.0),
        WalkParameters(0.1, 0.18, math.radians(15.0)),  # test_footsteps' turning walk
        WalkParameters(0.0, 0.22, 0.0),  # side-stepping, wide then narrow
        WalkParameters(0.0, 0.16, 0.0, stop=True),
    ],
)
@pytest.mark.parametrize("first_support", ["left", "right"])
def test_nominal_commands_are_not_clipped(params: WalkParameters, first_support: str) -> None:
    left, right = stance_footsteps(x_m=0.3, y_m=-0.2, yaw_rad=0.7)
    support = left if first_support == "left" else right
    plan = plan_footsteps_clipped(support, [params] * 6, LIMITS)
    assert plan.clips == [None] * 6
    for step in plan.steps:
        stop = WalkParameters(0.0, LIMITS.stance_width_m, 0.0)
        expected = book_footstep(support, stop if params.stop else params)
        assert step.xy == pytest.approx(expected.xy, abs=1e-12)
        assert step.yaw_rad == pytest.approx(expected.yaw_rad, abs=1e-12)
        support = step


def test_turn_scenario_in_place_steps_no_longer_overlap() -> None:
    """scenarios/turn.toml: 6 steps of 15 deg in place, then 6 of (0.15 m, 10 deg)."""
    _, right = stance_footsteps()
    in_place = WalkParameters(0.0, 0.16, math.radians(15.0))
    forward = WalkParameters(0.15, 0.16, math.radians(10.0))
    # The book formula alone overlaps by 8.7 mm on every in-place step.
    old = book_footstep(right, in_place)
    assert sole_separation_m(right, old, LIMITS) == pytest.approx(-0.0087, abs=1e-4)
    plan = plan_footsteps_clipped(right, [in_place] * 6 + [forward] * 6, LIMITS)
    support = right
    for k, (step, clip) in enumerate(zip(plan.steps, plan.clips, strict=True)):
        assert_feasible(support, step)
        if k < 6:
            assert clip is not None and ClipReason.SOLE_CLEARANCE in clip.reasons
        owed = clip.yaw_deficit_rad if clip else 0.0
        asked = math.radians(15.0 * min(k + 1, 6) + 10.0 * max(k - 5, 0))
        assert step.yaw_rad + owed == pytest.approx(asked, abs=ANGLE_TOLERANCE_RAD)
        support = step


def test_opening_foot_turns_first_when_the_other_foot_must_swing() -> None:
    """Turning left from a stance whose right foot swings first: it barely toes in."""
    left, _ = stance_footsteps()
    plan = plan_footsteps_clipped(left, [WalkParameters(0.0, 0.16, math.radians(15.0))] * 2, LIMITS)
    first, second = plan.steps
    assert first.side == "right" and turn_kind(left, first) == "closing"
    assert first.yaw_rad <= CLOSING_TOE_IN_MAX_RAD
    assert turn_kind(first, second) == "opening"
    assert second.yaw_rad == pytest.approx(math.radians(30.0), abs=ANGLE_TOLERANCE_RAD)


def test_yaw_beyond_the_bound_is_clipped_and_not_owed() -> None:
    _, right = stance_footsteps()
    step, clip = next_footstep_clipped(right, WalkParameters(0.2, 0.2, math.radians(40.0)), LIMITS)
    assert clip is not None and clip.reasons[0] is ClipReason.YAW_PER_STEP
    assert clip.reason.startswith("yaw_per_step")
    assert step.yaw_rad == pytest.approx(LIMITS.stheta_max_rad, abs=ANGLE_TOLERANCE_RAD)
    assert clip.yaw_deficit_rad == pytest.approx(0.0, abs=ANGLE_TOLERANCE_RAD)


def test_narrow_step_widens_to_the_clearance() -> None:
    _, right = stance_footsteps()
    step, clip = next_footstep_clipped(right, WalkParameters(0.0, 0.05), LIMITS)
    assert clip is not None and ClipReason.SOLE_CLEARANCE in clip.reasons
    expected_width = LIMITS.sole_width_m + LIMITS.sole_clearance_m
    assert step.y_m - right.y_m == pytest.approx(expected_width, abs=1e-6)
    assert step.y_m - right.y_m >= expected_width
    assert clip.applied.sy_m == pytest.approx(expected_width, abs=1e-6)


desired_landings = st.tuples(
    st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-math.radians(60), math.radians(60))
)


@EXAMPLES
@given(support=supports, desired=desired_landings)
def test_clip_footstep_is_feasible_and_keeps_feasible_landings(
    support: Footstep, desired: tuple[float, float, float]
) -> None:
    fwd, lat, yaw = desired
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    sign = 1.0 if support.side == "right" else -1.0  # the landing is the other foot
    landing = Footstep(
        other_side(support.side),
        support.x_m + c * fwd - s * sign * lat,
        support.y_m + s * fwd + c * sign * lat,
        support.yaw_rad + yaw,
    )
    step, clip = clip_footstep(support, landing, LIMITS)
    assert_feasible(support, step)
    if clip is None:
        assert step.xy == pytest.approx(landing.xy, abs=POSITION_TOLERANCE_M)
        assert step.yaw_rad == pytest.approx(landing.yaw_rad, abs=ANGLE_TOLERANCE_RAD)
    again, clip_again = clip_footstep(support, step, LIMITS)
    assert clip_again is None and again.xy == pytest.approx(step.xy, abs=POSITION_TOLERANCE_M)


def test_offset_footstep_keeps_the_position_and_gives_up_yaw_first() -> None:
    """A capture-point offset pushing a closing step inwards: it turns less first."""
    _, right = stance_footsteps()
    planned = next_footstep(right, WalkParameters(0.1, 0.2, math.radians(10.0)), LIMITS)
    assert offset_footstep(right, planned, np.zeros(2), LIMITS) == (planned, None)
    # Moving a toed-out (opening) left foot 4 cm towards the right foot.
    step, clip = offset_footstep(right, planned, np.array([0.0, -0.04]), LIMITS)
    assert_feasible(right, step)
    if clip is not None:
        assert ClipReason.SOLE_CLEARANCE in clip.reasons
    # Straight inward offset that parallel soles can take: the position is kept.
    straight = next_footstep(right, WalkParameters(0.0, 0.2), LIMITS)
    turned = Footstep(straight.side, straight.x_m, straight.y_m - 0.04, math.radians(20.0))
    step, clip = clip_footstep(right, turned, LIMITS)
    assert clip is not None and clip.reasons == (ClipReason.SOLE_CLEARANCE,)
    assert step.xy == pytest.approx(turned.xy, abs=POSITION_TOLERANCE_M)
    assert 0.0 <= step.yaw_rad < turned.yaw_rad


@pytest.mark.parametrize(
    "kwargs",
    [
        {"stance_width_m": 0.145},  # 5 mm between parallel soles < 1 cm clearance
        {"sole_clearance_m": -0.01},
        {"stheta_max_rad": math.nan},
        {"sx_min_m": 0.1},
        {"reach_inward_m": 0.2},
        {"stance_width_m": 0.35},  # wider than sy_max_m
    ],
)
def test_invalid_limits_raise(kwargs: dict[str, float]) -> None:
    with pytest.raises(ConfigError, match="StepLimits"):
        StepLimits(**kwargs)


def test_step_rate_limits_move_towards_the_command_by_bounded_changes() -> None:
    """A reversal from full speed ahead to backwards is spread over steps."""
    from walker.planning.footsteps import StepRateLimits

    limits = StepRateLimits()
    ahead = WalkParameters(sx_m=0.3, sy_m=0.16, stheta_rad=0.0)
    back = WalkParameters(sx_m=-0.15, sy_m=0.16, stheta_rad=math.radians(25.0))
    first = limits.limit(ahead, back)
    assert first.sx_m == pytest.approx(0.3 - limits.sx_change_max_m)
    assert first.stheta_rad == pytest.approx(back.stheta_rad)  # turns are not held back
    second = limits.limit(first, back)
    assert second.sx_m == pytest.approx(-0.1)
    assert limits.limit(second, back) == back  # within one change: the command itself
