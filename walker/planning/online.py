"""Online pattern generation: three future steps regenerated at every step cycle.

:class:`OnlinePlanner` keeps the executing :class:`~walker.planning.pattern.Pattern`.
At every touchdown (one step cycle) it lands the step, plans the next three footsteps
from the newest joystick command, and solves a new horizon that starts at the executing
pattern's CoM position and velocity. Replanning reads as
``(old pattern, t, new steps) -> new pattern``. ``config.generator`` names the
generator, a component (:mod:`walker.planning.generator`). The planner looks nothing up:
the code that builds a run resolves the name (:data:`walker.components.GENERATORS`) and
hands the factory in; without one, walker's own are used by name
(:data:`walker.planning.generators.BUILTIN`). walker's own are the cart-table solve, to
which an optional corrector (the multi-body ZMP correction, which needs MuJoCo) is
applied, and the book's uncorrected 3D-LIP generator (:mod:`walker.planning.lip`),
which uses the cart-table solve, uncorrected, for the transitions it cannot make
(starting from standing, a stop announced one step ahead).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from walker.errors import UnknownComponentError
from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    ClippedStep,
    ClipReason,
    Footstep,
    Side,
    StepClip,
    StepLimits,
    StepRateLimits,
    WalkParameters,
    next_footstep_clipped,
    offset_footstep,
    other_side,
)
from walker.planning.footsteps.terrain_fit import fit_footstep
from walker.planning.generator import (
    Corrector,
    GeneratorComponent,
    GeneratorContext,
    GeneratorFactory,
    PatternRequest,
)
from walker.planning.generators import BUILTIN
from walker.planning.pattern import Pattern
from walker.terrain import Terrain

HORIZON_STEPS = 3
__all__ = ["HORIZON_STEPS", "Corrector", "OnlinePlanner", "Regeneration"]


@dataclass(frozen=True)
class Regeneration:
    """What one regeneration did (for logs and reports)."""

    t_s: float
    pattern: Pattern
    command: WalkParameters | None
    landed: Footstep | None
    step_offset_xy: np.ndarray
    total_ms: float
    clips: tuple[StepClip, ...] = ()
    planned_touchdown_s: float | None = None
    """When the step that landed now was planned to land, if it landed earlier."""
    late_height_m: float | None = None
    """How high the sole that landed now (on the plan) still was above its landing, when
    the loop judged it late (the pattern restarts from the measured state), m."""
    lead_in_s: float | None = None
    """The new pattern's first double support as planned then (whatever the generator
    made of the lengthening asked for); ``None`` when no step follows (the walk
    stops), s."""


def _with_rate_clip(
    clipped: ClippedStep, command: WalkParameters, params: WalkParameters
) -> ClippedStep:
    """The clip record of a step whose command was rate-limited to ``params`` first."""
    clip = clipped.clip
    if clip is None:
        record = StepClip((ClipReason.RATE,), command, params, 0.0)
    else:
        record = StepClip(
            (ClipReason.RATE, *clip.reasons), command, clip.applied, clip.yaw_deficit_rad
        )
    return ClippedStep(clipped.step, record)


class OnlinePlanner:
    """Regenerates the pattern at every step cycle from the newest command.

    Args:
        config: Walk timing and geometry.
        limits: Reach of one step.
        left: Initial left sole pose.
        right: Initial right sole pose.
        com_xy: Initial CoM (cart) position, at rest.
        first_swing: The foot that swings first after standing.
        max_steps: Stop after this many steps (``None``: no limit).
        corrector: Applied to every new cart-table pattern (multi-body correction), or
            ``None``; never applied when ``config.generator`` is ``"lip"``.
        terrain: The known terrain, or ``None`` on the flat floor: every planned
            landing is then moved along its heading until its sole lies on one surface
            (:func:`~walker.planning.footsteps.terrain_fit.fit_footstep`).
        generator: The factory of the generator ``config.generator`` names, called
            once as ``factory(config.generator_params, GeneratorContext(...))``;
            ``None`` for walker's own (``cart_table``, ``lip``).

    Raises:
        UnknownComponentError: ``config.generator`` is not walker's own and no
            factory was handed in.
    """

    def __init__(
        self,
        config: WalkConfig,
        limits: StepLimits,
        left: Footstep,
        right: Footstep,
        com_xy: np.ndarray,
        first_swing: Side = "left",
        max_steps: int | None = None,
        corrector: Corrector | None = None,
        terrain: Terrain | None = None,
        generator: GeneratorFactory | None = None,
    ) -> None:
        self.config = config
        self.terrain = terrain
        self.limits = limits
        self.left = left
        self.right = right
        self.first_swing: Side = first_swing
        self.max_steps = max_steps
        self.corrector = corrector
        factory = generator if generator is not None else BUILTIN.get(config.generator)
        if factory is None:
            raise UnknownComponentError(
                f"generator {config.generator!r} is not walker's own "
                f"({', '.join(BUILTIN)}); hand its factory in"
            )
        self.generator: GeneratorComponent = factory(
            config.generator_params, GeneratorContext(config, corrector)
        )
        self.steps_taken = 0
        # A turn a step could not make is owed to the next one (see next_footstep_clipped).
        self.yaw_deficit_rad = 0.0
        self._deficit_after_next = 0.0
        self._clips: tuple[StepClip, ...] = ()
        self.landed: Side | None = None  # None while standing
        self.closed = True  # feet at stance width, side by side
        # The step in the air is a stop step, and the one that landed last was one: a
        # walk that starts again after it starts as from standing (initial double support).
        self._next_is_stop = False
        self.stopped = True
        # Each step's parameters move towards the command by a bounded change from the
        # step before's (StepRateLimits); standing still is the start.
        self.rate_limits = StepRateLimits()
        self._params_landed = self._standing_params()
        self._params_next = self._params_landed
        self.pattern: Pattern = self._solve(
            0.0, [], np.asarray(com_xy, float), np.asarray(com_xy, float), np.asarray(com_xy, float)
        )

    @property
    def walking(self) -> bool:
        """True between the first lift-off and the touchdown of the stopping step."""
        return self.landed is not None or bool(self.pattern.schedule.steps)

    @property
    def next_touchdown_s(self) -> float | None:
        """Touchdown time of the step being executed, or ``None`` when standing."""
        steps = self.pattern.schedule.steps
        return steps[0].t_touchdown_s if steps else None

    def due(self, t_s: float, command: WalkParameters | None) -> bool:
        """Whether a regeneration is due at ``t_s``.

        Walking: at the touchdown of the step being executed (every step cycle).
        Standing: when a walking command arrives, or before the standing horizon ends.
        """
        eps = 0.25 * self.config.dt_s
        touchdown = self.next_touchdown_s
        if touchdown is not None:
            return t_s >= touchdown - eps
        if self._wants_to_walk(command):
            return True
        return t_s >= self.pattern.t[-1] - 0.5 * self.config.tail_s

    def _wants_to_walk(self, command: WalkParameters | None) -> bool:
        if command is None or command.stop:
            return False
        return self.max_steps is None or self.steps_taken < self.max_steps

    def _standing_params(self) -> WalkParameters:
        return WalkParameters(sx_m=0.0, sy_m=self.limits.stance_width_m, stheta_rad=0.0)

    def foot(self, side: Side) -> Footstep:
        """Where the ``side`` foot last landed (or stands from the start)."""
        return self.left if side == "left" else self.right

    def landing_now(
        self, t_s: float, landed: Footstep | None = None, early: bool = False
    ) -> Footstep | None:
        """The step that lands at ``t_s``: the executing one, when its planned touchdown
        is now or it lands ``early``, or ``landed`` (the push recovery's moved step) where
        that is on the same side; ``None`` when no step lands."""
        steps = self.pattern.schedule.steps
        if not steps or not (early or abs(steps[0].t_touchdown_s - t_s) <= 0.5 * self.config.dt_s):
            return None
        step = steps[0].step
        return landed if landed is not None and landed.side == step.side else step

    def future_steps(
        self, command: WalkParameters | None, step_offset_xy: np.ndarray | None = None
    ) -> list[Footstep]:
        """The next three footsteps from the current stance and command.

        A stop command (or the step limit) gives one closing step, then none.
        ``step_offset_xy`` moves the first of them (capture-point step adjustment).
        """
        if self.landed is not None:
            support = self.foot(self.landed)
        else:
            support = self.foot(other_side(self.first_swing))
        steps: list[Footstep] = []
        clips: list[StepClip] = []
        remaining = None if self.max_steps is None else self.max_steps - self.steps_taken
        closed = self.closed
        deficit = self.yaw_deficit_rad
        self._next_is_stop = False
        previous = self._params_landed
        for k in range(HORIZON_STEPS):
            go = self._wants_to_walk(command) and (remaining is None or k < remaining)
            if go:
                assert command is not None
                params = self.rate_limits.limit(previous, command)
                clipped = next_footstep_clipped(
                    support, params, self.limits, yaw_deficit_rad=deficit
                )
                if params != command:
                    clipped = _with_rate_clip(clipped, command, params)
                previous = params
                if k == 0:
                    self._params_next = params
            elif closed:
                break
            else:
                clipped = next_footstep_clipped(support, WalkParameters(stop=True), self.limits)
                closed = True
                if k == 0:
                    self._next_is_stop = True
                    self._params_next = self._standing_params()
            if k == 0 and step_offset_xy is not None:
                offset = offset_footstep(support, clipped.step, step_offset_xy, self.limits)
                clipped = ClippedStep(offset.step, clipped.clip or offset.clip)
            if self.terrain is not None:
                clipped = fit_footstep(self.terrain, support, clipped, self.limits)
            deficit = clipped.yaw_deficit_rad
            if k == 0:
                self._deficit_after_next = deficit
                if clipped.clip is not None:
                    clips.append(clipped.clip)
            steps.append(clipped.step)
            support = clipped.step
            if not go:
                break
        self._clips = tuple(clips)
        return steps

    def regenerate(
        self,
        t_s: float,
        command: WalkParameters | None,
        step_offset_xy: np.ndarray | None = None,
        landed: Footstep | None = None,
        com_state_xy: tuple[np.ndarray, np.ndarray] | None = None,
        early: bool = False,
        late_height_m: float | None = None,
        lead_in_s: float | None = None,
        zmp_now_xy: np.ndarray | None = None,
    ) -> Regeneration:
        """Land the executing step (if any) and plan three new steps from ``t_s``.

        Args:
            t_s: Now; the touchdown time of the executing step when walking.
            command: The newest joystick command (``None``: stand).
            step_offset_xy: Capture-point offset for the next footstep, world frame.
            landed: Where the executing step was actually sent, when the loop moved it
                during its swing (push recovery); ``None``: where it was planned.
            com_state_xy: The measured CoM position and velocity (ground plane) to start
                the new pattern from, after a push; ``None``: the executing pattern's.
            early: The executing step lands now, before its planned touchdown (push
                recovery's step timing).
            late_height_m: The executing step's sole is still this high above its
                landing (recorded; with ``lead_in_s``).
            lead_in_s: The first double support's duration instead of the walk's: the
                weight waits for a foot still in the air.
            zmp_now_xy: The ZMP to start the new pattern's first double support from;
                ``None``: the executing pattern's.

        Returns:
            The regeneration record; ``self.pattern`` is the new pattern.
        """
        start = time.perf_counter()
        old = self.pattern
        k = old.index(t_s)
        steps = old.schedule.steps
        planned_s = None
        if early and steps:
            planned_s = steps[0].t_touchdown_s
        landed_step = self.landing_now(t_s, landed, early)
        if landed_step is not None:
            if landed_step.side == "left":
                self.left = landed_step
            else:
                self.right = landed_step
            self.landed = landed_step.side
            self.stopped = self._next_is_stop
            self._params_landed = self._params_next
            self.steps_taken += 1
            self.yaw_deficit_rad = self._deficit_after_next
            self.closed = (
                abs(np.hypot(*(self.left.xy - self.right.xy)) - self.limits.stance_width_m) < 1e-9
                and abs(self.left.yaw_rad - self.right.yaw_rad) < 1e-12
            )
        new_steps = self.future_steps(command, step_offset_xy)
        if not new_steps:
            self._params_landed = self._standing_params()
        if not new_steps and self.landed is not None:
            self.landed = None  # the closing step has landed: standing from now on
        com_now = old.com[k]
        com_next = old.com[min(k + 1, len(old.com) - 1)]
        com_before = old.com[k - 1] if k > 0 else old.com_before
        if com_state_xy is not None:
            position, velocity = (np.asarray(v, dtype=float)[:2] for v in com_state_xy)
            dt = self.config.dt_s
            com_now, com_next, com_before = (
                position,
                position + velocity * dt,
                position - velocity * dt,
            )
        zmp_now = old.zmp_planned[k] if zmp_now_xy is None else np.asarray(zmp_now_xy)
        lead_in = lead_in_s if new_steps else None
        self.pattern = self._solve(t_s, new_steps, com_now, com_next, zmp_now, com_before, lead_in)
        if lead_in is not None:
            first = self.pattern.schedule.phases[0]
            lead_in = first.t_end_s - first.t_start_s
        total_ms = 1e3 * (time.perf_counter() - start)
        offset = np.zeros(2) if step_offset_xy is None else np.asarray(step_offset_xy)
        return Regeneration(
            t_s, self.pattern, command, landed_step, offset, total_ms, self._clips, planned_s,
            late_height_m, lead_in,
        )  # fmt: skip

    def _solve(
        self,
        t_s: float,
        steps: list[Footstep],
        com_now: np.ndarray,
        com_next: np.ndarray,
        zmp_now: np.ndarray,
        com_before: np.ndarray | None = None,
        lead_in_s: float | None = None,
    ) -> Pattern:
        # Setting off again right after a stop step landed: the CoM is on its way to
        # between the feet, so the first step gets the initial double support, as from
        # standing, instead of one step's double support.
        landed = self.landed if steps and not self.stopped else None
        return self.generator.solve(
            PatternRequest(
                t_s,
                self.left,
                self.right,
                landed,
                zmp_now,
                steps,
                com_now,
                com_next,
                com_before,
                self.limits,
                lead_in_s,
            )  # fmt: skip
        )
