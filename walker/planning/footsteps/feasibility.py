"""Clipping a landing to the yaw bound, the reach box and the sole clearance (rules 1-3
of :mod:`walker.planning.footsteps`), with bisection along the least change."""

from __future__ import annotations

from collections.abc import Callable

from walker.planning.footsteps.clip_records import ClippedStep, ClipReason, StepClip
from walker.planning.footsteps.footstep import Footstep, Side
from walker.planning.footsteps.parameters import StepLimits, WalkParameters
from walker.planning.footsteps.support_frame import (
    PoseInSupport,
    as_walk_parameters,
    from_support,
    separation_in_support_m,
    side_sign,
)

_BISECTION_TOLERANCE = 1e-9  # of the path parameter in [0, 1]
# A landing this close to a bound counts as within it, so that re-clipping a clipped
# landing (after a round trip through world coordinates) changes nothing.
_ROUND_OFF_M = 1e-9
ROUND_OFF_RAD = 1e-9

# A landing as a function of (yaw out, lateral parameter): the book's R(yaw)[sx, sy] for
# commands, the support-frame pose itself for desired landings.
PoseMaker = Callable[[float, float], PoseInSupport]


def _in_reach(pose: PoseInSupport, limits: StepLimits) -> PoseInSupport:
    return PoseInSupport(
        min(max(pose.forward_m, limits.sx_min_m), limits.sx_max_m),
        min(max(pose.lateral_out_m, limits.lateral_min_m), limits.sy_max_m),
        pose.yaw_out_rad,
    )


def _bisect(path: Callable[[float], PoseInSupport], limits: StepLimits) -> PoseInSupport:
    """The first clear pose along ``path(t)``, ``t`` in [0, 1], ``path(1)`` clear.

    The separation need not be monotone along the path: bisection keeps a clear upper
    end, so it ends on a clear pose next to where the path becomes clear.
    """
    lo, hi = 0.0, 1.0
    while hi - lo > _BISECTION_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if separation_in_support_m(path(mid), limits) >= limits.sole_clearance_m:
            hi = mid
        else:
            lo = mid
    return path(hi)


def feasible(
    make: PoseMaker, yaw_out_rad: float, lateral: float, yaw_first: bool, limits: StepLimits
) -> tuple[PoseInSupport, tuple[ClipReason, ...]]:
    """Clip a landing to the yaw bound, the reach box and the sole clearance.

    Args:
        make: The landing as a function of (yaw out, lateral parameter).
        yaw_out_rad: Yaw asked for, positive opening.
        lateral: Lateral parameter asked for (sy, or the support-frame lateral).
        yaw_first: Give up yaw before widening (closing steps, desired landings);
            otherwise widen first (opening steps, whose rear inner corner swings in).
        limits: The bounds.

    Returns:
        The feasible pose and the rules that changed it.
    """
    reasons: list[ClipReason] = []
    yaw = min(max(yaw_out_rad, -limits.stheta_max_rad), limits.stheta_max_rad)
    if abs(yaw - yaw_out_rad) > ROUND_OFF_RAD:
        reasons.append(ClipReason.YAW_PER_STEP)
    asked = make(yaw, lateral)
    pose = _in_reach(asked, limits)
    moved_m = abs(pose.forward_m - asked.forward_m) + abs(pose.lateral_out_m - asked.lateral_out_m)
    if moved_m > _ROUND_OFF_M:
        reasons.append(ClipReason.REACH)
    separation_m = separation_in_support_m(pose, limits)
    if separation_m >= limits.sole_clearance_m - _ROUND_OFF_M:
        return pose, tuple(reasons)
    reasons.append(ClipReason.SOLE_CLEARANCE)

    def turning_less(lat: float) -> Callable[[float], PoseInSupport]:
        return lambda t: _in_reach(make((1.0 - t) * yaw, lat), limits)

    def widening(yaw_out: float, lat_to: float) -> Callable[[float], PoseInSupport]:
        return lambda t: _in_reach(make(yaw_out, lateral + t * (lat_to - lateral)), limits)

    # The last stage ends parallel at the stance width or wider, which StepLimits
    # guarantees to be clear.
    if yaw_first:
        stages = [turning_less(lateral), widening(0.0, max(lateral, limits.stance_width_m))]
    else:
        wide = max(lateral, limits.sy_max_m)
        stages = [widening(yaw, wide), turning_less(wide)]
    for path in stages:
        if separation_in_support_m(path(1.0), limits) >= limits.sole_clearance_m:
            return _bisect(path, limits), tuple(reasons)
    raise AssertionError("unreachable: parallel soles at the stance width are clear")


def clipped_step(
    support: Footstep,
    side: Side,
    pose: PoseInSupport,
    reasons: tuple[ClipReason, ...],
    requested: WalkParameters,
    yaw_owed_out_rad: float,
    limits: StepLimits,
) -> ClippedStep:
    step = from_support(support, side, pose)
    if not reasons:
        return ClippedStep(step, None)
    cap = limits.stheta_max_rad
    deficit_out = min(max(yaw_owed_out_rad - pose.yaw_out_rad, -cap), cap)
    applied = as_walk_parameters(pose, side)
    return ClippedStep(step, StepClip(reasons, requested, applied, side_sign(side) * deficit_out))
