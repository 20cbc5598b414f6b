"""The in-step push recovery's interface: where the swing foot lands after a push.

A push that the ankles cannot absorb is recovered by stepping. The loop asks the push
recovery, in this order:

1. every control period in closed loop, after the measurement:
   :meth:`PushRecoveryComponent.update` with a :class:`PushRecoveryInput` (the
   executing pattern, the support foot, the DCM error);
2. every control period, for the IK targets now and a few samples ahead:
   :meth:`~PushRecoveryComponent.swing_xy`, the swing sole's ground-plane position
   (m, world) when the recovery moves it, ``None`` to leave it on the pattern's path;
3. every control period, optionally (a component without these methods keeps every
   step's timing): :meth:`~PushRecoveryComponent.touchdown_s`, ``(new, planned)`` when
   the executing step is to land earlier than planned, and the loop then regenerates
   at the new time from the measured state; and
   :meth:`~PushRecoveryComponent.swing_clock_s`, the pattern time whose swing height
   and yaw apply now on such a step;
4. at every regeneration (a touchdown, or a start from standing):
   :meth:`~PushRecoveryComponent.landed_step`, where the step that lands now was
   actually sent (``None``: where the plan put it), and
   :meth:`~PushRecoveryComponent.step_offset_xy`, the offset (m, world) of the next
   footstep, or ``None`` for none.

A swing that the component moves (``swing_xy`` not ``None``) and that touches down
early in a sagittal push is held at that height by the loop until the step lands
(:mod:`walker.control.contact_hold`; ``[stabilizer] contact_hold = false`` turns it off).

:meth:`~PushRecoveryComponent.reset` is called before the first period and at every
reset. With the stabilizer off (``enabled = false``, ``kind = "none"``) or
``step_adjustment = false`` the loop uses ``none``.

**The factory** (entry point group ``walker.push_recoveries``) is called as
``factory(params, context)`` with a :class:`PushRecoveryContext`, like a stabilizer's
(:mod:`walker.components.stabilizer`); ``params`` comes from
``[stabilizer.push_recovery.<name>]`` through the factory's ``Params``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from walker.components.settings import StabilizerGains
from walker.planning.footsteps import Footstep, StepLimits
from walker.planning.pattern import Pattern
from walker.planning.support import SupportPhase


@dataclass(frozen=True)
class PushRecoveryContext:
    """What a push recovery knows when it is built.

    Attributes:
        dt_s: The control period, s.
        omega_1_s: The pendulum frequency sqrt(g / z_c), 1/s.
        gains: The scenario's ``[stabilizer]`` table; walker's push recovery reads
            ``ankle_reach_m`` and ``max_step_offset_m`` from it.
    """

    dt_s: float
    omega_1_s: float
    gains: StabilizerGains


@dataclass(frozen=True)
class PushRecoveryInput:
    """One control period, as the push recovery sees it.

    Attributes:
        t_s: Now, s.
        pattern: The executing pattern; its first scheduled step is the one in the air.
        k: The sample of now in the pattern.
        support: The planned support phase now.
        support_foot: The foot on the floor (the last one landed).
        dcm_error_xy: Measured minus planned DCM, shape (2,), m.
        limits: The step's reach and the sole clearance.
    """

    t_s: float
    pattern: Pattern
    k: int
    support: SupportPhase
    support_foot: Footstep
    dcm_error_xy: np.ndarray
    limits: StepLimits


@runtime_checkable
class PushRecoveryComponent(Protocol):
    """Moves footsteps to capture the DCM after a push."""

    max_offset_m: float
    """The largest move of a landing so far, m (reported as ``max_step_offset_m``)."""

    def reset(self) -> None:
        """No adjustment, no state."""

    def update(self, inputs: PushRecoveryInput) -> None:
        """One control period."""

    def swing_xy(self, side: str, t_s: float) -> np.ndarray | None:
        """The moved swing sole at ``t_s``, shape (2,), m; ``None``: as planned."""
        ...

    def landed_step(self, t_s: float) -> Footstep | None:
        """Where the step landing at ``t_s`` was sent; ``None``: as planned."""
        ...

    def step_offset_xy(self, dcm_error_xy: np.ndarray, time_to_touchdown_s: float) -> Any:
        """The next footstep's offset at a regeneration, shape (2,), m; or ``None``."""
        ...


def early_touchdown_s(recovery: PushRecoveryComponent) -> tuple[float, float] | None:
    """A component's ``(new, planned)`` earlier touchdown, ``None`` when it has no
    ``touchdown_s`` (step timing is optional) or keeps the timing."""
    method = getattr(recovery, "touchdown_s", None)
    return None if method is None else method()


def swing_clock_s(recovery: PushRecoveryComponent, side: str, t_s: float) -> float | None:
    """A component's retimed swing clock at ``t_s``, ``None`` when it has none."""
    method = getattr(recovery, "swing_clock_s", None)
    return None if method is None else method(side, t_s)


class NoPushRecovery:
    """The ``none`` push recovery: every step lands where the plan puts it."""

    def __init__(self, params: Any = None, context: PushRecoveryContext | None = None) -> None:
        self.max_offset_m = 0.0

    def reset(self) -> None:
        """Nothing to forget."""
        self.max_offset_m = 0.0

    def update(self, inputs: PushRecoveryInput) -> None:
        """Nothing to do."""

    def swing_xy(self, side: str, t_s: float) -> np.ndarray | None:
        """Never moved."""
        return None

    def landed_step(self, t_s: float) -> Footstep | None:
        """As planned."""
        return None

    def step_offset_xy(self, dcm_error_xy: np.ndarray, time_to_touchdown_s: float) -> None:
        """No offset."""
        return None
