"""Generating a scenario's pattern offline with the multi-body correction, per generator,
and stitching the executed parts."""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from walker.components.registry import GENERATORS as GENERATOR_REGISTRY
from walker.control.multibody import MultibodyZmp
from walker.control.simulation import robot_step_limits
from walker.control.terrain_targets import KnownTerrainTargets
from walker.frontends.plan.reach import evaluation_height, leg_extension_m
from walker.frontends.plan.regenerations import (
    generation_ms,
    grid_index,
    home_stance,
    offline_regenerations,
    plan_config,
)
from walker.frontends.plan.result import PlanResult
from walker.frontends.plan.zmp_error import walk_zmp_error
from walker.frontends.results import median
from walker.model import RobotModel
from walker.planning.config import GENERATORS, WalkConfig
from walker.planning.footsteps import WalkParameters, plan_footsteps
from walker.planning.online import OnlinePlanner, Regeneration
from walker.planning.pattern import Pattern, StartConstrainedSolver, solve_pattern
from walker.planning.schedule import (
    SampledSchedule,
    Schedule,
    build_schedule,
    midpoint,
    sample_schedule,
)
from walker.scenario import Scenario

PLAN_CORRECTION_ITERATIONS = 3
CART_TABLE_REPEATS = 50


def _cart_table_solve_us(
    schedule: Schedule, sampled: SampledSchedule, config: WalkConfig, com_xy: np.ndarray
) -> float:
    times = []
    for _ in range(CART_TABLE_REPEATS):
        start = time.perf_counter()
        solve_pattern(schedule, sampled, config, com_xy, com_xy)
        times.append(1e6 * (time.perf_counter() - start))
    return float(statistics.median(times))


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
        scenario: The scenario; only its walk settings, commands and known terrain are
            used (the landings are fitted onto it, and the correction and the multi-body
            ZMP run on the horizon lifted onto it, as the control loop's do).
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

    known = scenario.terrain.known()  # the landings are fitted onto known terrain
    # ... and the correction runs on the horizon lifted onto it.
    multibody.terrain = KnownTerrainTargets.of(known, config.step_height_m, robot.sole_size_m[0])
    planner = OnlinePlanner(
        config, limits, left, right, com_xy, config.first_swing, config.max_steps,
        corrector=corrector, terrain=None if known.flat else known,
        generator=GENERATOR_REGISTRY.factory(config.generator),
    )  # fmt: skip
    dt = config.dt_s
    end_index = grid_index(scenario.duration_s, dt)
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
        k_start = grid_index(regeneration.t_s, dt_s)
        k_stop = grid_index(parts[i + 1][0].t_s, dt_s) if i + 1 < len(parts) else end_index + 1
        n = min(k_stop - k_start, len(pattern.t))
        s = pattern.sampled
        fields = {
            "t": pattern.t,
            "zmp_reference": s.zmp_reference,
            "zmp_planned": pattern.zmp_planned,
            "zmp_planned_before": before.zmp_planned,
            "com": pattern.com,
            # The uncorrected CoM, with the corrected pattern's pelvis drop (as the
            # correction's first iteration has it).
            "zmp_multibody_before": multibody.evaluate(
                replace(before, pelvis_drop_m=pattern.pelvis_drop_m)
            ),
            "zmp_multibody_after": multibody.evaluate(pattern),
            "left_foot": s.left_foot,
            "right_foot": s.right_foot,
            "support": s.support,
            "adjustment": pattern.zmp_adjustment,
        }
        for name, values in fields.items():
            chunks.setdefault(name, []).append(np.asarray(values)[:n])
    return {name: np.concatenate(values) for name, values in chunks.items()}
