"""A landing in the support sole's outward frame (:class:`PoseInSupport`), to and from
the world, and the plan-view separation of two soles."""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

from walker.planning.footsteps.footstep import Footstep, Side
from walker.planning.footsteps.parameters import StepLimits, WalkParameters
from walker.planning.sole_geometry import SoleRectangle, signed_separation_m


class PoseInSupport(NamedTuple):
    """A landing relative to the support sole, in the support sole's *outward* frame.

    The frame is the support sole's, mirrored for a right landing, so that one set of
    rules serves both feet: lateral and yaw are positive away from the support foot.

    Attributes:
        forward_m: Along the support heading.
        lateral_out_m: Across it, positive towards the landing foot's side.
        yaw_out_rad: Landing yaw minus support yaw, positive when the landing foot
            opens (turns away from the support foot), wrapped to [-pi, pi).
    """

    forward_m: float
    lateral_out_m: float
    yaw_out_rad: float


def side_sign(side: Side) -> float:
    return 1.0 if side == "left" else -1.0


def _wrap(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def pose_in_support(support: Footstep, landing: Footstep) -> PoseInSupport:
    """The landing sole's pose in the support sole's outward frame.

    .. math::

        (f, \\pm l) = R(\\psi_s)^\\top (p_l - p_s), \\qquad \\pm\\psi = \\psi_l - \\psi_s

    with the plus sign for a left landing.
    """
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    dx, dy = landing.x_m - support.x_m, landing.y_m - support.y_m
    sign = side_sign(landing.side)
    return PoseInSupport(
        c * dx + s * dy, sign * (-s * dx + c * dy), sign * _wrap(landing.yaw_rad - support.yaw_rad)
    )


def from_support(support: Footstep, side: Side, pose: PoseInSupport) -> Footstep:
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    sign = side_sign(side)
    f, lat = pose.forward_m, sign * pose.lateral_out_m
    return Footstep(
        side,
        support.x_m + c * f - s * lat,
        support.y_m + s * f + c * lat,
        support.yaw_rad + sign * pose.yaw_out_rad,
    )


def book_pose(sx_m: float, sy_m: float, yaw_out_rad: float) -> PoseInSupport:
    """The book's landing, :math:`R(\\psi)[s_x, s_y]`, in the outward frame."""
    c, s = math.cos(yaw_out_rad), math.sin(yaw_out_rad)
    return PoseInSupport(c * sx_m - s * sy_m, s * sx_m + c * sy_m, yaw_out_rad)


def as_walk_parameters(pose: PoseInSupport, side: Side) -> WalkParameters:
    """The book's (sx, sy, stheta) of a relative pose: its offset in the landing frame."""
    c, s = math.cos(pose.yaw_out_rad), math.sin(pose.yaw_out_rad)
    f, lat = pose.forward_m, pose.lateral_out_m
    return WalkParameters(c * f + s * lat, -s * f + c * lat, side_sign(side) * pose.yaw_out_rad)


def turn_kind(support: Footstep, landing: Footstep) -> Literal["opening", "closing", "parallel"]:
    """Whether the landing foot yaws away from the support foot, towards it, or neither."""
    outward = pose_in_support(support, landing).yaw_out_rad
    if abs(outward) <= 1e-12:
        return "parallel"
    return "opening" if outward > 0.0 else "closing"


def sole_rectangle(step: Footstep, limits: StepLimits) -> SoleRectangle:
    """The sole rectangle of a footstep, in plan view."""
    return SoleRectangle(
        step.x_m, step.y_m, step.yaw_rad, limits.sole_length_m, limits.sole_width_m
    )


def sole_separation_m(a: Footstep, b: Footstep, limits: StepLimits) -> float:
    """Signed plan-view distance between two soles (negative: overlap depth)."""
    return signed_separation_m(sole_rectangle(a, limits), sole_rectangle(b, limits))


def separation_in_support_m(pose: PoseInSupport, limits: StepLimits) -> float:
    # The mirror image of both soles has the same separation, so the outward frame
    # serves both feet.
    support = SoleRectangle(0.0, 0.0, 0.0, limits.sole_length_m, limits.sole_width_m)
    landing = SoleRectangle(
        pose.forward_m,
        pose.lateral_out_m,
        pose.yaw_out_rad,
        limits.sole_length_m,
        limits.sole_width_m,
    )
    return signed_separation_m(support, landing)
