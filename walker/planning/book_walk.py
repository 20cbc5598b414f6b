"""The book's 3D-LIP walk (Kajita et al., Fig. 4.31) generated offline by the online planner.

The planner is driven as the control loop drives it, regenerating at every touchdown,
and the executed part of every pattern (from its start to the next regeneration) is
stitched into one walk. No physics, no MuJoCo: this is what ``walker plan`` can plot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from walker.planning.config import WalkConfig
from walker.planning.footsteps import StepLimits, WalkParameters, stance_footsteps
from walker.planning.online import OnlinePlanner, Regeneration

BOOK_CONFIG = WalkConfig(
    com_height_m=0.8,
    single_support_s=0.7,
    double_support_s=0.1,
    generator="lip",
    lip_weight_position=10.0,
    lip_weight_velocity=1.0,
)
"""z_c = 0.8 m, T_sup = 0.7 s, T_dbl = 0.1 s, a = 10, b = 1 (§4.3.6)."""
BOOK_COMMAND = WalkParameters(sx_m=0.3, sy_m=0.2, stheta_rad=0.0)
"""s_x = 0.3 m, s_y = 0.2 m."""

CommandOf = Callable[[OnlinePlanner, float], WalkParameters | None]


@dataclass(frozen=True)
class ExecutedWalk:
    """The stitched walk: what would run, sample by sample.

    Attributes:
        t: Sample times, shape (N,).
        com: CoM x, y, shape (N, 2).
        zmp: The pendulum's ZMP (at the modified foot places), shape (N, 2).
        regenerations: Every regeneration, in order.
        landed_xy_m: Where each step landed (the modified place), shape (n, 2).
        modification_xy_m: Its modification :math:`p^* - p` when it landed, shape (n, 2).
    """

    t: np.ndarray
    com: np.ndarray
    zmp: np.ndarray
    regenerations: tuple[Regeneration, ...]
    landed_xy_m: np.ndarray
    modification_xy_m: np.ndarray


def walk_offline(planner: OnlinePlanner, command_of: CommandOf, duration_s: float) -> ExecutedWalk:
    """Drive ``planner`` every ``dt_s`` for ``duration_s`` and stitch what it executes.

    Args:
        planner: A planner just constructed (its standing pattern starts now).
        command_of: The command at a time, given the planner (e.g. by steps taken).
        duration_s: How long to walk.

    Returns:
        The executed walk.
    """
    dt = planner.config.dt_s
    n = int(round(duration_s / dt))
    t0 = planner.pattern.t[0]
    com, zmp = np.empty((n, 2)), np.empty((n, 2))
    regenerations: list[Regeneration] = []
    landed: list[np.ndarray] = []
    modifications: list[tuple[float, float]] = []
    for i in range(n):
        t = t0 + i * dt
        command = command_of(planner, t)
        if planner.due(t, command):
            old = planner.pattern
            regeneration = planner.regenerate(t, command)
            regenerations.append(regeneration)
            if regeneration.landed is not None:
                landed.append(regeneration.landed.xy)
                mods = old.foot_modifications_m
                modifications.append(mods[0] if mods else (0.0, 0.0))
        k = planner.pattern.index(t)
        com[i], zmp[i] = planner.pattern.com[k], planner.pattern.zmp_planned[k]
    return ExecutedWalk(
        t0 + dt * np.arange(n),
        com,
        zmp,
        tuple(regenerations),
        np.array(landed).reshape(-1, 2),
        np.array(modifications).reshape(-1, 2),
    )


def lip_walk_example(
    steps: int = 10, config: WalkConfig = BOOK_CONFIG, command: WalkParameters = BOOK_COMMAND
) -> ExecutedWalk:
    """The book's example: ``steps`` steps of ``command`` from standing, then a stop.

    The feet start side by side ``command.sy_m`` apart; the left foot swings first.

    Args:
        steps: Walking steps before the closing one.
        config: Walk configuration (the book's by default).
        command: Walk parameters of every step.

    Returns:
        The executed walk, long enough to end standing.
    """
    left, right = stance_footsteps(width_m=command.sy_m)
    limits = StepLimits(stance_width_m=command.sy_m)
    planner = OnlinePlanner(config, limits, left, right, np.zeros(2), max_steps=steps)
    duration_s = config.initial_double_support_s + (steps + 2) * config.step_s + 1.5
    return walk_offline(planner, lambda p, t: command, duration_s)
