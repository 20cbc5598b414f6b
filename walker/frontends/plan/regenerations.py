"""Regenerating a scenario's pattern as the control loop would, without physics: the
home stance, the walk configuration, the regeneration instants and their timings."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Iterator

import mujoco
import numpy as np

from walker.model import RobotModel
from walker.planning.book_walk import BOOK_CONFIG
from walker.planning.config import GENERATORS, WalkConfig
from walker.planning.footsteps import Footstep, stance_footsteps
from walker.planning.online import HORIZON_STEPS, OnlinePlanner, Regeneration
from walker.scenario import Scenario, command_at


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


def grid_index(t_s: float, dt_s: float) -> int:
    """The first sample index at or after ``t_s``."""
    return int(math.ceil(t_s / dt_s - 1e-6))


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
    end_index = grid_index(scenario.duration_s, dt)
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
        k = max(k + 1, grid_index(t_next, dt))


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
