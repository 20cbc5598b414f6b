"""Known terrain: the plan's sole and pelvis targets lifted onto the ground the planner
is told of.

The footstep planner and the cart-table pattern work on the flat floor (x, y and yaw
of each footstep, a CoM at constant height). On known terrain
(:meth:`Terrain.known() <walker.terrain.Terrain.known>`) each target at sample k is
lifted from the terrain query:

* a **supporting sole** stands at the ground height under its centre, :math:`h(x, y)`,
  tilted to the ground normal there (a pitch about the sole's own y axis);
* a **swing** from a sole at :math:`(x_0, h_0)` to one at :math:`(x_1, h_1)` over
  terrain rises to :math:`H = \\max(h_0, h_1, h_{path}) + c`, where :math:`h_{path}` is
  the highest ground under the sole (heel to toe) along the straight path and
  :math:`c` the walk's ``step_height_m``, moves across at that height and comes down:

  .. math::

      z(s) = \\min\\big(h_0 + (H - h_0)\\, q(s / \\sigma),\\;
                        h_1 + (H - h_1)\\, q((1 - s) / \\sigma)\\big), \\qquad
      x(s) = x_0 + (x_1 - x_0)\\, q\\Big(\\frac{s - \\sigma_x}{1 - 2\\sigma_x}\\Big),

  with the quintic :math:`q` of :mod:`walker.planning.swing` (zero velocity and
  acceleration at both ends), :data:`RISE_FRACTION` σ and :data:`HOLD_FRACTION`
  :math:`\\sigma_x`: the sole is most of the way up before it moves forward, so the toe
  clears a riser a few millimetres ahead of it, and down only once it is over its
  tread. A swing over flat floor only keeps the plan's path;
* the **pelvis** is lifted by a smooth ground reference
  :math:`z_g(t) = \\tfrac12 (g_L(t) + g_R(t))`, where :math:`g_s` is the ground height
  of sole s in support and :math:`g_s = h_0 + (h_1 - h_0)\\, q(s)` across its swing: the
  CoM keeps its height z_c above the mean ground of the feet. The cart-table's
  horizontal ZMP equation :math:`p = x - (z_c / g)\\, \\ddot x` then holds only up to
  the vertical acceleration: :math:`p = x - z_c \\ddot x / (g + \\ddot z_g)`, an error of
  :math:`(x - p)\\, \\ddot z_g / g` (:meth:`KnownTerrainTargets.ground_reference_m` lets
  a run measure :math:`\\ddot z_g`).

Pure numpy (the terrain and the pattern's samples); the loop applies it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from walker.control.records import SupportPhase
from walker.control.targets import BodyTargets
from walker.planning.footsteps import Side
from walker.planning.pattern import Pattern
from walker.planning.swing import quintic_blend
from walker.terrain import Terrain

RISE_FRACTION = 0.4
"""σ: share of the swing over which the sole rises to its crossing height (and, at the
end, comes down)."""
HOLD_FRACTION = 0.2
"""σ_x: share of the swing at each end with no horizontal motion."""
PATH_SAMPLES = 24
"""Points along a swing's straight path at which the ground under the sole is read."""


def _q(s: float) -> float:
    return float(quintic_blend(np.array(s)))


