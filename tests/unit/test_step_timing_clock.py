"""Step timing in walker's push recovery: the retimed swing clock and the reference DCM."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from walker.control.step_adjustment import _Override, clear_of_support, reference_dcm_xy
from walker.planning.footsteps import Footstep, StepLimits, sole_separation_m


def _override(t_warp: float, tau_warp: float, t_new: float, t_planned: float) -> _Override:
    return _Override(
        "right", t_new, t_warp, np.zeros((6, 2)), Footstep("right", 0.0, 0.0, 0.0),
        t_planned, t_warp, tau_warp, t_new - t_warp, Footstep("left", 0.0, 0.16, 0.0),
        StepLimits(),
    )  # fmt: skip


@given(
    t_warp=st.floats(3.0, 4.0),
    earlier=st.floats(0.01, 0.3),
    left=st.floats(0.16, 0.7),
)
def test_retimed_clock_runs_from_the_retiming_to_the_planned_touchdown(
    t_warp: float, earlier: float, left: float
) -> None:
    t_planned = t_warp + left
    t_new = t_planned - min(earlier, left - 0.15)
    o = _override(t_warp, t_warp, t_new, t_planned)
    assert o.clock_s(t_warp) == pytest.approx(t_warp)
    assert o.clock_s(t_new) == pytest.approx(t_planned)
    # Faster than real time in between, monotone, and on the ground after touchdown.
    times = np.linspace(t_warp, t_new, 9)
    clocks = np.array([o.clock_s(t) for t in times])
    assert np.all(np.diff(clocks) > 0.0)
    assert np.all(clocks - times >= -1e-12)
    assert o.clock_s(t_new + 0.05) == t_planned


def test_a_second_retiming_continues_the_clock_where_the_first_left_it() -> None:
    first = _override(3.8, 3.8, 4.0, 4.1)
    t = 3.9
    tau = first.clock_s(t)
    second = _override(t, tau, 3.95, 4.1)
    assert second.clock_s(t) == pytest.approx(tau)
    assert second.clock_s(3.95) == pytest.approx(4.1)


def test_a_step_on_time_keeps_the_pattern_clock() -> None:
    o = _override(3.8, 3.8, 4.1, 4.1)
    assert o.clock_s(3.9) == 3.9


def test_reference_dcm_of_a_uniform_motion_is_position_plus_velocity_over_omega() -> None:
    class _Pattern:
        dt_s = 0.005
        t = np.arange(0.0, 1.0, 0.005)
        com = np.stack([0.3 * t, -0.1 * t], axis=1)

        def index(self, t_s: float) -> int:
            return int(round(t_s / self.dt_s))

    omega = math.sqrt(9.81 / 0.7)
    xi = reference_dcm_xy(_Pattern(), 0.5, omega)  # type: ignore[arg-type]
    np.testing.assert_allclose(xi, [0.15 + 0.3 / omega, -0.05 - 0.1 / omega], atol=1e-12)


@given(
    x=st.floats(-0.5, 0.5),
    y=st.floats(-0.4, 0.4),
    yaw=st.floats(-0.6, 0.6),
    support_yaw=st.floats(-math.pi, math.pi),
    side=st.sampled_from(["left", "right"]),
)
def test_a_moved_swing_is_held_clear_of_the_support_sole(
    x: float, y: float, yaw: float, support_yaw: float, side: str
) -> None:
    """Wherever the quintic puts the moved swing, its sole is clear of the support sole
    by the clearance; a point already clear is not moved."""
    limits = StepLimits()
    support = Footstep("left" if side == "right" else "right", 0.1, -0.05, support_yaw)
    c, s = math.cos(support_yaw), math.sin(support_yaw)
    xy = np.array([support.x_m + c * x - s * y, support.y_m + s * x + c * y])
    swing_yaw = support_yaw + yaw
    held = clear_of_support(xy, swing_yaw, support, limits)
    sole = Footstep(side, float(held[0]), float(held[1]), swing_yaw)  # type: ignore[arg-type]
    assert sole_separation_m(sole, support, limits) >= limits.sole_clearance_m - 1e-9
    here = Footstep(side, float(xy[0]), float(xy[1]), swing_yaw)  # type: ignore[arg-type]
    if sole_separation_m(here, support, limits) >= limits.sole_clearance_m + 0.15:
        np.testing.assert_array_equal(held, xy)
    # Held out on the swing foot's own side of the support sole.
    outward = -s * (held[0] - support.x_m) + c * (held[1] - support.y_m)
    if not np.array_equal(held, xy):
        assert outward * (1.0 if side == "left" else -1.0) > 0.0
