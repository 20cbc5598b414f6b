"""Swing-foot trajectories: endpoints, rest at lift-off and touchdown, height, yaw wrap."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.planning.config import WalkConfig
from walker.planning.footsteps import Footstep
from walker.planning.swing import (
    VerticalEnds,
    height_profile,
    quintic_blend,
    swing_trajectory,
    wrap_angle,
)

SWING_S = 0.7  # T_sup: the swing phase s = t / T_sup
HEIGHT_M = 0.05
POSITION_TOLERANCE_M = 1e-12
ANGLE_TOLERANCE_RAD = 1e-12
FD_STEP_S = 1e-4
# Central differences across lift-off (s < 0 is the foot at rest): the first nonzero
# terms are O(h^2) in velocity and O(h) in acceleration; for h = 0.1 ms they are
# ~1e-7 m/s and ~1e-3 m/s^2, far below what a nonzero derivative would give
# (sin(pi s) lifts off at pi h_max / T_sup = 0.22 m/s).
VELOCITY_TOLERANCE_M_S = 1e-6
ACCELERATION_TOLERANCE_M_S2 = 1e-2

START = Footstep("left", 0.0, 0.08, math.radians(10.0))
END = Footstep("left", 0.4, 0.12, math.radians(25.0))


def poses_at(t_s: np.ndarray, start: Footstep = START, end: Footstep = END) -> np.ndarray:
    return swing_trajectory(start, end, t_s / SWING_S, HEIGHT_M)


def test_endpoints_are_exact() -> None:
    poses = poses_at(np.array([0.0, SWING_S]))
    assert poses[0] == pytest.approx([START.x_m, START.y_m, 0.0, START.yaw_rad], abs=1e-15)
    assert poses[1] == pytest.approx([END.x_m, END.y_m, 0.0, END.yaw_rad], abs=1e-15)


@pytest.mark.parametrize("t_event_s", [0.0, SWING_S], ids=["lift-off", "touchdown"])
def test_rest_at_lift_off_and_touchdown(t_event_s: float) -> None:
    h = FD_STEP_S
    p = poses_at(np.array([t_event_s - h, t_event_s, t_event_s + h]))[:, :3]
    velocity = (p[2] - p[0]) / (2.0 * h)
    acceleration = (p[2] - 2.0 * p[1] + p[0]) / (h * h)
    assert np.max(np.abs(velocity)) < VELOCITY_TOLERANCE_M_S
    assert np.max(np.abs(acceleration)) < ACCELERATION_TOLERANCE_M_S2


def test_derivatives_are_smooth_inside_the_swing() -> None:
    """No jumps anywhere: the finite-difference acceleration varies continuously."""
    t = np.arange(-0.05, SWING_S + 0.05, FD_STEP_S)
    p = poses_at(t)[:, :3]
    acceleration = (p[2:] - 2.0 * p[1:-1] + p[:-2]) / FD_STEP_S**2
    # The jerk is bounded by its analytic peak, at lift-off: 60 |dx| / T^3 = 70 m/s^3 for the
    # quintic over 0.4 m, and 6 * 64 h / T^3 = 56 m/s^3 for the height.
    jerk_m_s3 = np.abs(np.diff(acceleration, axis=0)) / FD_STEP_S
    assert np.max(jerk_m_s3) < 1.05 * 60.0 * 0.4 / SWING_S**3


@pytest.mark.parametrize(("s", "fraction"), [(0.25, 27.0 / 64.0), (0.5, 1.0), (0.75, 27.0 / 64.0)])
def test_height_at_quarter_half_and_three_quarters(s: float, fraction: float) -> None:
    """64 s^3 (1 - s)^3 h: 27/64 h at s = 1/4 and 3/4, the full height at mid-swing."""
    z = poses_at(np.array([s * SWING_S]))[0, 2]
    assert z == pytest.approx(fraction * HEIGHT_M, abs=POSITION_TOLERANCE_M)
    assert height_profile(np.array([s]), HEIGHT_M)[0] == pytest.approx(z, abs=1e-15)


def test_horizontal_blend_is_the_quintic() -> None:
    s = np.linspace(0.0, 1.0, 11)
    expected = 10 * s**3 - 15 * s**4 + 6 * s**5
    assert quintic_blend(s) == pytest.approx(expected, abs=1e-12)
    poses = swing_trajectory(START, END, s, HEIGHT_M)
    assert poses[:, 0] == pytest.approx(0.4 * expected, abs=POSITION_TOLERANCE_M)
    assert poses[5, 0] == pytest.approx(0.2, abs=POSITION_TOLERANCE_M)  # halfway at s = 1/2


def test_yaw_interpolates_through_the_short_way_round() -> None:
    start = Footstep("right", 0.0, 0.0, math.radians(170.0))
    end = Footstep("right", 0.2, 0.0, math.radians(-170.0))
    s = np.linspace(0.0, 1.0, 21)
    yaw = swing_trajectory(start, end, s, HEIGHT_M)[:, 3]
    # Through 180 deg, not back through 0: monotonic over a 20 deg arc.
    assert np.all(np.diff(yaw) >= 0.0)
    assert yaw[-1] - yaw[0] == pytest.approx(math.radians(20.0), abs=ANGLE_TOLERANCE_RAD)
    assert abs(wrap_angle(yaw[10])) == pytest.approx(math.pi, abs=ANGLE_TOLERANCE_RAD)
    assert wrap_angle(yaw[-1]) == pytest.approx(end.yaw_rad, abs=ANGLE_TOLERANCE_RAD)


def test_wrap_angle_range() -> None:
    for angle in (0.0, 3.0, -3.0, 7.0, -7.0, 100.0):
        wrapped = wrap_angle(angle)
        assert -math.pi <= wrapped < math.pi
        assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-12)
        assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-12)


# Vertical ends: 40 mm straight up over 0.07 s and down over 0.3 s of a 0.7 s swing,
# the walk's defaults for a hidden step.
ENDS = VerticalEnds(0.04, 0.07 / SWING_S, 0.3 / SWING_S)
ENDS_HEIGHT_M = 0.07


def ends_at(t_s: np.ndarray) -> np.ndarray:
    return swing_trajectory(START, END, t_s / SWING_S, ENDS_HEIGHT_M, ENDS)


@pytest.mark.parametrize(
    "t_event_s",
    [0.0, 0.07, SWING_S - 0.3, SWING_S],
    ids=["lift-off", "rise-travel", "travel-descent", "touchdown"],
)
def test_vertical_ends_meet_at_rest(t_event_s: float) -> None:
    """Each piece of the profile starts and ends with zero velocity and acceleration."""
    h = FD_STEP_S
    p = ends_at(np.array([t_event_s - h, t_event_s, t_event_s + h]))[:, :3]
    velocity = (p[2] - p[0]) / (2.0 * h)
    acceleration = (p[2] - 2.0 * p[1] + p[0]) / (h * h)
    # The rise's jerk, 60 h_v / T^3 = 7e3 m/s^3 over 0.07 s, leaves the one-sided
    # differences at 0.1 ms some 6e-6 m/s and 0.7 m/s^2; the descent's peak speed is
    # 1.875 h_v / T = 0.25 m/s.
    assert np.max(np.abs(velocity)) < 1e-5
    assert np.max(np.abs(acceleration)) < 1.0


def test_vertical_ends_are_vertical_and_keep_the_peak() -> None:
    """The sole does not move in the plan view while it rises to h_v or comes down from
    it; it travels at h_v or above and peaks at the walk's height at mid-travel."""
    t = np.linspace(0.0, SWING_S, 1401)
    p = ends_at(t)
    rising, falling = t <= 0.07, t >= SWING_S - 0.3
    assert np.all(p[rising, :2] == p[0, :2]) and np.all(p[rising, 3] == START.yaw_rad)
    assert p[falling, :2] == pytest.approx(np.tile([END.x_m, END.y_m], (falling.sum(), 1)))
    assert np.all(np.diff(p[rising, 2]) >= 0.0) and np.all(np.diff(p[falling, 2]) <= 0.0)
    travel = ~rising & ~falling
    assert np.min(p[travel, 2]) >= 0.04 - POSITION_TOLERANCE_M
    mid = 0.07 + 0.5 * (SWING_S - 0.37)
    assert ends_at(np.array([mid]))[0, 2] == pytest.approx(ENDS_HEIGHT_M, abs=1e-12)
    assert np.max(p[:, 2]) == pytest.approx(ENDS_HEIGHT_M, abs=1e-12)
    assert p[0, :3] == pytest.approx([START.x_m, START.y_m, 0.0], abs=1e-15)
    assert p[-1, :3] == pytest.approx([END.x_m, END.y_m, 0.0], abs=1e-15)