class KnownTerrainTargets:
    """Lifts the plan's targets onto known terrain.

    Args:
        terrain: The terrain the planner is told of (not flat).
        clearance_m: Height of a swing above the highest ground it crosses, m.
        sole_length_m: The sole's length (its heel and toe are checked), m.
    """

    def __init__(self, terrain: Terrain, clearance_m: float, sole_length_m: float) -> None:
        self.terrain = terrain
        self.clearance_m = clearance_m
        self.half_length_m = 0.5 * sole_length_m

    def _height(self, x: float, y: float) -> float:
        return float(self.terrain.height_m(x, y))

    def _pitch(self, x: float, y: float, yaw: float) -> float:
        """The pitch about the sole's y axis that lays it on the ground normal."""
        n = self.terrain.normal(x, y)
        along = math.cos(yaw) * float(n[0]) + math.sin(yaw) * float(n[1])
        return math.atan2(along, float(n[2]))

    def _swing(self, pattern: Pattern, k: int, side: Side) -> tuple[int, int] | None:
        """The samples ``(k0, k1)`` of the double support before and after the swing
        of ``side`` under way at ``k``, or ``None`` if it is not swinging."""
        codes = pattern.sampled.support
        other = SupportPhase.RIGHT if side == "left" else SupportPhase.LEFT
        if int(codes[k]) != other:
            return None
        before = np.flatnonzero(codes[:k] != other)
        after = np.flatnonzero(codes[k:] != other)
        k0 = int(before[-1]) if before.size else 0
        k1 = k + int(after[0]) if after.size else len(codes) - 1
        return k0, k1

    def _path_height(self, p0: np.ndarray, p1: np.ndarray, yaw: float) -> float:
        """The highest ground under the sole (heel to toe) along the straight path."""
        s = np.linspace(0.0, 1.0, PATH_SAMPLES)
        x = p0[0] + s * (p1[0] - p0[0])
        y = p0[1] + s * (p1[1] - p0[1])
        c, si = math.cos(yaw), math.sin(yaw)
        heights = [
            self.terrain.height_m(x + d * c, y + d * si)
            for d in (-self.half_length_m, 0.0, self.half_length_m)
        ]
        return float(np.max(heights))

    def apply(
        self, pattern: Pattern, k: int, targets: BodyTargets
    ) -> tuple[BodyTargets, dict[Side, float]]:
        """The targets at sample ``k`` on the terrain.

        Returns:
            The lifted targets, and each sole's pitch (rad) to lay it on the ground.
        """
        k = min(k, len(pattern.t) - 1)
        sampled = {"left": pattern.sampled.left_foot, "right": pattern.sampled.right_foot}
        soles: dict[str, np.ndarray] = {}
        pitch: dict[Side, float] = {}
        ground: dict[Side, float] = {}
        for side in ("left", "right"):
            sole = targets.soles[side].copy()
            swing = self._swing(pattern, k, side)
            if swing is None:
                h = self._height(float(sole[0]), float(sole[1]))
                sole[2] += h
                pitch[side] = self._pitch(float(sole[0]), float(sole[1]), float(sole[3]))
                ground[side] = h
                soles[side] = sole
                continue
            k0, k1 = swing
            s = (k - k0) / max(k1 - k0, 1)
            p0, p1 = sampled[side][k0], sampled[side][k1]
            h0 = self._height(float(p0[0]), float(p0[1]))
            h1 = self._height(float(p1[0]), float(p1[1]))
            ground[side] = h0 + (h1 - h0) * _q(s)
            path = self._path_height(p0, p1, float(sole[3]))
            pitch0 = self._pitch(float(p0[0]), float(p0[1]), float(p0[3]))
            pitch1 = self._pitch(float(p1[0]), float(p1[1]), float(p1[3]))
            pitch[side] = pitch0 + (pitch1 - pitch0) * _q(s)
            if path == 0.0:  # over the flat floor: the plan's own swing
                soles[side] = sole
                continue
            top = max(h0, h1, path) + self.clearance_m
            up = h0 + (top - h0) * _q(s / RISE_FRACTION)
            down = h1 + (top - h1) * _q((1.0 - s) / RISE_FRACTION)
            u = _q((s - HOLD_FRACTION) / (1.0 - 2.0 * HOLD_FRACTION))
            sole[0] = p0[0] + u * (p1[0] - p0[0])
            sole[1] = p0[1] + u * (p1[1] - p0[1])
            sole[2] = min(up, down)
            soles[side] = sole
        pelvis = targets.p_world_pelvis.copy()
        pelvis[2] += 0.5 * (ground["left"] + ground["right"])
        return replace(targets, p_world_pelvis=pelvis, soles=soles), pitch

    def ground_reference_m(self, pattern: Pattern, k: int, targets: BodyTargets) -> float:
        """The ground reference :math:`z_g` at sample ``k``, m."""
        lifted, _ = self.apply(pattern, k, targets)
        return float(lifted.p_world_pelvis[2] - targets.p_world_pelvis[2])
