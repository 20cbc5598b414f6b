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

from walker.planning.footsteps import Footstep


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
