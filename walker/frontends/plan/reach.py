"""Where the legs reach: a pattern's leg extension and the highest CoM height at which
the multi-body ZMP of the planned walks is evaluated."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from walker.components.registry import GENERATORS as GENERATOR_REGISTRY
from walker.control.multibody import MultibodyZmp
from walker.control.simulation import robot_step_limits
from walker.frontends.plan.regenerations import home_stance, offline_regenerations
from walker.model import SIDES, RobotModel
from walker.planning.config import WalkConfig
from walker.planning.online import OnlinePlanner
from walker.planning.pattern import Pattern
from walker.robots.leg_ik import rot_z
from walker.scenario import Scenario

REACH_MARGIN_M = 1e-3
"""A leg reaches when its hip-ankle distance stays this far inside thigh + shank."""
REACH_STEP_M = 0.005
"""Grid on which the highest reachable evaluation height is searched (``--book``)."""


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


def _uncorrected_patterns(
    scenario: Scenario, config: WalkConfig, robot: RobotModel
) -> list[Pattern]:
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    planner = OnlinePlanner(
        config, limits, left, right, com_xy, config.first_swing, config.max_steps,
        generator=GENERATOR_REGISTRY.factory(config.generator),
    )  # fmt: skip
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
