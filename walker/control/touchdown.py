"""Early and late touchdown, detected from the ankle F/T sensors.

On ground the planner was not told of, a swing sole meets the ground before its
planned touchdown (a hidden step up, a bump) or after it (a step down, a dip). The
detector follows each foot through its swing: the foot is *airborne* once its F/T
normal force falls below the contact threshold while the plan has it swinging, and it
*touches down* at the first period its force rises above the threshold again. Then

.. math::

    \\Delta t = t_{\\mathrm{measured}} - t_{\\mathrm{planned}},

and a touchdown with :math:`|\\Delta t|` beyond :attr:`TouchdownDetector.tolerance_s`
is an event: ``early`` (:math:`\\Delta t < 0`) or ``late``. On flat ground every
touchdown falls within the tolerance (the compliant contact loads the sole within a
period or two of the planned instant), so a walk on the flat floor reports none.

The planned touchdown is the step's ``t_touchdown_s`` in the pattern the swing
started with (a regeneration at the touchdown does not move it). Pure Python: the
loop gives it the planned support phase, each foot's F/T normal force and the
pattern's next touchdown of each foot.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass

from walker.control.records import SupportPhase
from walker.planning.footsteps import Side, other_side

TOUCHDOWN_TOLERANCE_S = 0.03
"""A touchdown this close to the plan is on time (no event), s."""
TOUCHDOWN_FORCE_N = 50.0
"""F/T normal force that counts as touchdown (and below which a swing foot is off), N."""


class Timing(enum.Enum):
    """Whether a touchdown came before or after the plan."""

    EARLY = "early"
    LATE = "late"


@dataclass(frozen=True)
class Touchdown:
    """A touchdown away from the plan.

    Attributes:
        side: The foot.
        timing: Early or late.
        t_s: When the F/T sensor saw the ground, s.
        t_planned_s: The planned touchdown, s.
    """

    side: Side
    timing: Timing
    t_s: float
    t_planned_s: float

    @property
    def dt_s(self) -> float:
        """Measured minus planned touchdown time, s (negative: early)."""
        return self.t_s - self.t_planned_s

    def describe(self) -> str:
        """The detail of a ``touchdown`` event: ``left early by 35 ms (planned 3.400 s)``."""
        return (
            f"{self.side} {self.timing.value} by {1e3 * abs(self.dt_s):.0f} ms "
            f"(planned {self.t_planned_s:.3f} s)"
        )


class TouchdownDetector:
    """Follows both feet through their swings and reports touchdowns off the plan.

    Args:
        tolerance_s: Largest :math:`|\\Delta t|` that is on time, s.
        force_n: The F/T normal force of touchdown, N.
    """

    def __init__(
        self, tolerance_s: float = TOUCHDOWN_TOLERANCE_S, force_n: float = TOUCHDOWN_FORCE_N
    ) -> None:
        self.tolerance_s = tolerance_s
        self.force_n = force_n
        self.reset()

    def reset(self) -> None:
        """Both feet on the ground, no swing under way."""
        self._planned_s: dict[Side, float | None] = {"left": None, "right": None}
        # The planned touchdown each foot last made: a foot that bounces off the
        # ground after an early touchdown is not armed again for the same step.
        self._landed_s: dict[Side, float | None] = {"left": None, "right": None}
        self._swing_start_s: dict[Side, float | None] = {"left": None, "right": None}
        self.early = 0
        self.late = 0

    def planned_touchdown_s(self, side: Side) -> float | None:
        """The planned touchdown of ``side``'s swing while it is airborne, else ``None``."""
        return self._planned_s[side]

    def update(
        self,
        t_s: float,
        support: SupportPhase,
        ft_normal_force_n: Mapping[Side, float],
        next_touchdown_s: Mapping[Side, float | None],
    ) -> Touchdown | None:
        """One control period.

        Args:
            t_s: Time, s.
            support: The planned support phase now.
            ft_normal_force_n: Each foot's F/T normal force (ground reaction), N.
            next_touchdown_s: Each foot's next planned touchdown at or after ``t_s``
                (``None``: none planned).

        Returns:
            The touchdown seen in this period when it is off the plan, else ``None``.
        """
        for side in ("left", "right"):
            loaded = ft_normal_force_n[side] > self.force_n
            planned = self._planned_s[side]
            if planned is None:
                swinging = support.supports(other_side(side)) and not support.supports(side)
                if not swinging:
                    self._swing_start_s[side] = None
                    continue
                start = self._swing_start_s[side]
                if start is None:
                    start = self._swing_start_s[side] = t_s
                t_next = next_touchdown_s[side]
                # Armed in the swing's second half only: a sole that scuffs the floor
                # as it lifts off is not touching down.
                if (
                    not loaded
                    and t_next is not None
                    and math.isfinite(t_next)
                    and t_next != self._landed_s[side]
                    and t_s - start >= 0.5 * (t_next - start)
                ):
                    self._planned_s[side] = t_next
                continue
            if not loaded:
                continue
            self._planned_s[side] = None
            self._landed_s[side] = planned
            dt = t_s - planned
            if abs(dt) <= self.tolerance_s:
                continue
            timing = Timing.EARLY if dt < 0 else Timing.LATE
            if timing is Timing.EARLY:
                self.early += 1
            else:
                self.late += 1
            return Touchdown(side, timing, t_s, planned)
        return None
