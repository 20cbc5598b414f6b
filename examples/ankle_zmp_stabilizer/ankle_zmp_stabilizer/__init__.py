"""An example stabilizer for walker, written as a user would write one.

Plain ZMP feedback through the ankle torques, with no DCM term: every foot on the floor
moves its centre of pressure by the error between the planned and the measured ZMP,

.. math:: \\Delta\\dot\\theta = f_z\\,(p_{plan} - p_{meas})/D - \\Delta\\theta/T,

resolved into ankle pitch and roll in the sole's heading frame (a positive pitch
pushes the toe down and the CoP forward; a positive roll moves the CoP to -y). It is
walker's ankle damping control with the DCM feedback, the clamp to the support polygon
and the foot force difference taken away: the ZMP is held where the plan puts it, and
nothing acts on the CoM's divergence itself.

Installed, it is chosen by ``[stabilizer] kind = "ankle_zmp"`` (its parameters in
``[stabilizer.ankle_zmp]``), ``walker run --stabilizer ankle_zmp`` or a sweep axis over
``stabilizer.kind``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker.components.stabilizer import StabilizerContext, StabilizerInput, StabilizerOutput
from walker.errors import FieldError

__all__ = ["AnkleZmpParams", "AnkleZmpStabilizer"]


@dataclass(frozen=True)
class AnkleZmpParams:
    """The ``[stabilizer.ankle_zmp]`` table.

    Attributes:
        damping_nms: D, the ankle damping, N m s/rad.
        return_time_s: T, the time constant that returns the offsets to zero, s.
        max_offset_deg: The bound of each ankle offset, deg.
    """

    damping_nms: float = 800.0
    return_time_s: float = 0.2
    max_offset_deg: float = 6.0

    def __post_init__(self) -> None:
        for name in ("damping_nms", "return_time_s", "max_offset_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise FieldError(name, f"got {value!r}; must be a number > 0")


class AnkleZmpStabilizer:
    """ZMP feedback through the ankles (``kind = "ankle_zmp"``).

    Args:
        params: Its table, read and validated by walker into :class:`AnkleZmpParams`.
        context: What walker knows when it builds the stabilizer (unused here but for
            the gains' ``enabled``, which walker has already applied).
    """

    Params = AnkleZmpParams

    def __init__(self, params: AnkleZmpParams | None, context: StabilizerContext) -> None:
        self.params = params if params is not None else AnkleZmpParams()
        self.offsets_rad = {"left": np.zeros(2), "right": np.zeros(2)}

    def reset(self) -> None:
        """Zero the ankle offsets."""
        for offset in self.offsets_rad.values():
            offset[:] = 0.0

    def update(self, inputs: StabilizerInput) -> StabilizerOutput:
        """One control period: integrate each loaded foot's CoP error into its ankle."""
        p = self.params
        limit = math.radians(p.max_offset_deg)
        error = None
        if inputs.zmp_measured_xy is not None:
            error = inputs.zmp_planned_xy - inputs.zmp_measured_xy  # (2,), m, world
        for side, foot in inputs.feet.items():
            offset = self.offsets_rad[side]
            rate = -offset / p.return_time_s
            if error is not None and foot.in_contact:
                c, s = math.cos(foot.sole_yaw_rad), math.sin(foot.sole_yaw_rad)
                ex, ey = c * error[0] + s * error[1], -s * error[0] + c * error[1]  # sole frame
                rate += foot.normal_force_n * np.array([ex, -ey]) / p.damping_nms
            offset[:] = np.clip(offset + rate * inputs.dt_s, -limit, limit)
        return StabilizerOutput(
            zmp_command=inputs.zmp_planned_xy.copy(),
            dcm_error=inputs.dcm_error_xy,
            ankle_offsets={side: o.copy() for side, o in self.offsets_rad.items()},
            height_offsets={"left": 0.0, "right": 0.0},
        )
