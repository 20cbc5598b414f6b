"""``walker plan``: a scenario's walking pattern generated offline, without physics.

The planner follows the command timeline as the control loop would, jumping from one
regeneration instant to the next, and every new pattern gets the full multi-body
correction; the executed parts are stitched for ``walker plan --plot`` and its figures.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from walker.control.leg_ik import rot_z
from walker.control.multibody import MultibodyZmp
from walker.control.simulation import robot_step_limits
from walker.frontends.results import json_number, median
from walker.model import SIDES, RobotModel
from walker.planning.book_walk import BOOK_CONFIG
from walker.planning.cart_table import zmp_of_com
from walker.planning.config import GENERATORS, WalkConfig
from walker.planning.footsteps import (
    Footstep,
    WalkParameters,
    plan_footsteps,
    stance_footsteps,
)
from walker.planning.online import HORIZON_STEPS, OnlinePlanner, Regeneration
from walker.planning.pattern import Pattern, StartConstrainedSolver, solve_pattern
from walker.planning.schedule import (
    SampledSchedule,
    Schedule,
    build_schedule,
    midpoint,
    sample_schedule,
)
from walker.scenario import Scenario, command_at

PLAN_CORRECTION_ITERATIONS = 3
CART_TABLE_REPEATS = 50
REACH_MARGIN_M = 1e-3
"""A leg reaches when its hip-ankle distance stays this far inside thigh + shank."""
REACH_STEP_M = 0.005
"""Grid on which the highest reachable evaluation height is searched (``--book``)."""


@dataclass(frozen=True)
class PlanResult:
    """The offline pattern of a scenario's command timeline (``walker plan``).

    Attributes:
        scenario: The scenario's name.
        duration_s: Planned time span, s.
        dt_s: Sampling period of the pattern, s.
        com_height_m: Cart height z_c, m.
        steps: Footsteps that landed before ``duration_s``.
        solve_ms: Median wall time of the cart-table CoM solve per regeneration, ms.
        regeneration_ms: Median wall time of a full three-step regeneration, multi-body
            correction included, ms (NaN when the scenario never plans three steps).
        cart_table_3steps_us: Median wall time of the CoM solve alone for a three-step
            horizon, µs.
        correction: ZMP error per correction iteration (0 = uncorrected) of the first
            three-step regeneration while walking.
        correction_all: ``{t, steps, correction}`` of every regeneration.
        footsteps: The landed footsteps, ``{side, x, y, yaw, t_touchdown}``.
        stance: The initial left and right soles, ``{side, x, y, yaw}``.
        adjustment_max_mm: Largest start adjustment of the ZMP over the executed parts.
        samples: The executed parts of the regenerations, stitched: arrays ``t`` (N,),
            ``zmp_reference``, ``zmp_planned``, ``zmp_planned_before`` (the uncorrected
            pattern's), ``com`` (cart), ``zmp_multibody_before`` and
            ``zmp_multibody_after`` (the multi-body ZMP of the uncorrected and the
            corrected pattern), all (N, 2), ``left_foot`` and ``right_foot`` (N, 4: x,
            y, z, yaw) and ``support`` (N,: 0 double, 1 left, 2 right).
        generator: ``"cart_table"`` (multi-body corrected) or ``"lip"`` (uncorrected).
        book: The walk is the book's example parameters (:data:`BOOK_CONFIG`), not the
            scenario's.
        evaluation_com_height_m: CoM height of the multi-body evaluation (the pelvis
            follows the CoM there); below ``com_height_m`` where the legs do not reach.
        zmp_error: Planned against multi-body ZMP over the walk (first lift-off to last
            touchdown), mm: ``before_rms_mm``, ``before_max_mm`` (uncorrected pattern)
            and ``after_rms_mm``, ``after_max_mm`` (corrected; NaN for the LIP).
        modification_max_mm: Largest foot-place modification p* − p of a landed step
            (0 for the cart-table generator), mm.
        modification_median_mm: Its median over the landed steps, mm.
        generation_ms: Median wall time of a three-step regeneration made by this
            generator while walking (``Regeneration.total_ms``: for the cart-table, with
            its :data:`PLAN_CORRECTION_ITERATIONS` corrections and a final evaluation).
        leg_extension_mm: Largest excess of a hip-ankle distance over thigh + shank
            along the evaluated patterns (:func:`leg_extension_m`); positive: the IK
            stretched a leg straight there, so the multi-body motion misses the pattern.
    """

    scenario: str
    duration_s: float
    dt_s: float
    com_height_m: float
    steps: int
    solve_ms: float
    regeneration_ms: float
    cart_table_3steps_us: float
    correction: tuple[dict[str, float], ...]
    correction_all: tuple[dict[str, Any], ...]
    footsteps: tuple[dict[str, Any], ...]
    stance: tuple[dict[str, Any], ...]
    adjustment_max_mm: float
    samples: dict[str, np.ndarray]
    generator: str = "cart_table"
    book: bool = False
    evaluation_com_height_m: float = math.nan
    zmp_error: dict[str, float] = field(default_factory=dict)
    modification_max_mm: float = 0.0
    modification_median_mm: float = 0.0
    generation_ms: float = math.nan
    leg_extension_mm: float = math.nan

    def as_dict(self, samples: bool = True) -> dict[str, Any]:
        """Plain JSON-ready values (arrays as lists, NaN as ``None``).

        Args:
            samples: Include the stitched samples (the bulk of the output).
        """
        out: dict[str, Any] = {}
        for name in (
            "scenario", "duration_s", "dt_s", "com_height_m", "steps", "solve_ms",
            "regeneration_ms", "cart_table_3steps_us", "adjustment_max_mm", "generator",
            "book", "evaluation_com_height_m", "modification_max_mm",
            "modification_median_mm", "generation_ms", "leg_extension_mm",
        ):  # fmt: skip
            out[name] = json_number(getattr(self, name))
        out["zmp_error"] = {k: json_number(v) for k, v in self.zmp_error.items()}
        out["correction"] = [dict(c) for c in self.correction]
        out["correction_all"] = [dict(c) for c in self.correction_all]
        out["footsteps"] = [dict(s) for s in self.footsteps]
        out["stance"] = [dict(s) for s in self.stance]
        if samples:
            out["samples"] = {k: v.tolist() for k, v in self.samples.items()}
        return out


def home_stance(robot: RobotModel) -> tuple[Footstep, Footstep, np.ndarray]:
    """The soles and the CoM at the ``home`` keyframe.

    Returns:
        ``(left, right, com_xy)``: the soles side by side at their home distance around
        their midpoint, and the home CoM's x, y.
    """
    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    left_xy = data.site_xpos[robot.sole_site["left"]][:2]
    right_xy = data.site_xpos[robot.sole_site["right"]][:2]
    mid = 0.5 * (left_xy + right_xy)
    width = float(np.linalg.norm(left_xy - right_xy))
    left, right = stance_footsteps(x_m=float(mid[0]), y_m=float(mid[1]), width_m=width)
    return left, right, data.subtree_com[robot.pelvis_body][:2].copy()


def _grid_index(t_s: float, dt_s: float) -> int:
    """The first sample index at or after ``t_s``."""
    return int(math.ceil(t_s / dt_s - 1e-6))


def _cart_table_solve_us(
    schedule: Schedule, sampled: SampledSchedule, config: WalkConfig, com_xy: np.ndarray
) -> float:
    times = []
    for _ in range(CART_TABLE_REPEATS):
        start = time.perf_counter()
        solve_pattern(schedule, sampled, config, com_xy, com_xy)
        times.append(1e6 * (time.perf_counter() - start))
    return float(statistics.median(times))


def offline_regenerations(scenario: Scenario, planner: OnlinePlanner) -> Iterator[Regeneration]:
    """Regenerate a scenario's pattern as the control loop would, without physics.

    The planner jumps from one regeneration instant to the next: at t = 0, then at every
    touchdown while walking, or, while standing, at the next command or when the
    standing horizon runs out. ``walker plan`` and ``walker bench`` both walk this way.

    Args:
        scenario: The scenario; only its duration and commands are used.
        planner: A fresh planner at t = 0, with its corrector.

    Yields:
        Every regeneration, in time order, until the scenario's duration.
    """
    config = planner.config
    dt = config.dt_s
    end_index = _grid_index(scenario.duration_s, dt)
    command_times = [c.t_s for c in scenario.commands]
    k = 0
    while k < end_index:
        t = k * dt
        yield planner.regenerate(t, command_at(scenario, t))
        touchdown = planner.next_touchdown_s
        if touchdown is not None:
            t_next = touchdown
        else:
            later = [c for c in command_times if c > t + 1e-9]
            t_next = planner.pattern.t[-1] - 0.5 * config.tail_s
            if later:
                t_next = min(t_next, later[0])
        k = max(k + 1, _grid_index(t_next, dt))


def plan_config(
    scenario: Scenario, robot: RobotModel, generator: str | None = None, book: bool = False
) -> WalkConfig:
    """The walk configuration ``walker plan`` generates with.

    Args:
        scenario: The scenario; its ``[walk]`` table, unless ``book``.
        robot: The model (home CoM height, gravity).
        generator: ``"cart_table"`` or ``"lip"``; ``None`` keeps the walk's.
        book: Replace the scenario's timing, cart height and LIP weights by the book's
            example (:data:`BOOK_CONFIG`: z_c = 0.8 m, T_sup = 0.7 s, T_dbl = 0.1 s,
            a = 10, b = 1); its footing (first swing, step limit) is kept.
    """
    walk = scenario.walk
    if book:
        walk = dataclasses.replace(
            walk,
            com_height_m=BOOK_CONFIG.com_height_m,
            single_support_s=BOOK_CONFIG.single_support_s,
            double_support_s=BOOK_CONFIG.double_support_s,
            lip_weight_position=BOOK_CONFIG.lip_weight_position,
            lip_weight_velocity=BOOK_CONFIG.lip_weight_velocity,
        )
    if generator is not None:
        if generator not in GENERATORS:
            raise ValueError(f"unknown generator {generator!r}; allowed {', '.join(GENERATORS)}")
        walk = dataclasses.replace(walk, generator=generator)
    return walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))


def leg_extension_m(multibody: MultibodyZmp, pattern: Pattern) -> float:
    """How far the longer hip-ankle distance of a pattern exceeds the straight leg, m.

    The pelvis follows the pattern's CoM at ``multibody``'s height, as in
    :meth:`MultibodyZmp.motion`. Negative: both legs reach at every sample (by that much).
    """
    robot = multibody.robot
    pos, yaw = multibody.pelvis_trajectory(pattern)
    R = rot_z(yaw)
    feet = {"left": pattern.sampled.left_foot, "right": pattern.sampled.right_foot}
    worst = -math.inf
    for side in SIDES:
        span = robot.leg_span[side]
        hip = pos + R @ span.hip_in_pelvis_m
        ankle = feet[side][:, :3].copy()
        if span.ankle_in_sole_m[0] == 0.0 and span.ankle_in_sole_m[1] == 0.0:
            ankle[:, 2] += span.ankle_in_sole_m[2]
        else:
            ankle += rot_z(feet[side][:, 3]) @ span.ankle_in_sole_m
        reach = np.linalg.norm(hip - ankle, axis=1) - span.length_m
        worst = max(worst, float(np.max(reach)))
    return worst


def reachable_com_height(
    robot: RobotModel, patterns: Iterable[Pattern], com_height_m: float
) -> float:
    """The highest CoM height, at most ``com_height_m``, at which the legs reach.

    Searched downwards on a :data:`REACH_STEP_M` grid: at every sample of every pattern
    both hip-ankle distances must stay :data:`REACH_MARGIN_M` inside thigh + shank
    (closed-form IK would otherwise stretch the leg straight and miss the target).
    """
    patterns = list(patterns)
    multibody = MultibodyZmp(robot, iterations=0)
    height = com_height_m
    while height > 0.5 * robot.home_com_height_m:
        multibody.set_com_height(height)
        if max(leg_extension_m(multibody, p) for p in patterns) <= -REACH_MARGIN_M:
            return height
        grid = math.floor(height / REACH_STEP_M + 1e-9) * REACH_STEP_M
        height = round(grid if grid < height - 1e-9 else grid - REACH_STEP_M, 6)
    raise ValueError(f"the legs do not reach at any CoM height up to {com_height_m:g} m")


def generation_ms(regenerations: Iterable[Regeneration], generator: str) -> list[float]:
    """Wall times of the three-step regenerations that ``generator`` made while walking.

    For the LIP generator, its own patterns only (not the cart-table transitions at the
    start and the stop).
    """
    return [
        r.total_ms
        for r in regenerations
        if r.landed is not None
        and len(r.pattern.schedule.steps) == HORIZON_STEPS
        and r.pattern.generator == generator
    ]


def _uncorrected_patterns(
    scenario: Scenario, config: WalkConfig, robot: RobotModel
) -> list[Pattern]:
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    planner = OnlinePlanner(
        config, limits, left, right, com_xy, config.first_swing, config.max_steps
    )
    return [r.pattern for r in offline_regenerations(scenario, planner)]


def evaluation_height(
    scenario: Scenario, robot: RobotModel, configs: Iterable[WalkConfig]
) -> float:
    """The CoM height at which the multi-body ZMP of the planned walks is evaluated.

    The cart height where the legs reach it along every (uncorrected) pattern of every
    configuration, else the highest height below it where they do.
    """
    configs = list(configs)
    patterns = [p for c in configs for p in _uncorrected_patterns(scenario, c, robot)]
    return reachable_com_height(robot, patterns, min(c.z_c_m for c in configs))


def plan_scenario(
    scenario: Scenario,
    *,
    robot: RobotModel | None = None,
    generator: str | None = None,
    book: bool = False,
    evaluation_com_height_m: float | None = None,
) -> PlanResult:
    """Generate a scenario's walking pattern offline, without physics.

    The planner starts from the model's home stance and follows the command timeline
    as the control loop would, but jumps from one regeneration instant to the next: at
    t = 0, then at every touchdown while walking, or, while standing, at the next
    command or when the standing horizon runs out. Every new cart-table pattern gets
    :data:`PLAN_CORRECTION_ITERATIONS` multi-body corrections on every sample (the LIP
    generator's are left uncorrected, as in the book). The part of each pattern that
    runs until the next regeneration is kept and stitched.

    Args:
        scenario: The scenario; only its walk settings and commands are used.
        robot: The compiled model; loaded from the default scene when ``None``.
        generator: ``"cart_table"`` or ``"lip"``; ``None``: the scenario's.
        book: Walk with the book's example parameters (:func:`plan_config`).
        evaluation_com_height_m: CoM height of the multi-body model (the pelvis follows
            the CoM there); ``None``: the cart height. See :func:`evaluation_height`.

    Returns:
        The stitched pattern, its timings and the correction record.
    """
    robot = robot if robot is not None else RobotModel()
    config = plan_config(scenario, robot, generator, book)
    height = config.z_c_m if evaluation_com_height_m is None else evaluation_com_height_m
    multibody = MultibodyZmp(robot, iterations=PLAN_CORRECTION_ITERATIONS, stride=1)
    multibody.set_com_height(height)
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    uncorrected: list[Pattern] = []

    def corrector(pattern: Pattern, solver: StartConstrainedSolver) -> Pattern:
        uncorrected.append(pattern)  # kept by reference: costs nothing inside the timing
        return multibody.correct(pattern, solver, report_final=True)

    planner = OnlinePlanner(
        config, limits, left, right, com_xy, config.first_swing, config.max_steps,
        corrector=corrector,
    )  # fmt: skip
    dt = config.dt_s
    end_index = _grid_index(scenario.duration_s, dt)
    parts: list[tuple[Regeneration, Pattern]] = []
    modifications: list[tuple[float, float]] = []
    previous: Pattern | None = None
    for regeneration in offline_regenerations(scenario, planner):
        # The LIP generator is the book's uncorrected one: its pattern is its own "before".
        corrected = bool(uncorrected) and uncorrected[-1] is not regeneration.pattern
        parts.append((regeneration, uncorrected.pop() if corrected else regeneration.pattern))
        if regeneration.landed is not None:
            mods = previous.foot_modifications_m if previous is not None else ()
            modifications.append(mods[0] if mods else (0.0, 0.0))
        previous = regeneration.pattern

    samples = _stitch(parts, multibody, dt, end_index)
    landed = [(r.t_s, r.landed) for r, _ in parts if r.landed is not None]
    footsteps = tuple(
        {
            "side": step.side,
            "x": step.x_m,
            "y": step.y_m,
            "yaw": step.yaw_rad,
            "t_touchdown": t_s,
            "planned_x": step.x_m - mod[0],
            "planned_y": step.y_m - mod[1],
        }
        for (t_s, step), mod in zip(landed, modifications, strict=True)
    )
    mod_mm = [1e3 * math.hypot(*m) for m in modifications]
    full = [r for r, _ in parts if len(r.pattern.schedule.steps) == 3]
    walking = [r for r in full if r.landed is not None]
    first = walking[0] if walking else (full[0] if full else None)
    if first is not None:
        cart_us = _cart_table_solve_us(
            first.pattern.schedule, first.pattern.sampled, config, first.pattern.com[0]
        )
    else:
        support = right if config.first_swing == "left" else left
        steps = plan_footsteps(support, [WalkParameters(sx_m=0.2)] * 3, limits)
        schedule = build_schedule(0.0, left, right, None, midpoint(left, right), steps, config)
        cart_us = _cart_table_solve_us(schedule, sample_schedule(schedule, config), config, com_xy)
    return PlanResult(
        scenario=scenario.name,
        duration_s=scenario.duration_s,
        dt_s=dt,
        com_height_m=config.z_c_m,
        steps=len(footsteps),
        solve_ms=median([r.pattern.solve_ms for r, _ in parts]),
        regeneration_ms=median([r.total_ms for r in full]),
        cart_table_3steps_us=cart_us,
        correction=tuple(first.pattern.correction) if first is not None else (),
        correction_all=tuple(
            {
                "t": r.t_s,
                "steps": len(r.pattern.schedule.steps),
                "correction": [dict(c) for c in r.pattern.correction],
            }
            for r, _ in parts
        ),
        footsteps=footsteps,
        stance=tuple(
            {"side": f.side, "x": f.x_m, "y": f.y_m, "yaw": f.yaw_rad} for f in (left, right)
        ),
        adjustment_max_mm=1e3 * float(np.max(np.linalg.norm(samples.pop("adjustment"), axis=1))),
        samples=samples,
        generator=config.generator,
        book=book,
        evaluation_com_height_m=height,
        zmp_error=walk_zmp_error(samples, config.generator != "lip", config.z_c_m, height, dt),
        leg_extension_mm=1e3
        * max(leg_extension_m(multibody, p) for r, before in parts for p in (r.pattern, before)),
        modification_max_mm=max(mod_mm, default=0.0),
        modification_median_mm=median(mod_mm) if mod_mm else 0.0,
        generation_ms=median(generation_ms([r for r, _ in parts], config.generator)),
    )


def walk_span(support: np.ndarray) -> slice:
    """The samples from the first lift-off to the last touchdown (all when standing)."""
    single = np.flatnonzero(support != 0)
    if not len(single):
        return slice(0, len(support))
    return slice(int(single[0]), int(single[-1]) + 1)


def _error_mm(planned: np.ndarray, multibody: np.ndarray) -> tuple[float, float]:
    error = 1e3 * np.linalg.norm(multibody - planned, axis=1)
    return float(np.sqrt(np.mean(error**2))), float(np.max(error))


def walk_zmp_error(
    samples: dict[str, np.ndarray],
    corrected: bool,
    com_height_m: float,
    evaluation_com_height_m: float,
    dt_s: float,
) -> dict[str, float]:
    """Planned against multi-body ZMP over the walk (:func:`walk_span`), RMS and max, mm.

    ``before_*`` compares the uncorrected pattern's planned ZMP with its multi-body ZMP,
    ``after_*`` the corrected pattern's (NaN when ``corrected`` is false).
    ``height_mismatch_rms_mm`` is the part a cart alone would show when evaluated at
    another height than planned: the cart-table ZMP of the CoM at the evaluation height
    against the one at the cart height (0 when they are equal).
    """
    span = walk_span(samples["support"])
    before = _error_mm(samples["zmp_planned_before"][span], samples["zmp_multibody_before"][span])
    after = (
        _error_mm(samples["zmp_planned"][span], samples["zmp_multibody_after"][span])
        if corrected
        else (math.nan, math.nan)
    )
    com = samples["com"]
    mismatch = _error_mm(
        zmp_of_com(com, com_height_m, dt_s)[span],
        zmp_of_com(com, evaluation_com_height_m, dt_s)[span],
    )
    return {
        "before_rms_mm": before[0],
        "before_max_mm": before[1],
        "after_rms_mm": after[0],
        "after_max_mm": after[1],
        "height_mismatch_rms_mm": mismatch[0],
    }


def plan_generators(
    scenario: Scenario,
    *,
    robot: RobotModel | None = None,
    generators: Iterable[str] = GENERATORS,
    book: bool = False,
) -> dict[str, PlanResult]:
    """:func:`plan_scenario` per generator, evaluated at one common CoM height.

    Without ``book`` the multi-body model walks at the scenario's cart height (held to
    the model's band, :data:`~walker.planning.config.COM_HEIGHT_BAND_M`). With ``book``
    z_c = 0.8 m is above the band: the evaluation height is then the highest one at or
    below it where the legs reach along every generator's walk
    (:func:`evaluation_height`); the pattern is still planned at 0.8 m.
    """
    robot = robot if robot is not None else RobotModel()
    generators = list(generators)
    height = None
    if book:
        configs = [plan_config(scenario, robot, g, book) for g in generators]
        height = evaluation_height(scenario, robot, configs)
    return {
        g: plan_scenario(
            scenario, robot=robot, generator=g, book=book, evaluation_com_height_m=height
        )
        for g in generators
    }


def _stitch(
    parts: list[tuple[Regeneration, Pattern]],
    multibody: MultibodyZmp,
    dt_s: float,
    end_index: int,
) -> dict[str, np.ndarray]:
    """Concatenate each regeneration's samples up to the next one (the last: to the end)."""
    chunks: dict[str, list[np.ndarray]] = {}
    for i, (regeneration, before) in enumerate(parts):
        pattern = regeneration.pattern
        k_start = _grid_index(regeneration.t_s, dt_s)
        k_stop = _grid_index(parts[i + 1][0].t_s, dt_s) if i + 1 < len(parts) else end_index + 1
        n = min(k_stop - k_start, len(pattern.t))
        s = pattern.sampled
        fields = {
            "t": pattern.t,
            "zmp_reference": s.zmp_reference,
            "zmp_planned": pattern.zmp_planned,
            "zmp_planned_before": before.zmp_planned,
            "com": pattern.com,
            "zmp_multibody_before": multibody.evaluate(before),
            "zmp_multibody_after": multibody.evaluate(pattern),
            "left_foot": s.left_foot,
            "right_foot": s.right_foot,
            "support": s.support,
            "adjustment": pattern.zmp_adjustment,
        }
        for name, values in fields.items():
            chunks.setdefault(name, []).append(np.asarray(values)[:n])
    return {name: np.concatenate(values) for name, values in chunks.items()}
