"""Swing-foot trajectories that lift off and land with zero velocity and acceleration.

With the phase :math:`s \\in [0, 1]` of the swing, the horizontal position and the yaw
blend with the quintic :math:`h(s) = 10s^3 - 15s^4 + 6s^5`, and the height is

.. math::

    z(s) = h_{\\max} \\cdot 64\\, s^3 (1 - s)^3,

which peaks at :math:`h_{\\max}` at mid-swing. Both have zero first and second
derivatives at lift-off and touchdown: a sin(pi s) profile does not, and its jerk at
lift-off shows up as spikes in the multi-body ZMP.
"""

from __future__ import annotations

import math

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


def wrap_angle(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def swing_trajectory(start: Footstep, end: Footstep, s: np.ndarray, height_m: float) -> np.ndarray:
    """Sole-centre poses along a swing.

    Args:
        start: Pose at lift-off.
        end: Pose at touchdown (the planned foot place).
        s: Swing phase samples in [0, 1], shape (N,).
        height_m: Clearance at mid-swing.

    Returns:
        Array of shape (N, 4): x, y, z of the sole centre and yaw.
    """
    h = quintic_blend(s)
    out = np.empty((len(s), 4))
    out[:, 0] = start.x_m + h * (end.x_m - start.x_m)
    out[:, 1] = start.y_m + h * (end.y_m - start.y_m)
    out[:, 2] = height_profile(s, height_m)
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

    Returns:
        Shape (N, 4): x, y, z of the sole centre and yaw.
    """
    path = swing_trajectory(start, end, s, height_m)
    if len(s) == 0:
        return path
    # Where the sole is checked: the samples, and a fine grid (the samples of a short
    # swing may straddle its closest point).
    s_grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, 81), s]))
    grid = swing_trajectory(start, end, s_grid, height_m)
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
        amplitude, peak_s = 1.5 * (clearance - gap) + 1e-5, float(s_grid[1 + at])
        bumps.append((amplitude, peak_s))
        bulged[:, :2] += (amplitude * bulge_profile(s_grid, peak_s))[:, None] * direction
        gap, at = _min_separation_m(bulged[1:-1], support, limits)
        if gap >= clearance:
            break
    for amplitude, peak_s in bumps:
        path[:, :2] += (amplitude * bulge_profile(s, peak_s))[:, None] * direction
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
