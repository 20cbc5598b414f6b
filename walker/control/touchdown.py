"""Early and late touchdown, detected from the ankle F/T sensors.

On ground the planner was not told of, a swing sole meets the ground before its
planned touchdown (a hidden step up, a bump) or after it (a step down, a dip). The
detector follows each foot through its swing: the foot is *airborne* once its F/T
normal force falls below the contact threshold while the plan has it swinging, and it
*touches down* once its force, having risen above the threshold, has stayed loaded
(above :data:`TOUCHDOWN_HOLD_N`) for :data:`TOUCHDOWN_CONFIRM_PERIODS` periods in a
row, or at once when it exceeds the impact force :data:`TOUCHDOWN_IMPACT_N` (a sole
that lands early strikes with some 500 N, then may bounce off for a period or two);
the touchdown's time is the first period above the threshold. Then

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

from walker.planning.footsteps import Side, other_side
from walker.planning.support import SupportPhase

TOUCHDOWN_TOLERANCE_S = 0.03
"""A touchdown this close to the plan is on time (no event), s."""
TOUCHDOWN_FORCE_N = 50.0
"""F/T normal force that counts as touchdown (and below which a swing foot is off), N."""
TOUCHDOWN_HOLD_N = 10.0
"""F/T normal force a sole that touched down keeps while it is confirmed, N. A last
step that lands beside the other foot reads 54 N, then some 25 N for 60 ms."""
TOUCHDOWN_CONFIRM_PERIODS = 5
"""Control periods in a row the force must stay above :data:`TOUCHDOWN_HOLD_N`, from
the first above :data:`TOUCHDOWN_FORCE_N`. A sole that lands stays loaded; a jolt does
not. When a support sole rocks onto other bumps of rough ground, the airborne foot's
F/T sensor reads its inertia as +70 N, +70 N, then -120 N (a 3 mm patch, 0.1 s after
mid-swing, 67 mm above the ground): taken for a touchdown, the sole froze there and
the robot stepped onto the air. Three periods stood that; Talos' foot, ringing where a
swing with vertical ends stops travelling, reads 52, 38, 23, 68, then -146 N 44 mm up
in the air, so five are needed (the early sole on a hidden step strikes with over
:data:`TOUCHDOWN_IMPACT_N` and is taken at once either way)."""
TOUCHDOWN_IMPACT_N = 200.0
"""F/T normal force that is a touchdown in a single period, N: a sole landing 125 ms
early on a hidden 15 mm step reads 536 N, then 48, 46 and -8 N as it bounces."""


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
        held_m: The height the swing's target was held at
            (:mod:`walker.control.contact_hold`), m; ``None`` when not held.
    """

    side: Side
    timing: Timing
    t_s: float
    t_planned_s: float
    held_m: float | None = None

    @property
    def dt_s(self) -> float:
        """Measured minus planned touchdown time, s (negative: early)."""
        return self.t_s - self.t_planned_s

    def describe(self) -> str:
        """The detail of a ``touchdown`` event: ``left early by 35 ms (planned 3.400 s)``,
        and ``, descent held at 18 mm`` when the swing was held."""
        held = "" if self.held_m is None else f", descent held at {1e3 * self.held_m:.0f} mm"
        return (
            f"{self.side} {self.timing.value} by {1e3 * abs(self.dt_s):.0f} ms "
            f"(planned {self.t_planned_s:.3f} s){held}"
        )


class TouchdownDetector:
    """Follows both feet through their swings and reports touchdowns off the plan.

    Args:
        tolerance_s: Largest :math:`|\\Delta t|` that is on time, s.
        force_n: The F/T normal force of touchdown, N.
        confirm_periods: Periods in a row a touchdown's force must stay above
            ``hold_n``, from the first above ``force_n``.
        impact_n: A force that is a touchdown in one period, N.
        hold_n: The force a touchdown keeps while it is confirmed, N.
    """

    def __init__(
        self,
        tolerance_s: float = TOUCHDOWN_TOLERANCE_S,
        force_n: float = TOUCHDOWN_FORCE_N,
        confirm_periods: int = TOUCHDOWN_CONFIRM_PERIODS,
        impact_n: float = TOUCHDOWN_IMPACT_N,
        hold_n: float = TOUCHDOWN_HOLD_N,
    ) -> None:
        self.tolerance_s = tolerance_s
        self.force_n = force_n
        self.confirm_periods = confirm_periods
        self.impact_n = impact_n
        self.hold_n = hold_n
        self.reset()

    def reset(self) -> None:
        """Both feet on the ground, no swing under way."""
        self._planned_s: dict[Side, float | None] = {"left": None, "right": None}
        # The planned touchdown each foot last made: a foot that bounces off the
        # ground after an early touchdown is not armed again for the same step.
        self._landed_s: dict[Side, float | None] = {"left": None, "right": None}
        self._swing_start_s: dict[Side, float | None] = {"left": None, "right": None}
        # An armed foot's run of loaded periods: its first period and its length.
        self._loaded_since_s: dict[Side, float] = {"left": 0.0, "right": 0.0}
        self._loaded_periods: dict[Side, int] = {"left": 0, "right": 0}
        self.early = 0
        self.late = 0

    def planned_touchdown_s(self, side: Side) -> float | None:
        """The planned touchdown of ``side``'s swing while it is airborne, else ``None``."""
        return self._planned_s[side]

    def confirming(self, side: Side) -> bool:
        """``side``'s airborne sole is loaded and its touchdown is being confirmed."""
        return self._planned_s[side] is not None and self._loaded_periods[side] > 0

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
            if self._loaded_periods[side] == 0:
                if not loaded:
                    continue
                self._loaded_since_s[side] = t_s
            elif ft_normal_force_n[side] <= self.hold_n:
                self._loaded_periods[side] = 0  # off the ground again: it was a jolt
                continue
            self._loaded_periods[side] += 1
            impact = ft_normal_force_n[side] > self.impact_n
            if self._loaded_periods[side] < self.confirm_periods and not impact:
                continue
            self._loaded_periods[side] = 0
            self._planned_s[side] = None
            self._landed_s[side] = planned
            t_touchdown = self._loaded_since_s[side]
            dt = t_touchdown - planned
            if abs(dt) <= self.tolerance_s:
                continue
            timing = Timing.EARLY if dt < 0 else Timing.LATE
            if timing is Timing.EARLY:
                self.early += 1
            else:
                self.late += 1
            return Touchdown(side, timing, t_touchdown, planned)
        return None
