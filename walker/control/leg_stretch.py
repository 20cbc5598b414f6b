"""The pelvis lowered where the pattern would stretch a leg beyond its reach.

The cart-table model holds the CoM at a constant height; the legs do not always let it.
After a fast step, a turn or a change of speed, the pattern's CoM can run so far ahead
of (or aside from) the support foot that the support leg would have to be longer than
it is: the knee straightens into its limit, the IK loses the target, and the robot
falls. Lowering the pelvis there keeps the knee bent, at the price of a small vertical
motion that the cart-table model leaves out and the multi-body correction sees.

For each leg and sample, with the hip point :math:`h` (the first hip joint), the ankle
point :math:`a` (the last ankle joint) and the straight leg's length :math:`L`
(:class:`~walker.model.LegSpan`), the largest allowed hip-ankle distance is
:math:`\\kappa L`. The hip must come down by

.. math:: \\delta = (h_z - a_z) - \\sqrt{(\\kappa L)^2 - |h_{xy} - a_{xy}|^2}

where positive. The drop over the horizon is the larger leg's :math:`\\delta`, capped at
``max_drop_m``, made smooth without falling below it: a running maximum over
:math:`2(r_1 + r_2) + 1` samples, then two running means of :math:`2 r_1 + 1` and
:math:`2 r_2 + 1` samples (a mean of values that are all at least :math:`\\delta(t)`
is at least :math:`\\delta(t)`). For HRP-2's legs (thigh = shank), :math:`\\kappa =
\\cos(\\theta_{knee} / 2)`: the default 0.98 keeps the knee bent by at least 23°. The
whole horizon counts: a stretch two steps ahead starts lowering the pelvis now, and the
multi-body correction plans the CoM for it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d

from walker.model import LegSpan
from walker.robots.leg_ik import rot_z


@dataclass(frozen=True)
class StretchLimits:
    """How far a leg may stretch, and how the pelvis drop is shaped.

    Attributes:
        stretch_ratio: :math:`\\kappa`, the largest hip-ankle distance over the straight
            leg's length (< 1).
        max_drop_m: The largest drop, m.
        smoothing_s: The drop's rise time (the two running means' total width), s.
    """

    stretch_ratio: float = 0.98
    max_drop_m: float = 0.08
    smoothing_s: float = 0.4


def needed_drop_m(
    pelvis_world: np.ndarray,
    pelvis_yaw_rad: np.ndarray,
    soles: Mapping[Any, np.ndarray],
    spans: Mapping[Any, LegSpan],
    stretch_ratio: float,
) -> np.ndarray:
    """The drop :math:`\\delta` each sample needs, before smoothing and capping.

    Args:
        pelvis_world: Pelvis positions, shape (N, 3), m.
        pelvis_yaw_rad: Pelvis yaws, shape (N,).
        soles: Per side, sole poses (x, y, z, yaw), shape (N, 4) (flat soles).
        spans: Per side, the leg's straight span.
        stretch_ratio: :math:`\\kappa`.

    Returns:
        Shape (N,), m, >= 0.
    """
    R_pelvis = rot_z(pelvis_yaw_rad)
    need = np.zeros(len(pelvis_yaw_rad))
    for side, span in spans.items():
        sole = soles[side]
        hip = pelvis_world + R_pelvis @ span.hip_in_pelvis_m
        ankle = sole[:, :3] + rot_z(sole[:, 3]) @ span.ankle_in_sole_m
        reach = stretch_ratio * span.length_m
        horizontal_sq = np.sum((hip[:, :2] - ankle[:, :2]) ** 2, axis=1)
        height = hip[:, 2] - ankle[:, 2]
        allowed = np.sqrt(np.maximum(reach * reach - horizontal_sq, 0.0))
        need = np.maximum(need, height - allowed)
    return need


def smoothed_drop_m(need_m: np.ndarray, dt_s: float, limits: StretchLimits) -> np.ndarray:
    """The drop over a horizon: ``need_m`` capped, then raised to a smooth envelope.

    Returns an all-zero array, the same object each call shape, when nothing is needed
    (so a walk that never stretches a leg is unchanged to the bit).
    """
    need = np.minimum(np.maximum(need_m, 0.0), limits.max_drop_m)
    if not need.any():
        return np.zeros_like(need)
    r1 = max(1, int(round(0.25 * limits.smoothing_s / dt_s)))
    r2 = r1
    envelope = maximum_filter1d(need, size=2 * (r1 + r2) + 1, mode="nearest")
    envelope = uniform_filter1d(envelope, size=2 * r1 + 1, mode="nearest")
    return uniform_filter1d(envelope, size=2 * r2 + 1, mode="nearest")
