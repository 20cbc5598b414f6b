"""Footsteps from the walk parameters (sx, sy, stheta), the book's convention."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.errors import WalkParameterError
from walker.planning.footsteps import (
    ClipReason,
    Footstep,
    StepLimits,
    WalkParameters,
    next_footstep,
    next_footstep_clipped,
    other_side,
    plan_footsteps,
    stance_footsteps,
)

POSITION_TOLERANCE_M = 1e-12
ANGLE_TOLERANCE_RAD = 1e-12
LIMITS = StepLimits()


def relative_in_heading(step: Footstep, support: Footstep) -> np.ndarray:
    """Landing position relative to the support foot, in the landing foot's heading frame."""
    c, s = math.cos(step.yaw_rad), math.sin(step.yaw_rad)
    d = step.xy - support.xy
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def test_stance_is_side_by_side_at_the_width() -> None:
    left, right = stance_footsteps(x_m=0.1, y_m=0.2, yaw_rad=math.pi / 2, width_m=0.16)
    assert (left.side, right.side) == ("left", "right")
    # Facing +y, the left foot is towards -x.
    assert left.xy == pytest.approx([0.1 - 0.08, 0.2], abs=POSITION_TOLERANCE_M)
    assert right.xy == pytest.approx([0.1 + 0.08, 0.2], abs=POSITION_TOLERANCE_M)


def test_straight_walking_alternates_sides_and_advances_sx() -> None:
    left, right = stance_footsteps(width_m=0.16)
    sx, sy = 0.2, 0.16
    steps = plan_footsteps(right, [WalkParameters(sx, sy)] * 6, LIMITS)
    assert [s.side for s in steps] == ["left", "right"] * 3
    for k, step in enumerate(steps):
        assert step.x_m == pytest.approx(sx * (k + 1), abs=POSITION_TOLERANCE_M)
        expected_y = 0.08 if step.side == "left" else -0.08
        assert step.y_m == pytest.approx(expected_y, abs=POSITION_TOLERANCE_M)
        assert step.yaw_rad == pytest.approx(0.0, abs=ANGLE_TOLERANCE_RAD)


def test_turning_rotates_the_heading_by_stheta_per_step() -> None:
    _, right = stance_footsteps(width_m=0.16)
    stheta = math.radians(15.0)
    params = [WalkParameters(0.1, 0.18, stheta)] * 6
    steps = plan_footsteps(right, params, LIMITS)
    support = right
    for k, step in enumerate(steps):
        assert step.yaw_rad == pytest.approx(stheta * (k + 1), abs=ANGLE_TOLERANCE_RAD)
        sign = 1.0 if step.side == "left" else -1.0
        expected = [0.1, sign * 0.18]
        assert relative_in_heading(step, support) == pytest.approx(
            expected, abs=POSITION_TOLERANCE_M
        )
        support = step


def test_book_sy_convention_is_the_distance_between_consecutive_feet() -> None:
    """sy is the lateral distance from the support foot, plus when the left swings.

    Alternating sy = 0.22 (left swings) and 0.16 (right swings) side-steps to the left
    by 0.06 m per two steps, the book's way of walking sideways.
    """
    _, right = stance_footsteps(width_m=0.16)
    params = [WalkParameters(0.0, 0.22), WalkParameters(0.0, 0.16)] * 3
    steps = plan_footsteps(right, params, LIMITS)
    for k in range(1, len(steps)):
        assert abs(steps[k].y_m - steps[k - 1].y_m) == pytest.approx(
            params[k].sy_m, abs=POSITION_TOLERANCE_M
        )
    rights = [s for s in steps if s.side == "right"]
    assert rights[-1].y_m - right.y_m == pytest.approx(3 * 0.06, abs=POSITION_TOLERANCE_M)
    lefts = [s for s in steps if s.side == "left"]
    assert all(
        s.y_m - r.y_m == pytest.approx(0.22)
        for s, r in zip(lefts, [right, *rights[:-1]], strict=True)
    )


def test_stop_step_closes_to_the_stance_width() -> None:
    limits = StepLimits(stance_width_m=0.17)
    _, right = stance_footsteps(width_m=0.16)
    params = [WalkParameters(0.25, 0.22, math.radians(20.0))] * 3
    steps = plan_footsteps(right, params, limits)
    last = steps[-1]
    # The stop command's own sx, sy, stheta are ignored, even if out of reach.
    stop = next_footstep(last, WalkParameters(sx_m=9.0, sy_m=9.0, stop=True), limits)
    assert stop.side == other_side(last.side)
    assert stop.yaw_rad == pytest.approx(last.yaw_rad, abs=ANGLE_TOLERANCE_RAD)
    assert float(np.hypot(*(stop.xy - last.xy))) == pytest.approx(0.17, abs=POSITION_TOLERANCE_M)
    sign = 1.0 if stop.side == "left" else -1.0
    assert relative_in_heading(stop, last) == pytest.approx(
        [0.0, sign * 0.17], abs=POSITION_TOLERANCE_M
    )


@pytest.mark.parametrize(
    ("params", "name"),
    [
        (WalkParameters(sx_m=0.5), "sx"),
        (WalkParameters(sx_m=-0.3), "sx"),
        (WalkParameters(sy_m=0.05), "sy"),
        (WalkParameters(sy_m=0.4), "sy"),
        (WalkParameters(stheta_rad=math.radians(45.0)), "stheta"),
        (WalkParameters(sx_m=math.nan), "finite"),
    ],
)
def test_out_of_range_command_fails_the_check_naming_the_parameter(
    params: WalkParameters, name: str
) -> None:
    """The check validates commands written down in advance (scenario files)."""
    with pytest.raises(WalkParameterError, match=name):
        LIMITS.check(params)


def test_planner_raises_for_nan_but_clips_out_of_reach() -> None:
    _, right = stance_footsteps()
    with pytest.raises(WalkParameterError, match="finite"):
        next_footstep(right, WalkParameters(sx_m=math.nan), LIMITS)
    with pytest.raises(WalkParameterError, match="finite"):
        next_footstep(right, WalkParameters(), LIMITS, yaw_deficit_rad=math.inf)
    step, clip = next_footstep_clipped(right, WalkParameters(sx_m=0.5), LIMITS)
    assert clip is not None and clip.reasons == (ClipReason.REACH,)
    assert step.x_m == pytest.approx(LIMITS.sx_max_m, abs=POSITION_TOLERANCE_M)
    assert clip.applied.sx_m == pytest.approx(LIMITS.sx_max_m, abs=POSITION_TOLERANCE_M)
    assert clip.requested == WalkParameters(sx_m=0.5)


def test_limits_are_inclusive() -> None:
    for params in (
        WalkParameters(sx_m=LIMITS.sx_max_m),
        WalkParameters(sx_m=LIMITS.sx_min_m),
        WalkParameters(sy_m=LIMITS.sy_min_m),
        WalkParameters(sy_m=LIMITS.sy_max_m),
        WalkParameters(stheta_rad=-LIMITS.stheta_max_rad),
    ):
        LIMITS.check(params)
