"""Push recovery inside the step: the swing foot's landing moved every control period.

Waiting for the next touchdown to move a footstep loses a whole step, in which the DCM
error grows by :math:`e^{\\omega T}` (docs/method.md, "Push
recovery"). In single support :class:`InStepAdjustment` therefore, every control period,

1. filters the DCM error :math:`e = \\xi_{meas} - \\xi_{ref}` (time constant
   ``filter_s``) and starts adjusting once it exceeds the ankles' reach (hysteresis: once
   started, the step stays adjusted until it lands);
2. predicts the part of the error the ankles cannot absorb at touchdown,
   :math:`\\Delta = (|e| - r)\\, e^{\\omega (t_{td} - t)}\\, \\hat e` (clipped to the largest
   step offset), which is where the landing foot must move to capture it;
3. makes the moved landing feasible (reach, yaw and sole clearance,
   :func:`~walker.planning.footsteps.offset_footstep`);
4. when the feasible landing falls short of the capture offset (the step's reach runs
   out), **lands earlier** (step timing): the DCM error grows by
   :math:`e^{\\omega T}` less, and the reference DCM has gone less far, so the landing
   needed is :math:`p' = p + \\Delta(T') + \\xi_{ref}(t + T') - \\xi_{ref}(t_{td})`
   (the landing keeps its place relative to the DCM at touchdown; docs/method.md, "Push
   recovery"). The remaining time :math:`T'` is the longest in
   ``[min_time_to_touchdown_s, T]`` whose landing is feasible, found by bisection: the
   timing is clipped like the place. The swing's height and yaw follow the pattern's on
   a clock sped up to touch down at the new time (:meth:`swing_clock_s`), and the loop
   re-plans from the measured state at that touchdown (:meth:`touchdown_s`);
5. re-plans the swing foot's ground-plane path from its current position, velocity and
   acceleration to the new landing with a quintic that ends at rest, so the foot never
   jumps. The quintic arrives after ``ARRIVAL_FRACTION`` of the time left, and the foot
   comes down on the landing from there: a push tilts the body over the support foot's
   edge, which lowers the swing foot, and it often meets the floor before its time
   (on the HRP-2L, 160 ms early after a 36 N s push towards the swing side). In the last
   ``FREEZE_S`` before touchdown the target is frozen.

At touchdown the planner lands the foot where it was actually sent
(:meth:`landed_step`), and plans the next steps from there; at that regeneration the
next footstep also moves by the capture-point offset (:meth:`step_offset_xy`). This is
walker's ``walker`` push recovery component (:mod:`walker.components.push_recovery`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from walker.components.push_recovery import PushRecoveryContext, PushRecoveryInput
from walker.control.stabilizer import step_offset_xy
from walker.control.vec import norm
from walker.planning.footsteps import ClipReason, Footstep, StepLimits, offset_footstep
from walker.planning.pattern import Pattern
from walker.planning.support import SupportPhase

FREEZE_S = 0.1
"""No new landing target in the last this many seconds before touchdown, s."""
FILTER_S = 0.01
"""Time constant of the DCM error filter, s."""
TIMING_TOLERANCE_M = 0.01
"""A feasible landing this close to the capture landing needs no earlier touchdown, m."""
ARRIVAL_FRACTION = 0.7
"""The moved swing reaches its landing in the ground plane after this fraction of the
time left to touchdown (at least ``FREEZE_S``), then comes down on it: a foot that the
pushed body's tilt lowers onto the floor early lands nearly where it was sent."""
_TIMING_BISECTIONS = 12
"""Bisection steps on the remaining time (a 0.35 s interval to under 0.1 ms)."""


def quintic_to_rest(
    p0: np.ndarray, v0: np.ndarray, a0: np.ndarray, p1: np.ndarray, duration_s: float
) -> np.ndarray:
    """Coefficients of the quintic from (p0, v0, a0) to p1 at rest in ``duration_s``.

    .. math:: p(\\tau) = \\sum_{i=0}^{5} c_i \\tau^i, \\quad p(T) = p_1,\\;
        \\dot p(T) = \\ddot p(T) = 0

    Args:
        p0, v0, a0: Position, velocity and acceleration now, shape (D,).
        p1: Position at the end, shape (D,).
        duration_s: T, s (> 0).

    Returns:
        Coefficients c_0 .. c_5, shape (6, D).
    """
    T = duration_s
    d = p1 - p0 - v0 * T - 0.5 * a0 * T * T
    dv = -v0 - a0 * T
    da = -a0
    c3 = (10.0 * d - 4.0 * dv * T + 0.5 * da * T * T) / T**3
    c4 = (-15.0 * d + 7.0 * dv * T - da * T * T) / T**4
    c5 = (6.0 * d - 3.0 * dv * T + 0.5 * da * T * T) / T**5
    return np.stack([p0, v0, 0.5 * a0, c3, c4, c5])


