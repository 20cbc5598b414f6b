"""The footstep planners: the next landing from a command or a desired place, and a
sequence of steps handing on the yaw deficit."""

from __future__ import annotations

import math

import numpy as np

from walker.errors import WalkParameterError
from walker.planning.footsteps.clip_records import ClippedStep, ClipReason, FootstepPlan, StepClip
from walker.planning.footsteps.feasibility import ROUND_OFF_RAD, clipped_step, feasible
from walker.planning.footsteps.footstep import Footstep, other_side
from walker.planning.footsteps.parameters import StepLimits, WalkParameters, check_finite
from walker.planning.footsteps.support_frame import (
    PoseInSupport,
    as_walk_parameters,
    book_pose,
    from_support,
    pose_in_support,
    side_sign,
)


def next_footstep_clipped(
    support: Footstep,
    params: WalkParameters,
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> ClippedStep:
    """Where the swing foot lands, clipped to what one step can do, and what was clipped.

    The step asked for is the book's (module docstring) with the heading
    :math:`\\theta_n = \\theta_{n-1} + s_\\theta + \\delta`, where :math:`s_\\theta` is
    clipped to the yaw bound and :math:`\\delta` is the yaw deficit of the previous
    step. It is then clipped to the yaw bound, the reach box and the sole clearance;
    a closing step gives up yaw first, an opening step widens first.

    Args:
        support: The foot on the floor during this step.
        params: The step's walk parameters. A stop step lands parallel to the support
            at the stance width (its sx, sy, stheta are ignored; it drops the deficit).
        limits: Reach, yaw bound, sole size and clearance; stance width for stops.
        yaw_deficit_rad: Turn owed by earlier steps (:attr:`ClippedStep.yaw_deficit_rad`
            of the previous step), rad, about +z.

    Returns:
        The landing footstep of the other foot and its clip record (``None`` when the
        step is exactly the one asked for).

    Raises:
        WalkParameterError: If a walk parameter or the deficit is NaN or infinite.
    """
    swing = other_side(support.side)
    if params.stop:
        stop = PoseInSupport(0.0, limits.stance_width_m, 0.0)
        return ClippedStep(from_support(support, swing, stop), None)
    check_finite(params)
    if not math.isfinite(yaw_deficit_rad):
        raise WalkParameterError(f"yaw deficit must be finite, got {yaw_deficit_rad}")
    reasons: tuple[ClipReason, ...] = ()
    bound = limits.stheta_max_rad
    stheta = min(max(params.stheta_rad, -bound), bound)
    if abs(stheta - params.stheta_rad) > ROUND_OFF_RAD:
        reasons = (ClipReason.YAW_PER_STEP,)  # the excess is dropped, not owed
    yaw_out = side_sign(swing) * (stheta + yaw_deficit_rad)
    sx = params.sx_m

    def make(yaw_out_rad: float, sy_m: float) -> PoseInSupport:
        return book_pose(sx, sy_m, yaw_out_rad)

    pose, more = feasible(make, yaw_out, params.sy_m, yaw_out <= 0.0, limits)
    reasons += tuple(r for r in more if r not in reasons)
    return clipped_step(support, swing, pose, reasons, params, yaw_out, limits)


def next_footstep(
    support: Footstep,
    params: WalkParameters,
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> Footstep:
    """Where the swing foot lands: :func:`next_footstep_clipped` without the record.

    Args:
        support: The foot on the floor during this step.
        params: The step's walk parameters.
        limits: Reach limits; also gives the stance width for a stopping step.
        yaw_deficit_rad: Turn owed by earlier steps, rad.

    Returns:
        The landing footstep of the other foot, always feasible.
    """
    return next_footstep_clipped(support, params, limits, yaw_deficit_rad=yaw_deficit_rad).step


def clip_footstep(support: Footstep, desired: Footstep, limits: StepLimits) -> ClippedStep:
    """The feasible landing nearest to ``desired``: yaw given up first, then width.

    For landings chosen by something other than the joystick, such as a capture-point
    step adjustment, where the position matters more than the yaw. The sole centre is
    clipped to the reach box; if the soles are then too close, the landing turns
    towards parallel at that place, and if parallel is not enough it moves out to the
    stance width.

    Args:
        support: The foot on the floor.
        desired: The landing asked for; its side must be the other foot.
        limits: The bounds.

    Returns:
        The feasible landing and its clip record; the record's ``yaw_deficit_rad`` is
        the desired yaw the step could not take.

    Raises:
        WalkParameterError: If ``desired`` is the support foot's side or not finite.
    """
    if desired.side == support.side:
        raise WalkParameterError(f"a {support.side} support foot cannot land the same foot")
    if not all(math.isfinite(v) for v in (desired.x_m, desired.y_m, desired.yaw_rad)):
        raise WalkParameterError(f"desired landing must be finite, got {desired}")
    asked = pose_in_support(support, desired)
    forward = asked.forward_m

    def make(yaw_out_rad: float, lateral_out_m: float) -> PoseInSupport:
        return PoseInSupport(forward, lateral_out_m, yaw_out_rad)

    pose, reasons = feasible(make, asked.yaw_out_rad, asked.lateral_out_m, True, limits)
    if not reasons:
        return ClippedStep(desired, None)  # as given, not rebuilt through the frame
    requested = as_walk_parameters(asked, desired.side)
    return clipped_step(support, desired.side, pose, reasons, requested, asked.yaw_out_rad, limits)


def offset_footstep(
    support: Footstep, step: Footstep, offset_xy: np.ndarray, limits: StepLimits
) -> ClippedStep:
    """A planned landing moved by a world-frame offset, then made feasible.

    Args:
        support: The foot on the floor.
        step: The planned landing.
        offset_xy: World-frame displacement of the landing, m, shape (2,).
        limits: The bounds.

    Returns:
        :func:`clip_footstep` of the moved landing.
    """
    dx, dy = (float(v) for v in np.asarray(offset_xy, dtype=float))
    moved = Footstep(step.side, step.x_m + dx, step.y_m + dy, step.yaw_rad)
    return clip_footstep(support, moved, limits)


def plan_footsteps_clipped(
    support: Footstep,
    params: list[WalkParameters],
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> FootstepPlan:
    """Chain :func:`next_footstep_clipped`, feet alternating, handing on the yaw deficit.

    Args:
        support: The support foot of the first step.
        params: One entry per step.
        limits: The bounds.
        yaw_deficit_rad: Turn owed before the first step, rad.

    Returns:
        The landings, one clip record (or ``None``) per step, and the deficit left.
    """
    steps: list[Footstep] = []
    clips: list[StepClip | None] = []
    deficit = yaw_deficit_rad
    for p in params:
        clipped = next_footstep_clipped(support, p, limits, yaw_deficit_rad=deficit)
        support, deficit = clipped.step, clipped.yaw_deficit_rad
        steps.append(clipped.step)
        clips.append(clipped.clip)
    return FootstepPlan(steps, clips, deficit)


def plan_footsteps(
    support: Footstep, params: list[WalkParameters], limits: StepLimits
) -> list[Footstep]:
    """The landings of :func:`plan_footsteps_clipped`.

    Args:
        support: The support foot of the first step.
        params: One entry per step.
        limits: Reach limits.

    Returns:
        The landing footsteps, one per entry of ``params``.
    """
    return plan_footsteps_clipped(support, params, limits).steps
