"""Swing-foot trajectories that lift off and land with zero velocity and acceleration.

With the phase :math:`s \\in [0, 1]` of the swing, the horizontal position and the yaw
blend with the quintic :math:`h(s) = 10s^3 - 15s^4 + 6s^5`, and the height is

.. math::

    z(s) = h_{\\max} \\cdot 64\\, s^3 (1 - s)^3,

which peaks at :math:`h_{\\max}` at mid-swing. Both have zero first and second
derivatives at lift-off and touchdown: a sin(pi s) profile does not, and its jerk at
lift-off shows up as spikes in the multi-body ZMP.

**Vertical ends** (:class:`VerticalEnds`, the walk's ``landing_height_m``), for ground
the plan may not know. On a hidden step the plain profile meets the ground early while
the sole still moves forward and down (on the HRP-2L, 0.6 m/s forward and 0.3 m/s down
onto a 20 mm step, 140 ms early, short of its place): the sole strikes, stops short, and
the friction brakes the whole robot. With vertical ends the sole first rises straight
up to :math:`h_v` over the share :math:`\\sigma_0` of the swing, travels over the
middle, and comes straight down from :math:`h_v` over the last share
:math:`\\sigma_1`: with the travel phase
:math:`u = (s - \\sigma_0) / (1 - \\sigma_0 - \\sigma_1)` clipped to [0, 1],

.. math::

    z(s) = \\begin{cases}
    h_v\\, h(s / \\sigma_0) & s < \\sigma_0 \\\\
    h_v + (h_{\\max} - h_v)\\, 64\\, u^3 (1 - u)^3 & \\sigma_0 \\le s \\le 1 - \\sigma_1 \\\\
    h_v\\, \\big(1 - h((s - 1 + \\sigma_1) / \\sigma_1)\\big) & s > 1 - \\sigma_1
    \\end{cases}

and the horizontal position and the yaw blend with :math:`h(u)`. Every piece meets the
next at rest (zero velocity and acceleration), the peak is still :math:`h_{\\max}`, and
a sole that meets ground up to :math:`h_v` above its plan meets it over its landing,
with no horizontal speed. A riser just ahead of the toe at lift-off is cleared the same
way. The price is a faster travel: on the flat floor the ZMP error grows (the README's
"Terrain" gives the figures), so the shape is for unknown ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker.planning.footsteps import Footstep, Side, StepLimits, sole_separation_m


def quintic_blend(s: np.ndarray) -> np.ndarray:
    """:math:`h(s) = 10s^3 - 15s^4 + 6s^5` for s clipped to [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def height_profile(s: np.ndarray, height_m: float) -> np.ndarray:
    """:math:`z(s) = h_{\\max}\\, 64\\, s^3 (1-s)^3` for s clipped to [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return height_m * 64.0 * (s * (1.0 - s)) ** 3


@dataclass(frozen=True)
class VerticalEnds:
    """A swing's straight rise and descent (the module's docstring).

    Attributes:
        height_m: :math:`h_v`, the height the sole rises to before it travels and comes
            down from after, m.
        liftoff: :math:`\\sigma_0`, the share of the swing rising to :math:`h_v`.
        landing: :math:`\\sigma_1`, the share of the swing coming down from it.
    """

    height_m: float
    liftoff: float
    landing: float

    def __post_init__(self) -> None:
        if not (self.height_m > 0.0 and self.liftoff > 0.0 and self.landing > 0.0):
            raise ValueError(f"vertical ends need positive height and shares, got {self}")
        if self.liftoff + self.landing >= 1.0:
            raise ValueError(f"vertical ends leave no travel: {self}")

    def travel_phase(self, s: np.ndarray) -> np.ndarray:
        """:math:`u = (s - \\sigma_0) / (1 - \\sigma_0 - \\sigma_1)` clipped to [0, 1]."""
        span = 1.0 - self.liftoff - self.landing
        return np.clip((np.asarray(s, dtype=float) - self.liftoff) / span, 0.0, 1.0)

    def height(self, s: np.ndarray, height_m: float) -> np.ndarray:
        """:math:`z(s)` for a peak of ``height_m`` (the module's docstring), m."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
        h_v = self.height_m
        rise = h_v * quintic_blend(s / self.liftoff)
        travel = h_v + height_profile(self.travel_phase(s), height_m - h_v)
        fall = h_v * (1.0 - quintic_blend((s - 1.0 + self.landing) / self.landing))
        return np.where(s < self.liftoff, rise, np.where(s <= 1.0 - self.landing, travel, fall))


def wrap_angle(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def swing_trajectory(
    start: Footstep,
    end: Footstep,
    s: np.ndarray,
    height_m: float,
    ends: VerticalEnds | None = None,
) -> np.ndarray:
    """Sole-centre poses along a swing.

    Args:
        start: Pose at lift-off.
        end: Pose at touchdown (the planned foot place).
        s: Swing phase samples in [0, 1], shape (N,).
        height_m: Clearance at mid-swing.
        ends: Rise and land straight (:class:`VerticalEnds`); ``None`` for the plain
            profile.

    Returns:
        Array of shape (N, 4): x, y, z of the sole centre and yaw.
    """
    if ends is None:
        h = quintic_blend(s)
        z = height_profile(s, height_m)
    else:
        h = quintic_blend(ends.travel_phase(s))
        z = ends.height(s, height_m)
    out = np.empty((len(s), 4))
    out[:, 0] = start.x_m + h * (end.x_m - start.x_m)
    out[:, 1] = start.y_m + h * (end.y_m - start.y_m)
    out[:, 2] = z
    out[:, 3] = start.yaw_rad + h * wrap_angle(end.yaw_rad - start.yaw_rad)
    return out


def _separation_lower_bound_m(
    path: np.ndarray, support: Footstep, limits: StepLimits
) -> np.ndarray:
    """A cheap lower bound of the plan-view sole separation along a path, shape (N,).

    The separating axes of the support sole: the swing sole's centre in the support
    frame, minus both half-extents along each axis (a sole turned by psi reaches
    :math:`(L/2)|\\cos\\psi| + (W/2)|\\sin\\psi|` along x and
    :math:`(L/2)|\\sin\\psi| + (W/2)|\\cos\\psi|` along y).
    """
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    dx, dy = path[:, 0] - support.x_m, path[:, 1] - support.y_m
    x_local, y_local = c * dx + s * dy, -s * dx + c * dy
    psi = path[:, 3] - support.yaw_rad
    half_l, half_w = 0.5 * limits.sole_length_m, 0.5 * limits.sole_width_m
    cos_p, sin_p = np.abs(np.cos(psi)), np.abs(np.sin(psi))
    gap_x = np.abs(x_local) - half_l - (half_l * cos_p + half_w * sin_p)
    gap_y = np.abs(y_local) - half_w - (half_l * sin_p + half_w * cos_p)
    return np.maximum(gap_x, gap_y)


def _min_separation_m(path: np.ndarray, support: Footstep, limits: StepLimits) -> tuple[float, int]:
    """The least plan-view separation of the swing sole from the support sole (m), and
    the sample where it is."""
    bound = _separation_lower_bound_m(path, support, limits)
    close = np.flatnonzero(bound < limits.sole_clearance_m)
    if close.size == 0:
        return float(np.min(bound)), int(np.argmin(bound))
    side: Side = "left" if support.side == "right" else "right"
    gaps = [
        sole_separation_m(
            Footstep(side, float(path[i, 0]), float(path[i, 1]), float(path[i, 3])),
            support,
            limits,
        )
        for i in close
    ]
    k = int(np.argmin(gaps))
    return gaps[k], int(close[k])


CLEARANCE_BULGE_ITERATIONS = 40
"""Tries at widening a swing's outward bulge until it clears the support sole."""


def clear_swing_trajectory(
    start: Footstep,
    end: Footstep,
    support: Footstep,
    s: np.ndarray,
    height_m: float,
    limits: StepLimits,
    ends: VerticalEnds | None = None,
) -> np.ndarray:
    """:func:`swing_trajectory`, bulged outward where it would pass the support sole
    closer than ``limits.sole_clearance_m``.

    Lift-off and landing are clear of the support sole (the footstep planner sees to
    that), but the blend between them can cut the corner of a turn. The bulge is
    :math:`a\\, b(s)` along the support sole's outward lateral axis (the swing foot's
    side of it), with :func:`bulge_profile` peaking where the blend passes closest:
    zero in position, velocity and acceleration at lift-off and touchdown like the
    height; ``a`` grows until the swing clears.

    Args:
        start: Pose at lift-off.
        end: Pose at touchdown.
        support: The support sole during the swing.
        s: Swing phase samples in [0, 1], shape (N,).
        height_m: Clearance at mid-swing.
        limits: The soles' size and the clearance.
        ends: Rise and land straight (:class:`VerticalEnds`); the bulge then runs on
            the travel phase, so the ends stay vertical.

    Returns:
        Shape (N, 4): x, y, z of the sole centre and yaw.
    """
    path = swing_trajectory(start, end, s, height_m, ends)
    if len(s) == 0:
        return path
    # Where the sole is checked: the samples, and a fine grid (the samples of a short
    # swing may straddle its closest point).
    s_grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, 81), s]))
    grid = swing_trajectory(start, end, s_grid, height_m, ends)
    # The bulge runs on the travel phase: with vertical ends it leaves them vertical.
    u_grid, u = (s_grid, s) if ends is None else (ends.travel_phase(s_grid), ends.travel_phase(s))

    # Lift-off and landing are the footstep planner's (clear to its round-off): the
    # bulge, zero there, serves the path between.
    clearance = limits.sole_clearance_m - 1e-7
    gap, at = _min_separation_m(grid[1:-1], support, limits)
    if gap >= clearance:
        return path
    outward = 1.0 if start.side == "left" else -1.0
    direction = outward * np.array([-math.sin(support.yaw_rad), math.cos(support.yaw_rad)])
    # Bumps, each peaking where the swing passes closest now, until it clears.
    bumps: list[tuple[float, float]] = []
    bulged = grid.copy()
    for _ in range(CLEARANCE_BULGE_ITERATIONS):
        amplitude, peak = 1.5 * (clearance - gap) + 1e-5, float(u_grid[1 + at])
        bumps.append((amplitude, peak))
        bulged[:, :2] += (amplitude * bulge_profile(u_grid, peak))[:, None] * direction
        gap, at = _min_separation_m(bulged[1:-1], support, limits)
        if gap >= clearance:
            break
    for amplitude, peak in bumps:
        path[:, :2] += (amplitude * bulge_profile(u, peak))[:, None] * direction
    return path


def bulge_profile(s: np.ndarray, peak_s: float) -> np.ndarray:
    """:math:`s^p (1 - s)^q`, scaled to 1 at its peak :math:`s^* = p / (p + q)`.

    The smaller exponent is 3, so position, velocity and acceleration are zero at both
    ends; ``peak_s`` is held to [0.05, 0.95].
    """
    peak = min(max(peak_s, 0.05), 0.95)
    p, q = (3.0 * peak / (1.0 - peak), 3.0) if peak >= 0.5 else (3.0, 3.0 * (1.0 - peak) / peak)
    s = np.clip(s, 0.0, 1.0)
    return (s**p * (1.0 - s) ** q) / (peak**p * (1.0 - peak) ** q)
