"""What the loop runs, and walker's own stabilizer's gains: :class:`StabilizerGains`,
the ``[stabilizer]`` table of a scenario.

It sits with the component interfaces, below the loop (:mod:`walker.control`), so that
a component's context can name it without importing the loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from walker.components.registry import PUSH_RECOVERIES, STABILIZERS
from walker.errors import FieldError, UnknownComponentError
from walker.validation import check_range


@dataclass(frozen=True)
class StabilizerGains:
    """Gains of walker's stabilizer, and the stabilizer and push recovery the loop runs.

    Attributes:
        enabled: Master switch; when false the loop is open (pattern replay): the
            stabilizer and the push recovery are ``none`` whatever ``kind`` says.
        kind: The stabilizer component, by its registered name
            (:mod:`walker.components.registry`): ``"walker"`` (this one, with these
            gains), ``"none"`` (open loop), or an installed package's.
        push_recovery: The in-step push recovery component: ``"walker"``
            (:class:`~walker.control.step_adjustment.InStepAdjustment`, with
            ``ankle_reach_m`` and ``max_step_offset_m``), ``"none"``, or an installed
            package's; ``step_adjustment = false`` makes it ``none``.
        kind_params: The parameters of a ``kind`` other than ``"walker"``: its
            ``[stabilizer.<kind>]`` table read into its factory's ``Params``, or
            ``None``.
        dcm_gain: k_xi (> 1) while the DCM error is within ``ankle_reach_m``.
        dcm_gain_pushed: k_xi once the error is twice ``ankle_reach_m`` (a push), linear
            in between (:meth:`dcm_gain_at`); below ``dcm_gain`` it is ``dcm_gain``.
        ankle_damping: Enable the ankle damping control.
        step_adjustment: Enable capture-point step adjustment.
        damping_nms: D, ankle damping in N m s/rad.
        return_time_s: T_v, time constant that returns the ankle offsets to zero.
        max_ankle_offset_rad: Bound of each ankle offset.
        polygon_margin_m: p_cmd stays this far inside the support polygon.
        ankle_reach_m: DCM error the ankles absorb before steps are adjusted.
        max_step_offset_m: Largest step adjustment.
        step_timing: Let the push recovery land a step earlier when its landing cannot
            reach the capture point in the planned time (on the push table it raises
            the backward and swing-side tolerances most, see the README).
        min_time_to_touchdown_s: The earliest such touchdown, this long after now, s.
        retime_horizon_s: Retime only within this long of the planned touchdown, s:
            further out, the DCM error's :math:`e^{\\omega T}` prediction is too uncertain.
        contact_hold: Stop the descent of a moved swing that touches down early in a
            sagittal push (:mod:`walker.control.contact_hold`; on the push table it
            raises the forward and backward tolerances, see the README).
        late_touchdown_wait_s: When the foot that lands is still in the air at its
            planned touchdown while the body moves away from it (the loop's
            :func:`~walker.control.simulation.late_landing`), the weight waits: the
            next pattern starts from the measured CoM and ZMP and its first double
            support lasts this long (at least the walk's own); 0 turns it off. Closed
            loop and without ``touchdown_adaptation`` only. On the push table it
            raises the tolerance towards the support foot, see the README.
        force_difference: Enable the foot force difference control.
        force_damping_ns_m: D_z, N s/m.
        force_return_time_s: T_z.
        max_height_offset_m: Bound of the height difference.
        touchdown_adaptation: Let the soles and the pelvis follow the ground the feet
            find at an early or late touchdown (the loop's
            :class:`~walker.control.ground_adaptation.GroundAdaptation`, closed loop
            only). Off by default: on the flat floor a push also makes touchdowns
            early or late, and walker's push responses are tuned without it.
    """

    enabled: bool = True
    kind: str = "walker"
    push_recovery: str = "walker"
    kind_params: Any = None
    dcm_gain: float = 1.2
    dcm_gain_pushed: float = 2.0
    ankle_damping: bool = True
    step_adjustment: bool = True
    damping_nms: float = 100.0
    return_time_s: float = 0.02
    max_ankle_offset_rad: float = math.radians(6.0)
    polygon_margin_m: float = 0.02
    ankle_reach_m: float = 0.025
    max_step_offset_m: float = 0.25
    step_timing: bool = True
    min_time_to_touchdown_s: float = 0.15
    retime_horizon_s: float = 0.4
    contact_hold: bool = True
    late_touchdown_wait_s: float = 0.3
    force_difference: bool = True
    force_damping_ns_m: float = 6.0e4
    force_return_time_s: float = 0.3
    max_height_offset_m: float = 0.01
    touchdown_adaptation: bool = False

    def __post_init__(self) -> None:
        for key, registry in (("kind", STABILIZERS), ("push_recovery", PUSH_RECOVERIES)):
            try:
                registry.check(getattr(self, key))
            except UnknownComponentError as err:
                raise FieldError(key, str(err)) from None
        # The DCM error decays only for k_xi > 1; beyond 10 the command saturates.
        check_range("dcm_gain", self.dcm_gain, 1.0, 10.0, low_open=True)
        check_range("dcm_gain_pushed", self.dcm_gain_pushed, 1.0, 10.0, low_open=True)
        for name in (
            "damping_nms", "return_time_s", "max_ankle_offset_rad", "ankle_reach_m",
            "force_damping_ns_m", "force_return_time_s", "min_time_to_touchdown_s",
            "retime_horizon_s",
        ):  # fmt: skip
            check_range(name, getattr(self, name), 0.0, low_open=True)
        for name in (
            "polygon_margin_m", "max_step_offset_m", "max_height_offset_m",
            "late_touchdown_wait_s",
        ):  # fmt: skip
            check_range(name, getattr(self, name), 0.0)

    def dcm_gain_at(self, error_m: float) -> float:
        """k_xi for a DCM error of ``error_m``: ``dcm_gain`` within the ankles' reach r,
        rising linearly to ``dcm_gain_pushed`` at 2r. Tracking the plan wants a low
        gain (the ZMP command stays near the plan), a push a high one."""
        low, high = self.dcm_gain, max(self.dcm_gain_pushed, self.dcm_gain)
        r = self.ankle_reach_m
        return low + (high - low) * min(max((error_m - r) / r, 0.0), 1.0)
