"""``walker plan``: a scenario's walking pattern generated offline, without physics.

The planner follows the command timeline as the control loop would, jumping from one
regeneration instant to the next, and every new pattern gets the full multi-body
correction; the executed parts are stitched for ``walker plan --plot`` and its figures.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from walker.control.multibody import MultibodyZmp
from walker.frontends.results import json_number, median
from walker.model import RobotModel
from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    Footstep,
    StepLimits,
    WalkParameters,
    plan_footsteps,
    stance_footsteps,
)
from walker.planning.online import OnlinePlanner, Regeneration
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
            ``zmp_reference``, ``zmp_planned``, ``com`` (cart), ``zmp_multibody_before``
            and ``zmp_multibody_after`` (the multi-body ZMP of the uncorrected and the
            corrected pattern), all (N, 2), ``left_foot`` and ``right_foot`` (N, 4: x,
            y, z, yaw) and ``support`` (N,: 0 double, 1 left, 2 right).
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

    def as_dict(self, samples: bool = True) -> dict[str, Any]:
        """Plain JSON-ready values (arrays as lists, NaN as ``None``).

        Args:
            samples: Include the stitched samples (the bulk of the output).
        """
        out: dict[str, Any] = {}
        for name in (
            "scenario", "duration_s", "dt_s", "com_height_m", "steps", "solve_ms",
            "regeneration_ms", "cart_table_3steps_us", "adjustment_max_mm",
        ):  # fmt: skip
            out[name] = json_number(getattr(self, name))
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


def plan_scenario(scenario: Scenario, *, robot: RobotModel | None = None) -> PlanResult:
    """Generate a scenario's walking pattern offline, without physics.

    The planner starts from the model's home stance and follows the command timeline
    as the control loop would, but jumps from one regeneration instant to the next: at
    t = 0, then at every touchdown while walking, or, while standing, at the next
    command or when the standing horizon runs out. Every new pattern gets
    :data:`PLAN_CORRECTION_ITERATIONS` multi-body corrections on every sample. The part
    of each pattern that runs until the next regeneration is kept and stitched.

    Args:
        scenario: The scenario; only its walk settings and commands are used.
        robot: The compiled model; loaded from the default scene when ``None``.

    Returns:
        The stitched pattern, its timings and the correction record.
    """
    robot = robot if robot is not None else RobotModel()
    config = scenario.walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))
    multibody = MultibodyZmp(robot, iterations=PLAN_CORRECTION_ITERATIONS, stride=1)
    multibody.set_com_height(config.z_c_m)
    left, right, com_xy = home_stance(robot)
    limits = StepLimits(stance_width_m=float(np.linalg.norm(left.xy - right.xy)))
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
    for regeneration in offline_regenerations(scenario, planner):
        # The LIP generator is the book's uncorrected one: its pattern is its own "before".
        corrected = bool(uncorrected) and uncorrected[-1] is not regeneration.pattern
        parts.append((regeneration, uncorrected.pop() if corrected else regeneration.pattern))

    samples = _stitch(parts, multibody, dt, end_index)
    footsteps = tuple(
        {
            "side": r.landed.side,
            "x": r.landed.x_m,
            "y": r.landed.y_m,
            "yaw": r.landed.yaw_rad,
            "t_touchdown": r.t_s,
        }
        for r, _ in parts
        if r.landed is not None
    )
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
    )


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
