"""What clipping did to a step, as the planner returns it and the event log records it."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

from walker.planning.footsteps.footstep import Footstep
from walker.planning.footsteps.parameters import WalkParameters


class ClipReason(StrEnum):
    """Why a landing differs from what was asked."""

    YAW_PER_STEP = "yaw_per_step"
    """The yaw change was beyond ``stheta_max_rad``."""
    REACH = "reach"
    """The sole centre was outside the reach box in the support sole's frame."""
    SOLE_CLEARANCE = "sole_clearance"
    """The soles were closer than ``sole_clearance_m``; the step was shrunk."""
    RATE = "rate"
    """The command changed faster than one step may change from the step before."""
    TERRAIN = "terrain"
    """The sole would have landed across an edge of the known terrain; the landing was
    moved along its heading to where it lies on one surface."""
    TERRAIN_UNFIT = "terrain_unfit"
    """The sole lands across an edge of the known terrain and no place within reach
    fits: the landing was kept, and its ``clip`` event says so."""


@dataclass(frozen=True)
class StepClip:
    """What clipping did to one step, for the event log.

    Attributes:
        reasons: The rules that changed the step, in the order they were applied.
        requested: The step asked for (the command, or the desired landing written as
            walk parameters relative to the support foot).
        applied: The step taken, as walk parameters relative to the support foot
            (``stheta_rad`` is the landing yaw minus the support yaw).
        yaw_deficit_rad: The turn still owed after this step, for the next one.
    """

    reasons: tuple[ClipReason, ...]
    requested: WalkParameters
    applied: WalkParameters
    yaw_deficit_rad: float

    @property
    def reason(self) -> str:
        """The reasons in one string, ``"reach+sole_clearance"``."""
        return "+".join(r.value for r in self.reasons)


class ClippedStep(NamedTuple):
    """A feasible landing and, if anything was clipped, what (``None`` otherwise)."""

    step: Footstep
    clip: StepClip | None

    @property
    def yaw_deficit_rad(self) -> float:
        """The turn still owed after this step (0 when it was not clipped)."""
        return 0.0 if self.clip is None else self.clip.yaw_deficit_rad


class FootstepPlan(NamedTuple):
    """Landings of a sequence of steps, with one clip record (or ``None``) per step."""

    steps: list[Footstep]
    clips: list[StepClip | None]
    yaw_deficit_rad: float
