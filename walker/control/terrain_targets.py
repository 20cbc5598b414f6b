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
  a run measure :math:`\\ddot z_g`). The multi-body correction
  (:class:`~walker.control.multibody.MultibodyZmp`) runs on the lifted horizon
  (:meth:`KnownTerrainTargets.horizon`), so the pattern's CoM takes that error up, with
  the lifted swing's.

Pure numpy (the terrain and the pattern's samples); the loop applies it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from walker.control.targets import BodyTargets
from walker.planning.footsteps import Side
from walker.planning.pattern import Pattern
from walker.planning.support import SupportPhase
from walker.planning.swing import quintic_blend
from walker.terrain import Terrain

RISE_FRACTION = 0.4
"""σ: share of the swing over which the sole rises to its crossing height (and, at the
end, comes down)."""
HOLD_FRACTION = 0.2
"""σ_x: share of the swing at each end with no horizontal motion."""
PATH_SAMPLES = 24
"""Points along a swing's straight path at which the ground under the sole is read."""


@dataclass(frozen=True)
class LiftedSamples:
    """Sole and pelvis targets of some samples of a pattern, lifted onto the terrain.

    Attributes:
        soles: Per side, sole centre x, y, z (m) and yaw (rad), shape (M, 4).
        pitch_rad: Per side, the pitch that lays the sole on the ground, shape (M,).
        ground_m: Per side, the ground height the sole stands on (across a swing, the
            blend of its two ground heights), shape (M,); the pelvis is lifted by
            their mean.
    """

    soles: dict[Side, np.ndarray]
    pitch_rad: dict[Side, np.ndarray]
    ground_m: dict[Side, np.ndarray]

    @property
    def pelvis_lift_m(self) -> np.ndarray:
        """The ground reference :math:`z_g`: the mean ground of the feet, shape (M,)."""
        return 0.5 * (self.ground_m["left"] + self.ground_m["right"])


def swing_bounds(codes: np.ndarray, other: int) -> tuple[np.ndarray, np.ndarray]:
    """For every sample, the last sample before it and the first from it on whose
    support code is not ``other`` (0 and N - 1 where there is none): a swing's double
    supports on either side."""
    n = len(codes)
    index = np.arange(n)
    not_other = codes != other
    before = np.maximum.accumulate(np.where(not_other, index, -1))
    before = np.concatenate([[-1], before[:-1]])  # strictly before
    after = np.minimum.accumulate(np.where(not_other, index, n)[::-1])[::-1]
    return np.maximum(before, 0), np.where(after == n, n - 1, after)


def swing_bounds_by_side(codes: np.ndarray) -> dict[Side, tuple[np.ndarray, np.ndarray]]:
    """:func:`swing_bounds` of each foot's swings (the other foot's single supports)."""
    return {
        "left": swing_bounds(codes, int(SupportPhase.RIGHT)),
        "right": swing_bounds(codes, int(SupportPhase.LEFT)),
    }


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
        self._bounds: tuple[np.ndarray, dict[Side, tuple[np.ndarray, np.ndarray]]] | None = None
        self._horizon: tuple[Pattern, LiftedSamples] | None = None

    @classmethod
    def of(
        cls, terrain: Terrain, clearance_m: float, sole_length_m: float
    ) -> KnownTerrainTargets | None:
        """The targets on ``terrain``'s known part (:meth:`Terrain.known`), or ``None``
        where the planner is told of nothing but the flat floor."""
        known = terrain.known()
        return None if known.flat else cls(known, clearance_m, sole_length_m)

    def _pitch(self, xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """The pitch about the sole's y axis that lays it on the ground normal."""
        n = self.terrain.normal(xy[:, 0], xy[:, 1])
        along = np.cos(yaw) * n[:, 0] + np.sin(yaw) * n[:, 1]
        return np.arctan2(along, n[:, 2])

    def _path_height(self, p0: np.ndarray, p1: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """The highest ground under the sole (heel to toe) along each straight path
        from ``p0`` to ``p1`` (shape (M, 2+)), shape (M,)."""
        s = np.linspace(0.0, 1.0, PATH_SAMPLES)
        x = p0[:, :1] + s * (p1[:, :1] - p0[:, :1])
        y = p0[:, 1:2] + s * (p1[:, 1:2] - p0[:, 1:2])
        c, si = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        heights = [
            self.terrain.height_m(x + d * c, y + d * si)
            for d in (-self.half_length_m, 0.0, self.half_length_m)
        ]
        return np.max(np.stack(heights), axis=(0, 2))

    def _swing_bounds(self, pattern: Pattern) -> dict[Side, tuple[np.ndarray, np.ndarray]]:
        codes = pattern.sampled.support
        if self._bounds is None or self._bounds[0] is not codes:
            bounds = swing_bounds_by_side(codes)
            self._bounds = (codes, bounds)
            return bounds
        return self._bounds[1]

    def lift(
        self, pattern: Pattern, ks: np.ndarray, soles: dict[Side, np.ndarray]
    ) -> LiftedSamples:
        """The sole targets ``soles`` (per side, shape (M, 4)) at samples ``ks`` of
        ``pattern``, lifted onto the terrain."""
        ks = np.minimum(ks, len(pattern.t) - 1)
        codes = pattern.sampled.support[ks]
        sampled = {"left": pattern.sampled.left_foot, "right": pattern.sampled.right_foot}
        out: dict[Side, np.ndarray] = {}
        pitch: dict[Side, np.ndarray] = {}
        ground: dict[Side, np.ndarray] = {}
        for side, (before, after) in self._swing_bounds(pattern).items():
            other = SupportPhase.RIGHT if side == "left" else SupportPhase.LEFT
            sole = np.array(soles[side], dtype=float, copy=True)
            swinging = codes == other
            h = self.terrain.height_m(sole[:, 0], sole[:, 1])
            sole[:, 2] += np.where(swinging, 0.0, h)
            g = h.copy()
            p = self._pitch(sole[:, :2], sole[:, 3])
            if swinging.any():
                k = ks[swinging]
                k0, k1 = before[k], after[k]
                s = (k - k0) / np.maximum(k1 - k0, 1)
                p0, p1 = sampled[side][k0], sampled[side][k1]
                h0 = self.terrain.height_m(p0[:, 0], p0[:, 1])
                h1 = self.terrain.height_m(p1[:, 0], p1[:, 1])
                g[swinging] = h0 + (h1 - h0) * quintic_blend(s)
                pitch0, pitch1 = self._pitch(p0[:, :2], p0[:, 3]), self._pitch(p1[:, :2], p1[:, 3])
                p[swinging] = pitch0 + (pitch1 - pitch0) * quintic_blend(s)
                swing = sole[swinging]
                path = self._path_height(p0, p1, swing[:, 3])
                top = np.maximum(np.maximum(h0, h1), path) + self.clearance_m
                up = h0 + (top - h0) * quintic_blend(s / RISE_FRACTION)
                down = h1 + (top - h1) * quintic_blend((1.0 - s) / RISE_FRACTION)
                u = quintic_blend((s - HOLD_FRACTION) / (1.0 - 2.0 * HOLD_FRACTION))[:, None]
                over = path != 0.0  # over the flat floor: the plan's own swing
                lifted = swing.copy()
                lifted[:, :2] = p0[:, :2] + u * (p1[:, :2] - p0[:, :2])
                lifted[:, 2] = np.minimum(up, down)
                swing[over] = lifted[over]
                sole[swinging] = swing
            out[side], pitch[side], ground[side] = sole, p, g
        return LiftedSamples(out, pitch, ground)

    def horizon(self, pattern: Pattern) -> LiftedSamples:
        """Every sample of ``pattern`` lifted (the plan's own soles), kept for the
        pattern: the multi-body correction reads it on each of its iterations."""
        if self._horizon is not None and self._horizon[0].sampled is pattern.sampled:
            return self._horizon[1]
        s = pattern.sampled
        ks = np.arange(len(pattern.t))
        lifted = self.lift(pattern, ks, {"left": s.left_foot, "right": s.right_foot})
        self._horizon = (pattern, lifted)
        return lifted

    def apply(
        self, pattern: Pattern, k: int, targets: BodyTargets
    ) -> tuple[BodyTargets, dict[Side, float]]:
        """The targets at sample ``k`` on the terrain.

        Returns:
            The lifted targets, and each sole's pitch (rad) to lay it on the ground.
        """
        k = min(k, len(pattern.t) - 1)
        s = pattern.sampled
        if np.array_equal(targets.soles["left"], s.left_foot[k]) and np.array_equal(
            targets.soles["right"], s.right_foot[k]
        ):
            lifted, row = self.horizon(pattern), k  # the plan's own soles: one pass a pattern
        else:
            soles_k: dict[Side, np.ndarray] = {
                "left": targets.soles["left"][None], "right": targets.soles["right"][None]
            }  # fmt: skip
            lifted, row = self.lift(pattern, np.array([k]), soles_k), 0
        soles = {side: lifted.soles[side][row].copy() for side in ("left", "right")}
        pitch: dict[Side, float] = {
            side: float(lifted.pitch_rad[side][row]) for side in ("left", "right")
        }
        pelvis = targets.p_world_pelvis.copy()
        pelvis[2] += 0.5 * float(lifted.ground_m["left"][row] + lifted.ground_m["right"][row])
        return replace(targets, p_world_pelvis=pelvis, soles=soles), pitch

    def ground_reference_m(self, pattern: Pattern, k: int, targets: BodyTargets) -> float:
        """The ground reference :math:`z_g` at sample ``k``, m."""
        lifted, _ = self.apply(pattern, k, targets)
        return float(lifted.p_world_pelvis[2] - targets.p_world_pelvis[2])