def evaluate_quintic(c: np.ndarray, tau_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration of :func:`quintic_to_rest` at ``tau_s``."""
    t = tau_s
    p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
    v = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])))
    a = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]))
    return p, v, a


@dataclass
class _Override:
    """The swing path now followed instead of the pattern's, for one step.

    ``t_touchdown_s`` is when the foot now lands, ``t_planned_s`` when the pattern
    lands it. When they differ the swing runs on a sped-up clock:
    :math:`\\tau(t) = \\tau_w + (t - t_w)(t_{planned} - \\tau_w) / (t_{td} - t_w)`, from
    the last retiming at :math:`t_w` (pattern time :math:`\\tau_w` there), continuous
    through every retiming.
    """

    side: str
    t_touchdown_s: float
    t_start_s: float
    coefficients: np.ndarray  # (6, 2)
    target: Footstep
    t_planned_s: float
    t_warp_s: float
    tau_warp_s: float
    arrive_s: float
    support: Footstep
    limits: StepLimits

    def evaluate(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ground-plane path at ``t_s``: the quintic, then at rest on the target,
        held clear of the support sole (:func:`clear_of_support`)."""
        p, v, a = evaluate_quintic(self.coefficients, min(t_s - self.t_start_s, self.arrive_s))
        return clear_of_support(p, self.target.yaw_rad, self.support, self.limits), v, a

    def clock_s(self, t_s: float) -> float:
        """The pattern time whose swing height and yaw apply at ``t_s``."""
        if self.t_touchdown_s >= self.t_planned_s:
            return t_s
        if t_s >= self.t_touchdown_s:
            return self.t_planned_s
        rate = (self.t_planned_s - self.tau_warp_s) / (self.t_touchdown_s - self.t_warp_s)
        return self.tau_warp_s + (t_s - self.t_warp_s) * rate


def clear_of_support(
    xy: np.ndarray, yaw_rad: float, support: Footstep, limits: StepLimits
) -> np.ndarray:
    """``xy`` moved out sideways, in the support sole's frame, until a sole there (at
    ``yaw_rad``) is ``sole_clearance_m`` clear of the support sole; unmoved when it is.

    A moved landing is clear of the support sole (the clipper's sole clearance), but the
    quintic to it is a straight cut: aimed inward (the reference DCM's shift at an
    earlier touchdown) while the foot passes the support sole, it brushed it. The bound
    is the plan-view one of :mod:`walker.planning.swing` (each sole's half-extents along
    the support sole's axes), so it errs on the side of clearance.
    """
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    dx, dy = float(xy[0]) - support.x_m, float(xy[1]) - support.y_m
    x_local, y_local = c * dx + s * dy, -s * dx + c * dy
    psi = yaw_rad - support.yaw_rad
    half_l, half_w = 0.5 * limits.sole_length_m, 0.5 * limits.sole_width_m
    cos_p, sin_p = abs(math.cos(psi)), abs(math.sin(psi))
    reach_x = half_l + half_l * cos_p + half_w * sin_p + limits.sole_clearance_m
    reach_y = half_w + half_l * sin_p + half_w * cos_p + limits.sole_clearance_m
    if abs(x_local) >= reach_x or abs(y_local) >= reach_y:
        return xy
    outward = 1.0 if support.side == "right" else -1.0  # the swing foot's side
    y_local = outward * reach_y
    return np.array(
        [support.x_m + c * x_local - s * y_local, support.y_m + s * x_local + c * y_local]
    )


def reference_dcm_xy(pattern: Pattern, t_s: float, omega: float) -> np.ndarray:
    """The pattern's DCM :math:`\\xi = c + \\dot c / \\omega` at ``t_s``, shape (2,), m."""
    com, dt = pattern.com, pattern.dt_s
    k = pattern.index(t_s)
    before, after = com[max(k - 1, 0)], com[min(k + 1, len(com) - 1)]
    return com[k, :2] + (after[:2] - before[:2]) / (2.0 * dt * omega)


class InStepAdjustment:
    """Moves the executing step's landing point to capture the DCM.

    Args:
        params: Unused: its gains are the ``[stabilizer]`` table's (``ankle_reach_m``,
            ``max_step_offset_m``), through
            :func:`~walker.control.stabilizer.step_offset_xy`.
        context: The gains, :math:`\\omega` and the control period.
    """

    def __init__(self, params: Any, context: PushRecoveryContext) -> None:
        self.gains = context.gains
        self.omega = context.omega_1_s
        self.dt_s = context.dt_s
        self.reset()

    def reset(self) -> None:
        """No adjustment, no filtered error."""
        self._override: _Override | None = None
        self._error = np.zeros(2)
        self._step_key: tuple[str, float] | None = None
        self.max_offset_m = 0.0
        self.retimed_steps = 0
        """Steps landed earlier than planned so far."""

    def step_offset_xy(self, dcm_error_xy: np.ndarray, time_to_touchdown_s: float) -> np.ndarray:
        """The next footstep's capture-point offset at a regeneration, shape (2,), m."""
        return step_offset_xy(self.gains, self.omega, dcm_error_xy, time_to_touchdown_s)

    def update(self, inputs: PushRecoveryInput) -> None:
        """One control period: filter the error and, in single support, re-aim the swing.

        Args:
            inputs: Now, the executing pattern (its first step is the one in the air),
                the support foot and the DCM error.
        """
        t_s, pattern, k, support = inputs.t_s, inputs.pattern, inputs.k, inputs.support
        dcm_error = inputs.dcm_error_xy
        self._error += (dcm_error - self._error) * min(1.0, self.dt_s / FILTER_S)
        steps = pattern.schedule.steps
        if support is SupportPhase.DOUBLE or not steps:
            return
        step = steps[0]
        key = (step.step.side, step.t_touchdown_s)
        if key != self._step_key:  # a new step: no adjustment yet
            self._step_key = key
            self._override = None
        o = self._override
        touchdown_s = step.t_touchdown_s if o is None else o.t_touchdown_s
        remaining_s = touchdown_s - t_s
        if remaining_s <= FREEZE_S:
            return
        if o is None and norm(self._error) <= self.gains.ankle_reach_m:
            return
        # The reference DCM at the planned touchdown, once for every landing tried.
        ref_td = reference_dcm_xy(pattern, step.t_touchdown_s, self.omega)
        target, short_m, crossing = self._landing(inputs, remaining_s, ref_td)
        low_s = self.gains.min_time_to_touchdown_s
        # Sooner helps where the reach runs out, not where the landing would cross
        # under the support foot: that the next step catches.
        retime = (
            short_m > TIMING_TOLERANCE_M
            and not crossing
            and low_s < remaining_s <= self.gains.retime_horizon_s
        )
        if self.gains.step_timing and retime:
            earliest_s = self._earliest_needed(inputs, low_s, remaining_s, ref_td)
            # On the control grid, so the loop lands it in a period of its own.
            periods = max(1, math.floor(earliest_s / self.dt_s + 1e-9))
            if periods * self.dt_s < remaining_s - 0.5 * self.dt_s:
                remaining_s = periods * self.dt_s
                target, _, _ = self._landing(inputs, remaining_s, ref_td)
        p0, v0, a0 = self._swing_state(t_s, pattern, k, step.step.side)
        arrive_s = min(remaining_s, max(ARRIVAL_FRACTION * remaining_s, FREEZE_S))
        coefficients = quintic_to_rest(p0, v0, a0, target.xy, arrive_s)
        tau_s = t_s if o is None else o.clock_s(t_s)
        self._override = _Override(
            step.step.side, t_s + remaining_s, t_s, coefficients, target,
            step.t_touchdown_s, t_s, tau_s, arrive_s, inputs.support_foot, inputs.limits,
        )  # fmt: skip
        moved = math.hypot(target.x_m - step.step.x_m, target.y_m - step.step.y_m)
        self.max_offset_m = max(self.max_offset_m, moved)

    def _landing(
        self, inputs: PushRecoveryInput, remaining_s: float, ref_td: np.ndarray
    ) -> tuple[Footstep, float, bool]:
        """The feasible landing for a touchdown ``remaining_s`` from now, how far (m) it
        falls short of the capture landing, and whether the sole clearance clipped it
        (``ref_td``: the reference DCM at the planned touchdown)."""
        step = inputs.pattern.schedule.steps[0]
        # The capture offset (capped: step_offset_xy) and the whole of it, uncapped.
        capture = step_offset_xy(self.gains, self.omega, self._error, remaining_s)
        desired = (norm(self._error) - self.gains.ankle_reach_m) * math.exp(
            self.omega * remaining_s
        )
        direction = self._error / max(norm(self._error), 1e-12)
        t_land_s = inputs.t_s + remaining_s
        shift = np.zeros(2)
        if t_land_s < step.t_touchdown_s - 0.5 * self.dt_s:
            # The reference DCM has not gone as far by the earlier touchdown.
            shift = reference_dcm_xy(inputs.pattern, t_land_s, self.omega) - ref_td
        wanted = direction * max(desired, 0.0) + shift
        offset = capture + shift
        clipped = offset_footstep(inputs.support_foot, step.step, offset, inputs.limits)
        target = clipped.step
        short_m = math.hypot(*(step.step.xy + wanted - target.xy))
        crossing = clipped.clip is not None and ClipReason.SOLE_CLEARANCE in clipped.clip.reasons
        return target, short_m, crossing

    def _earliest_needed(
        self, inputs: PushRecoveryInput, low_s: float, high_s: float, ref_td: np.ndarray
    ) -> float:
        """The longest remaining time in ``[low_s, high_s]`` whose landing is feasible
        (the shortest, ``low_s``, when none is)."""
        if self._landing(inputs, low_s, ref_td)[1] > TIMING_TOLERANCE_M:
            return low_s
        for _ in range(_TIMING_BISECTIONS):
            mid_s = 0.5 * (low_s + high_s)
            if self._landing(inputs, mid_s, ref_td)[1] <= TIMING_TOLERANCE_M:
                low_s = mid_s
            else:
                high_s = mid_s
        return low_s

    def _swing_state(
        self, t_s: float, pattern: Pattern, k: int, side: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The swing foot's commanded ground-plane position, velocity and acceleration."""
        if self._override is not None:
            return self._override.evaluate(t_s)
        foot = pattern.sampled.left_foot if side == "left" else pattern.sampled.right_foot
        n, dt = len(foot), self.dt_s
        prev, here, after = foot[max(k - 1, 0), :2], foot[k, :2], foot[min(k + 1, n - 1), :2]
        return here.copy(), (after - prev) / (2.0 * dt), (after - 2.0 * here + prev) / (dt * dt)

    def swing_xy(self, side: str, t_s: float) -> np.ndarray | None:
        """The adjusted swing position at ``t_s``, or ``None`` when not adjusted."""
        o = self._override
        if o is None or o.side != side:
            return None
        if t_s >= o.t_touchdown_s:
            return o.target.xy
        return o.evaluate(t_s)[0]

    def swing_clock_s(self, side: str, t_s: float) -> float | None:
        """The pattern time of the swing's height and yaw at ``t_s`` on a retimed step,
        or ``None`` when the step keeps its timing."""
        o = self._override
        if o is None or o.side != side or o.t_touchdown_s >= o.t_planned_s:
            return None
        return o.clock_s(t_s)

    def touchdown_s(self) -> tuple[float, float] | None:
        """(new, planned) touchdown of the executing step when it lands earlier."""
        o = self._override
        if o is None or o.t_touchdown_s >= o.t_planned_s - 0.5 * self.dt_s:
            return None
        return o.t_touchdown_s, o.t_planned_s

    def landed_step(self, t_s: float) -> Footstep | None:
        """Where the executing step was sent, at its touchdown (``None``: as planned)."""
        o = self._override
        if o is None or abs(o.t_touchdown_s - t_s) > 0.5 * self.dt_s:
            return None
        if o.t_touchdown_s < o.t_planned_s - 0.5 * self.dt_s:
            self.retimed_steps += 1
            o.t_planned_s = o.t_touchdown_s  # landed: the regenerated pattern takes over
        return o.target
