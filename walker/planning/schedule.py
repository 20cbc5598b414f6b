"""Contact schedule and ZMP reference.

A schedule is a list of phases. In single support the reference ZMP sits at the centre
of the support sole; in double support it moves to the next support foot along the C1
blend :math:`3u^2 - 2u^3`, so that its rate is zero where the phases meet. A horizon
always ends in double support with the ZMP between the feet (a horizon that ends on one
foot with zero velocity pulls the CoM over that foot).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from walker.planning.config import WalkConfig
from walker.planning.footsteps import Footstep, Side, StepLimits, other_side
from walker.planning.swing import VerticalEnds, clear_swing_trajectory, swing_trajectory

SUPPORT_DOUBLE, SUPPORT_LEFT, SUPPORT_RIGHT = 0, 1, 2
SUPPORT_NAMES = ("double", "left", "right")


@dataclass(frozen=True)
class Phase:
    """One contact phase.

    Attributes:
        kind: ``"single"`` or ``"double"``.
        t_start_s: Start time.
        t_end_s: End time.
        zmp_start_xy: Reference ZMP at the start, shape (2,).
        zmp_end_xy: Reference ZMP at the end, shape (2,).
        left: Left sole pose at the start of the phase.
        right: Right sole pose at the start of the phase.
        support: The support foot in single support, else ``None``.
        swing_target: Where the swing foot lands at ``t_end_s`` (single support only).
    """

    kind: Literal["single", "double"]
    t_start_s: float
    t_end_s: float
    zmp_start_xy: np.ndarray
    zmp_end_xy: np.ndarray
    left: Footstep
    right: Footstep
    support: Side | None = None
    swing_target: Footstep | None = None


@dataclass(frozen=True)
class PlannedStep:
    """A footstep with its touchdown time."""

    step: Footstep
    t_touchdown_s: float


@dataclass(frozen=True)
class Schedule:
    """The phases of a horizon and the footsteps they land."""

    phases: tuple[Phase, ...]
    steps: tuple[PlannedStep, ...]

    @property
    def t_end_s(self) -> float:
        """End of the last phase."""
        return self.phases[-1].t_end_s


def _feet(left: Footstep, right: Footstep, side: Side) -> Footstep:
    return left if side == "left" else right


def midpoint(left: Footstep, right: Footstep) -> np.ndarray:
    """Centre between the two soles, shape (2,)."""
    return 0.5 * (left.xy + right.xy)


def build_schedule(
    t0_s: float,
    left: Footstep,
    right: Footstep,
    landed: Side | None,
    zmp_start_xy: np.ndarray,
    steps: list[Footstep],
    config: WalkConfig,
    lead_in_s: float | None = None,
) -> Schedule:
    """Phases from now to the end of the horizon.

    Args:
        t0_s: Start time of the horizon.
        left: Current left sole pose.
        right: Current right sole pose.
        landed: The foot that has just touched down (walking), or ``None`` when
            standing; it is the support foot of the next step.
        zmp_start_xy: Reference ZMP at ``t0_s``.
        steps: Future footsteps, feet alternating; the first must be the foot that is
            not ``landed``.
        config: Walk timing.
        lead_in_s: Lengthen the first double support to this (never shorten it below
            the config's ``double_support_s`` walking, ``initial_double_support_s``
            standing): the loop's wait for a foot still in the air at its touchdown.

    Returns:
        The schedule, ending with a double-support tail of ``config.tail_s``.
    """
    phases: list[Phase] = []
    planned: list[PlannedStep] = []
    t = t0_s
    zmp = np.asarray(zmp_start_xy, dtype=float)

    def add_double(duration: float, zmp_to: np.ndarray) -> None:
        nonlocal t, zmp
        phases.append(Phase("double", t, t + duration, zmp, zmp_to, left, right))
        t += duration
        zmp = zmp_to

    if steps:
        first_support = other_side(steps[0].side)
        if landed is not None and landed != first_support:
            raise ValueError(f"the foot that landed ({landed}) must support the next step")
        lead_in = config.double_support_s if landed is not None else config.initial_double_support_s
        if lead_in_s is not None:
            lead_in = max(lead_in, lead_in_s)
        add_double(lead_in, _feet(left, right, first_support).xy)
        for step in steps:
            support = other_side(step.side)
            support_foot = _feet(left, right, support)
            phases.append(
                Phase(
                    "single",
                    t,
                    t + config.single_support_s,
                    support_foot.xy,
                    support_foot.xy,
                    left,
                    right,
                    support=support,
                    swing_target=step,
                )
            )
            t += config.single_support_s
            planned.append(PlannedStep(step, t))
            if step.side == "left":
                left = step
            else:
                right = step
            if step is not steps[-1]:
                add_double(config.double_support_s, step.xy)
        add_double(config.stop_transition_s, midpoint(left, right))
    else:
        add_double(config.stop_transition_s, midpoint(left, right))
    add_double(config.tail_s, zmp)
    return Schedule(tuple(phases), tuple(planned))


@dataclass(frozen=True)
class SampledSchedule:
    """A schedule sampled every ``dt_s`` from its start.

    Attributes:
        t: Sample times, shape (N,).
        zmp_reference: Reference ZMP, shape (N, 2).
        left_foot: Left sole pose x, y, z, yaw, shape (N, 4).
        right_foot: Right sole pose, shape (N, 4).
        support: Support code per sample (0 double, 1 left, 2 right), shape (N,).
    """

    t: np.ndarray
    zmp_reference: np.ndarray
    left_foot: np.ndarray
    right_foot: np.ndarray
    support: np.ndarray


def sample_schedule(
    schedule: Schedule, config: WalkConfig, limits: StepLimits | None = None
) -> SampledSchedule:
    """Sample the reference ZMP and the sole poses at every ``config.dt_s``.

    With ``limits``, every swing is kept ``limits.sole_clearance_m`` clear of the
    support sole along its whole path (:func:`~walker.planning.swing.clear_swing_trajectory`),
    not only where it lands.
    """
    t0 = schedule.phases[0].t_start_s
    n = config.samples(schedule.t_end_s - t0) + 1
    t = t0 + config.dt_s * np.arange(n)
    zmp = np.empty((n, 2))
    feet = {"left": np.empty((n, 4)), "right": np.empty((n, 4))}
    support = np.zeros(n, dtype=np.int8)
    for k, phase in enumerate(schedule.phases):
        i0 = config.samples(phase.t_start_s - t0)
        i1 = n if k == len(schedule.phases) - 1 else config.samples(phase.t_end_s - t0)
        u = (t[i0:i1] - phase.t_start_s) / (phase.t_end_s - phase.t_start_s)
        u = np.clip(u, 0.0, 1.0)
        blend = u * u * (3.0 - 2.0 * u)
        zmp[i0:i1] = phase.zmp_start_xy + blend[:, None] * (phase.zmp_end_xy - phase.zmp_start_xy)
        for side, foot in (("left", phase.left), ("right", phase.right)):
            feet[side][i0:i1] = (foot.x_m, foot.y_m, 0.0, foot.yaw_rad)
        if phase.kind == "single":
            assert phase.support is not None and phase.swing_target is not None
            swing = other_side(phase.support)
            start = phase.left if swing == "left" else phase.right
            ends = _vertical_ends(config, phase.t_end_s - phase.t_start_s)
            if limits is None:
                feet[swing][i0:i1] = swing_trajectory(
                    start, phase.swing_target, u, config.step_height_m, ends
                )
            else:
                stance = phase.left if swing == "right" else phase.right
                feet[swing][i0:i1] = clear_swing_trajectory(
                    start, phase.swing_target, stance, u, config.step_height_m, limits, ends
                )
            support[i0:i1] = SUPPORT_LEFT if phase.support == "left" else SUPPORT_RIGHT
    return SampledSchedule(t, zmp, feet["left"], feet["right"], support)


def _vertical_ends(config: WalkConfig, duration_s: float) -> VerticalEnds | None:
    """The walk's straight rise and descent as shares of a swing of ``duration_s``, or
    ``None`` for the plain profile (``landing_height_m = 0``)."""
    if config.landing_height_m <= 0.0:
        return None
    return VerticalEnds(
        config.landing_height_m, config.liftoff_s / duration_s, config.landing_s / duration_s
    )
