"""Footsteps from the book's walk parameters (sx, sy, stheta).

Frames: world x forward, y left, z up; yaw about +z. A footstep is the pose of the
centre of a sole rectangle on the floor.

For step n the swing foot lands, relative to the support foot and in the frame of
the new heading :math:`\\theta_n = \\theta_{n-1} + s_{\\theta,n}`, at

.. math::

    p_n = p_{n-1} + R(\\theta_n) \\begin{bmatrix} s_{x,n} \\\\ \\pm s_{y,n} \\end{bmatrix}

with the plus sign when the left foot swings (Kajita et al., section 4.3.5). So
``sy`` is the lateral distance between consecutive feet: the stance width when
walking straight, and larger then smaller on alternate steps when side-stepping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from walker.errors import WalkParameterError

Side = Literal["left", "right"]


def other_side(side: Side) -> Side:
    """The other foot."""
    return "right" if side == "left" else "left"


@dataclass(frozen=True)
class Footstep:
    """Pose of a sole centre on the floor, in the world frame.

    Attributes:
        side: Which foot.
        x_m: Position along world x.
        y_m: Position along world y.
        yaw_rad: Heading about world z.
    """

    side: Side
    x_m: float
    y_m: float
    yaw_rad: float

    @property
    def xy(self) -> np.ndarray:
        """Position as an array of shape (2,)."""
        return np.array([self.x_m, self.y_m])


@dataclass(frozen=True)
class WalkParameters:
    """One step's walk parameters, as the joystick gives them.

    Attributes:
        sx_m: Step length along the new heading.
        sy_m: Lateral distance between the support and the landing foot.
        stheta_rad: Change of heading.
        stop: When true, this step closes the feet to the stance width and the walk
            stops after it (sx, sy, stheta are then ignored).
    """

    sx_m: float = 0.0
    sy_m: float = 0.16
    stheta_rad: float = 0.0
    stop: bool = False


@dataclass(frozen=True)
class StepLimits:
    """What one step of the HRP-2L-like model can reach (see models/hrp2l/README.md).

    Attributes:
        sx_min_m: Longest backward step (negative).
        sx_max_m: Longest forward step.
        sy_min_m: Narrowest distance between the feet (the soles are 0.14 m wide).
        sy_max_m: Widest distance between the feet.
        stheta_max_rad: Largest heading change per step, either way.
        stance_width_m: The width the feet close to when stopping.
    """

    sx_min_m: float = -0.20
    sx_max_m: float = 0.30
    sy_min_m: float = 0.14
    sy_max_m: float = 0.30
    stheta_max_rad: float = math.radians(30.0)
    stance_width_m: float = 0.16

    def check(self, params: WalkParameters) -> None:
        """Raise :class:`WalkParameterError` if ``params`` is beyond reach."""
        if params.stop:
            return
        values = (params.sx_m, params.sy_m, params.stheta_rad)
        if not all(math.isfinite(v) for v in values):
            raise WalkParameterError(f"walk parameters must be finite, got {values}")
        if not self.sx_min_m <= params.sx_m <= self.sx_max_m:
            raise WalkParameterError(
                f"sx = {params.sx_m:g} m is beyond reach; allowed "
                f"[{self.sx_min_m:g}, {self.sx_max_m:g}] m"
            )
        if not self.sy_min_m <= params.sy_m <= self.sy_max_m:
            raise WalkParameterError(
                f"sy = {params.sy_m:g} m is beyond reach; allowed "
                f"[{self.sy_min_m:g}, {self.sy_max_m:g}] m"
            )
        if abs(params.stheta_rad) > self.stheta_max_rad + 1e-12:
            raise WalkParameterError(
                f"stheta = {math.degrees(params.stheta_rad):g} deg is beyond reach; "
                f"allowed +-{math.degrees(self.stheta_max_rad):g} deg"
            )


def next_footstep(support: Footstep, params: WalkParameters, limits: StepLimits) -> Footstep:
    """Where the swing foot lands, given the support foot and one step's parameters.

    Args:
        support: The foot on the floor during this step.
        params: The step's walk parameters.
        limits: Reach limits; also gives the stance width for a stopping step.

    Returns:
        The landing footstep of the other foot.
    """
    limits.check(params)
    swing = other_side(support.side)
    sign = 1.0 if swing == "left" else -1.0
    if params.stop:
        sx, sy, stheta = 0.0, limits.stance_width_m, 0.0
    else:
        sx, sy, stheta = params.sx_m, params.sy_m, params.stheta_rad
    yaw = support.yaw_rad + stheta
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = sx, sign * sy
    return Footstep(
        side=swing,
        x_m=support.x_m + c * dx - s * dy,
        y_m=support.y_m + s * dx + c * dy,
        yaw_rad=yaw,
    )


def plan_footsteps(
    support: Footstep, params: list[WalkParameters], limits: StepLimits
) -> list[Footstep]:
    """Chain :func:`next_footstep` over a list of walk parameters, feet alternating.

    Args:
        support: The support foot of the first step.
        params: One entry per step.
        limits: Reach limits.

    Returns:
        The landing footsteps, one per entry of ``params``.
    """
    steps: list[Footstep] = []
    for p in params:
        support = next_footstep(support, p, limits)
        steps.append(support)
    return steps


def stance_footsteps(
    x_m: float = 0.0, y_m: float = 0.0, yaw_rad: float = 0.0, width_m: float = 0.16
) -> tuple[Footstep, Footstep]:
    """The two feet side by side around a point: (left, right)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    h = 0.5 * width_m
    left = Footstep("left", x_m - s * h, y_m + c * h, yaw_rad)
    right = Footstep("right", x_m + s * h, y_m - c * h, yaw_rad)
    return left, right