def test_a_hidden_step_is_met_over_the_landing() -> None:
    """The plain profile meets ground 20 mm up 2.6 cm short of this 0.4 m swing's
    landing, still moving; with vertical ends the sole is over its landing."""
    t = np.linspace(0.0, SWING_S, 14001)
    for ends, short_m in ((None, 0.02), (ENDS, 0.0)):
        p = swing_trajectory(START, END, t / SWING_S, ENDS_HEIGHT_M, ends)
        k = int(np.flatnonzero((p[:, 2] <= 0.02) & (t > 0.35))[0])  # meets a 20 mm step
        short = math.hypot(END.x_m - p[k, 0], END.y_m - p[k, 1])
        if ends is None:
            assert short > short_m
        else:
            assert short == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    ("fields", "key"),
    [
        ({"landing_height_m": 0.06, "step_height_m": 0.05}, "landing_height_m"),
        ({"landing_height_m": 0.04, "liftoff_s": 0.035}, "liftoff_s"),
        ({"landing_height_m": 0.04, "single_support_s": 0.5}, "landing_s"),
        ({"landing_height_m": -0.01}, "landing_height_m"),
    ],
)
def test_vertical_ends_are_validated(fields: dict[str, float], key: str) -> None:
    from walker.errors import FieldError

    with pytest.raises(FieldError, match=rf"^{key}:"):
        WalkConfig(**fields)  # type: ignore[arg-type]
    WalkConfig(single_support_s=0.5)  # the timing binds only with landing_height_m
