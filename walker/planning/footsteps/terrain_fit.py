"""Footsteps on known terrain: a sole lands on one surface, never across an edge.

The footstep planner works in the ground plane; on known terrain
(:meth:`Terrain.known() <walker.terrain.Terrain.known>`) each landing it chooses is
then checked against the terrain query. A sole **fits** where the ground under it is
one plane: the heights at a 3 x 3 grid over the sole rectangle (corners, edge
midpoints, centre) lie within ``FIT_TOLERANCE_M`` of the plane through the centre's
height with the centre's normal. A riser's edge, a tread's end or the knee of a slope
under the sole breaks that.

A landing that does not fit is **clipped along its own heading**: moved back (a
shorter step) or forward (a longer one), in ``FIT_SEARCH_STEP_M`` increments up to
``FIT_SEARCH_M``, the nearest first and the shorter of two equally near first, to the
first place where the sole fits and the step is still within the reach and the sole
clearance of the support foot (:func:`~walker.planning.footsteps.clip_footstep`
leaves it unchanged). Where no such place exists the landing is **refused**: it is kept,
and its clip record says ``terrain_unfit`` so the log shows the step the planner could
not place.

Pure numpy on the terrain's analytic height and normal; no MuJoCo.
"""

from __future__ import annotations

import math

import numpy as np

from walker.planning.footsteps.clip_records import ClippedStep, ClipReason, StepClip
from walker.planning.footsteps.footstep import Footstep
from walker.planning.footsteps.parameters import StepLimits
from walker.planning.footsteps.planner import clip_footstep
from walker.planning.footsteps.support_frame import as_walk_parameters, pose_in_support
from walker.terrain import Terrain

FIT_TOLERANCE_M = 0.002
"""Largest departure of the ground under a sole from one plane, m."""
FIT_SEARCH_STEP_M = 0.01
"""Increment of the search along the step's heading, m."""
FIT_SEARCH_M = 0.15
"""Farthest a landing is moved to fit, m."""

_GRID = np.array([-0.5, 0.0, 0.5])


def sole_misfit_m(terrain: Terrain, step: Footstep, limits: StepLimits) -> float:
    """How far the ground under the sole departs from one plane, m (0 on a plane).

    Args:
        terrain: The known terrain.
        step: The sole's pose (centre, yaw).
        limits: The sole's size (``sole_length_m``, ``sole_width_m``).
    """
    c, s = math.cos(step.yaw_rad), math.sin(step.yaw_rad)
    u = (_GRID * limits.sole_length_m)[:, None]
    v = (_GRID * limits.sole_width_m)[None, :]
    dx, dy = c * u - s * v, s * u + c * v
    heights = terrain.height_m(step.x_m + dx, step.y_m + dy)
    n = terrain.normal(step.x_m, step.y_m)
    plane = float(terrain.height_m(step.x_m, step.y_m)) - (n[0] * dx + n[1] * dy) / n[2]
    return float(np.max(np.abs(heights - plane)))


def fit_footstep(
    terrain: Terrain, support: Footstep, clipped: ClippedStep, limits: StepLimits
) -> ClippedStep:
    """``clipped``'s landing, moved along its heading until its sole fits the terrain.

    Args:
        terrain: The known terrain.
        support: The foot on the ground while this step swings.
        clipped: The landing the planner chose (already within the reach) and its clip
            record.
        limits: The reach, the sole size and the clearance.

    Returns:
        The landing that fits, with ``terrain`` added to its clip record's reasons; or
        the landing unchanged, with ``terrain_unfit`` added, when no place within
        ``FIT_SEARCH_M`` fits; or ``clipped`` itself when it fits already.
    """
    step = clipped.step
    if sole_misfit_m(terrain, step, limits) <= FIT_TOLERANCE_M:
        return clipped
    c, s = math.cos(step.yaw_rad), math.sin(step.yaw_rad)
    increments = round(FIT_SEARCH_M / FIT_SEARCH_STEP_M)
    for i in range(1, increments + 1):
        for sign in (-1.0, 1.0):
            d = sign * i * FIT_SEARCH_STEP_M
            moved = Footstep(step.side, step.x_m + d * c, step.y_m + d * s, step.yaw_rad)
            if clip_footstep(support, moved, limits).clip is not None:
                continue  # beyond the reach or too close to the support sole
            if sole_misfit_m(terrain, moved, limits) <= FIT_TOLERANCE_M:
                return ClippedStep(moved, _record(support, clipped, moved, ClipReason.TERRAIN))
    return ClippedStep(step, _record(support, clipped, step, ClipReason.TERRAIN_UNFIT))


def _record(
    support: Footstep, clipped: ClippedStep, landed: Footstep, reason: ClipReason
) -> StepClip:
    applied = as_walk_parameters(pose_in_support(support, landed), landed.side)
    clip = clipped.clip
    if clip is None:
        requested = as_walk_parameters(pose_in_support(support, clipped.step), landed.side)
        return StepClip((reason,), requested, applied, 0.0)
    return StepClip((*clip.reasons, reason), clip.requested, applied, clip.yaw_deficit_rad)
