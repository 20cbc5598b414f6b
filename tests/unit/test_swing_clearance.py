"""The swing sole stays clear of the support sole along the whole swing, not only where
it lands: over random joystick commands on every robot's reach (no MuJoCo)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from walker.planning.footsteps import (
    Footstep,
    StepLimits,
    WalkParameters,
    plan_footsteps_clipped,
    sole_separation_m,
    stance_footsteps,
)
from walker.planning.swing import VerticalEnds, clear_swing_trajectory

CLEARANCE_TOLERANCE_M = 5e-5
"""The swing may come this much inside the clearance in the last moments before a
landing that is itself at the clearance (the planner's bisection leaves it there)."""
SWING_SAMPLES = 41
LIMITS = {
    # The HRP-2L's, Talos's and G1's reach and soles (models/*/robot.toml) at their
    # home stance widths.
    "hrp2l": StepLimits(stance_width_m=0.16),
    "talos": StepLimits(
        stance_width_m=0.17, sole_length_m=0.21, sole_width_m=0.124, reach_inward_m=0.06
    ),
    "g1": StepLimits(
        sx_min_m=-0.15,
        sx_max_m=0.22,
        sy_min_m=0.20,
        sy_max_m=0.32,
        stheta_max_rad=math.radians(25.0),
        stance_width_m=0.237,
        reach_inward_m=0.05,
        sole_length_m=0.18,
        sole_width_m=0.07,
    ),  # fmt: skip
}


def _commands(limits: StepLimits) -> st.SearchStrategy[list[WalkParameters]]:
    one = st.builds(
        WalkParameters,
        sx_m=st.floats(limits.sx_min_m, limits.sx_max_m),
        sy_m=st.floats(limits.sy_min_m, limits.sy_max_m),
        stheta_rad=st.floats(-limits.stheta_max_rad, limits.stheta_max_rad),
    )
    return st.lists(one, min_size=2, max_size=8)


def _swing_is_clear(
    limits: StepLimits, commands: list[WalkParameters], ends: VerticalEnds | None = None
) -> None:
    left, right = stance_footsteps(0.0, 0.0, limits.stance_width_m)
    feet: dict[str, Footstep] = {"left": left, "right": right}
    support = right  # the left foot swings first
    plan = plan_footsteps_clipped(support, commands, limits)
    s = np.linspace(0.0, 1.0, SWING_SAMPLES)
    for landing in plan.steps:
        start = feet[landing.side]
        path = clear_swing_trajectory(start, landing, support, s, 0.05, limits, ends)
        if ends is not None:  # the bulge leaves the straight rise and descent straight
            rise, fall = s <= ends.liftoff, s >= 1.0 - ends.landing
            assert np.all(path[rise, :2] == path[0, :2])
            assert np.abs(path[fall, :2] - [landing.x_m, landing.y_m]).max() < 1e-12
        for x, y, _, yaw in path:
            pose = Footstep(landing.side, float(x), float(y), float(yaw))
            gap = sole_separation_m(pose, support, limits)
            assert gap >= limits.sole_clearance_m - CLEARANCE_TOLERANCE_M, (
                f"swing of {landing.side} passes {gap * 1e3:.1f} mm from the support sole "
                f"(from {start} to {landing}, support {support})"
            )
        feet[landing.side] = landing
        support = landing


@settings(max_examples=300, deadline=None)
@given(data=st.data(), robot=st.sampled_from(sorted(LIMITS)))
def test_the_swing_sole_stays_clear_of_the_support_sole(data: st.DataObject, robot: str) -> None:
    limits = LIMITS[robot]
    _swing_is_clear(limits, data.draw(_commands(limits)))


@settings(max_examples=100, deadline=None)
@given(data=st.data(), robot=st.sampled_from(sorted(LIMITS)))
def test_a_swing_with_vertical_ends_stays_clear_too(data: st.DataObject, robot: str) -> None:
    """Vertical ends with the walk's default timing on a 0.7 s swing (0.07 s up, 0.3 s
    down; the height does not matter in the plan view): the travel is shorter, so the
    blend cuts corners more sharply, and the bulge must still clear the support sole."""
    limits = LIMITS[robot]
    _swing_is_clear(limits, data.draw(_commands(limits)), VerticalEnds(0.03, 0.1, 0.3 / 0.7))
