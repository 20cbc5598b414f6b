"""Which foot, and where a sole lands: :data:`Side`, :class:`Footstep`, the stance."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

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


def stance_footsteps(
    x_m: float = 0.0, y_m: float = 0.0, yaw_rad: float = 0.0, width_m: float = 0.16
) -> tuple[Footstep, Footstep]:
    """The two feet side by side around a point: (left, right)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    h = 0.5 * width_m
    left = Footstep("left", x_m - s * h, y_m + c * h, yaw_rad)
    right = Footstep("right", x_m + s * h, y_m - c * h, yaw_rad)
    return left, right
