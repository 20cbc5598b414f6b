"""The planning figures: the three-step regeneration (with its breakdown), the LIP
generator's beside it, and the cart-table solve and its scaling."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from walker.control.multibody import MultibodyZmp
from walker.control.simulation import LoopSettings, robot_step_limits
from walker.control.terrain_targets import KnownTerrainTargets
from walker.errors import WalkerError
from walker.frontends.bench.settings import HORIZON_STEPS, SCALING_SIZES, SEED, nan_median
from walker.frontends.plan import generation_ms, home_stance, offline_regenerations
from walker.model import RobotModel
from walker.planning import cart_table
from walker.planning.config import WalkConfig
from walker.planning.online import OnlinePlanner
from walker.planning.pattern import Pattern, solve_pattern
from walker.scenario import Scenario


@dataclass(frozen=True)
class RegenerationBench:
    """Timings of the three-step regenerations of a forward walk.

    Attributes:
        regeneration_ms: Median wall time of one regeneration (``Regeneration.total_ms``).
        breakdown_ms: Medians per regeneration of ``cart_table_solve`` (the pattern's
            solve plus the correction solves), ``ik_horizon`` (leg IK along the
            horizon), ``inverse_dynamics`` (``mj_inverse`` per evaluated sample) and
            ``other`` (the rest: schedule, sampling, footsteps). Medians of parts need
            not add up to the median of the whole.
        count: Regenerations timed.
        first_walking: The first three-step pattern planned while walking (for the
            cart-table figure).
    """

    regeneration_ms: float
    breakdown_ms: dict[str, float]
    count: int
    first_walking: Pattern


def bench_regeneration(
    robot: RobotModel, scenario: Scenario, walks: int, loop: LoopSettings | None = None
) -> RegenerationBench:
    """Time the three-step regenerations of ``scenario``'s walk as the loop runs them.

    The planner starts from the home stance with the loop's corrector
    (:meth:`MultibodyZmp.correct_fast` with the :class:`LoopSettings` iterations and
    stride) and regenerates at every touchdown without physics. One walk warms the
    factorization caches untimed; ``walks`` more are timed. On a scenario with known
    terrain the landings are fitted onto it and the correction runs on the lifted
    horizon, as in the loop.

    Args:
        robot: The compiled model.
        scenario: A walking scenario (``forward.toml``).
        walks: Timed walks.
        loop: The loop settings (defaults: :class:`LoopSettings`).

    Returns:
        The medians over all three-step regenerations of the timed walks.

    Raises:
        WalkerError: The walk never plans three steps.
    """
    loop = loop or LoopSettings()
    config = scenario.walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))
    multibody = MultibodyZmp(
        robot, iterations=loop.correction_iterations, stride=loop.correction_stride
    )
    multibody.set_com_height(config.z_c_m)
    known = scenario.terrain.known()
    if loop.terrain_correction:
        multibody.terrain = KnownTerrainTargets.of(
            known, config.step_height_m, robot.sole_size_m[0]
        )
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    totals: list[float] = []
    parts: dict[str, list[float]] = {
        "cart_table_solve": [], "ik_horizon": [], "inverse_dynamics": [], "other": [],
    }  # fmt: skip
    first_walking: Pattern | None = None
    for walk in range(walks + 1):
        planner = OnlinePlanner(
            config, limits, left, right, com_xy, config.first_swing, config.max_steps,
            corrector=multibody.correct_fast, terrain=None if known.flat else known,
        )  # fmt: skip
        before = dict(multibody.timing_ms)
        for regeneration in offline_regenerations(scenario, planner):
            after = dict(multibody.timing_ms)
            pattern = regeneration.pattern
            if walk > 0 and len(pattern.schedule.steps) == HORIZON_STEPS:
                solve = pattern.solve_ms + after["solve"] - before["solve"]
                ik = after["ik"] - before["ik"]
                inverse = after["inverse_dynamics"] - before["inverse_dynamics"]
                totals.append(regeneration.total_ms)
                parts["cart_table_solve"].append(solve)
                parts["ik_horizon"].append(ik)
                parts["inverse_dynamics"].append(inverse)
                parts["other"].append(regeneration.total_ms - solve - ik - inverse)
                if first_walking is None and regeneration.landed is not None:
                    first_walking = pattern
            before = after
    if not totals or first_walking is None:
        raise WalkerError(f"{scenario.path}: the walk never plans {HORIZON_STEPS} steps")
    return RegenerationBench(
        regeneration_ms=nan_median(totals),
        breakdown_ms={name: nan_median(values) for name, values in parts.items()},
        count=len(totals),
        first_walking=first_walking,
    )


def bench_lip_regeneration(robot: RobotModel, scenario: Scenario, walks: int) -> tuple[float, int]:
    """Median wall time of a three-step regeneration by the book's LIP generator, ms.

    The same walk as :func:`bench_regeneration` with ``walk.generator = "lip"`` (no
    corrector: the book's generator is uncorrected); only the LIP's own patterns are
    timed (:func:`walker.frontends.plan.generation_ms`), after one untimed walk.

    Returns:
        ``(median_ms, count)``.
    """
    config = dataclasses.replace(scenario.walk, generator="lip").for_model(
        robot.home_com_height_m, -float(robot.model.opt.gravity[2])
    )
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    times: list[float] = []
    for walk in range(walks + 1):
        planner = OnlinePlanner(
            config, limits, left, right, com_xy, config.first_swing, config.max_steps
        )
        timed = generation_ms(offline_regenerations(scenario, planner), "lip")
        if walk > 0:
            times += timed
    return nan_median(times), len(times)


def bench_cart_table_3steps(pattern: Pattern, config: WalkConfig, repeats: int) -> float:
    """Median time of :func:`solve_pattern` (x and y) on a three-step horizon, µs.

    Args:
        pattern: A three-step pattern planned while walking; its schedule, sampling and
            start state are solved again.
        config: The walk configuration it was planned with.
        repeats: Solves timed.
    """
    com_now, com_next, com_before = pattern.com[0], pattern.com[1], pattern.com_before
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        solve_pattern(pattern.schedule, pattern.sampled, config, com_now, com_next, com_before)
        times.append(time.perf_counter() - start)
    return 1e6 * nan_median(times)


def bench_cart_table_scaling(
    config: WalkConfig, repeats: int, sizes: tuple[int, ...] = SCALING_SIZES
) -> tuple[float, dict[int, float]]:
    """Slope of log(time) against log(N) of a fresh factorization and solve.

    :func:`cart_table.solve_com` caches its factor by N, so the cache is cleared before
    every timed call: each timing is one ``dgttrf`` plus one ``dgttrs`` on a random
    (N, 2) ZMP (seeded).

    Args:
        config: Supplies the cart height and the sampling period.
        repeats: Timed calls per N.
        sizes: The horizon lengths N.

    Returns:
        ``(exponent, median time in µs by N)``.
    """
    rng = np.random.default_rng(SEED)
    medians: dict[int, float] = {}
    for n in sizes:
        zmp = rng.uniform(-0.1, 0.1, size=(n, 2))
        times = []
        for _ in range(repeats):
            cart_table.factorize.cache_clear()
            start = time.perf_counter()
            cart_table.solve_com(zmp, config.z_c_m, config.dt_s)
            times.append(time.perf_counter() - start)
        medians[n] = 1e6 * nan_median(times)
    cart_table.factorize.cache_clear()
    slope = np.polyfit(np.log(list(medians)), np.log(list(medians.values())), 1)[0]
    return float(slope), medians
