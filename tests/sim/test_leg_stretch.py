"""The pelvis comes down where the pattern would stretch a leg: analytic drops, a
smooth envelope, and over random commands every executed sample keeps the knee bent."""

from __future__ import annotations

import math
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from walker.control.leg_stretch import StretchLimits, needed_drop_m, smoothed_drop_m
from walker.control.multibody import MultibodyZmp
from walker.control.simulation import WalkingSimulation
from walker.control.stabilizer import StabilizerGains
from walker.model import SIDES, LegSpan, RobotModel
from walker.planning.config import WalkConfig
from walker.planning.footsteps import StepLimits, WalkParameters, stance_footsteps
from walker.planning.online import OnlinePlanner

KNEE = 3  # the knee's index in a leg's six joints (HRP-2's order)


def test_needed_drop_is_the_height_above_the_reach_circle() -> None:
    L, kappa, height, horizontal = 0.6, 0.97, 0.556, 0.2
    span = LegSpan(np.zeros(3), L, np.zeros(3))
    pelvis = np.array([[horizontal, 0.0, height], [0.0, 0.0, height], [0.0, 0.0, 0.59]])
    soles = {"left": np.zeros((3, 4))}
    need = needed_drop_m(pelvis, np.zeros(3), soles, {"left": span}, kappa)
    expected = height - math.sqrt((kappa * L) ** 2 - horizontal**2)
    assert need[0] == pytest.approx(expected, abs=1e-12)
    assert need[1] == 0.0  # within reach
    assert need[2] == pytest.approx(0.59 - kappa * L, abs=1e-12)  # straight down


@given(st.lists(st.floats(-0.05, 0.12), min_size=30, max_size=300))
def test_the_smoothed_drop_covers_the_need_and_is_capped(values: list[float]) -> None:
    limits = StretchLimits()
    need = np.array(values)
    drop = smoothed_drop_m(need, 0.005, limits)
    capped = np.clip(need, 0.0, limits.max_drop_m)
    assert np.all(drop >= capped - 1e-12)
    assert np.all(drop <= limits.max_drop_m + 1e-12)
    if not capped.any():
        assert not drop.any()


def test_the_smoothed_drop_rises_no_faster_than_its_rise_time() -> None:
    limits = StretchLimits()
    need = np.zeros(400)
    need[200] = 0.05  # a spike
    drop = smoothed_drop_m(need, 0.005, limits)
    # Two box filters make a trapezoid: slope at most max / (half the rise time).
    slope = np.abs(np.diff(drop)).max() / 0.005
    assert slope <= 0.05 / (0.5 * limits.smoothing_s) + 1e-9


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


def _executed_knees(multibody: MultibodyZmp, pattern) -> np.ndarray:
    """Both knees from the closed-form IK up to the first touchdown, degrees."""
    motion = multibody.motion(pattern)
    steps = pattern.schedule.steps
    end = pattern.index(steps[0].t_touchdown_s) if steps else len(pattern.t) - 1
    qpos = multibody.joint_qpos
    knees = motion.qpos[: end + 1][:, [qpos[KNEE], qpos[6 + KNEE]]]
    return np.degrees(knees)


def _walk(robot: RobotModel, commands: list[WalkParameters]):
    """The loop's planner and correction (two iterations, every second sample) at the
    home CoM height, regenerated at each touchdown under the next command."""
    multibody = MultibodyZmp(robot, iterations=2, stride=2)
    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    width_m = float(np.ptp([data.site_xpos[robot.sole_site[s]][1] for s in SIDES]))
    left, right = stance_footsteps(width_m=width_m)
    com_xy = data.subtree_com[robot.pelvis_body][:2].copy()
    config = WalkConfig(com_height_m=multibody.com_height_m)
    limits = StepLimits(stance_width_m=width_m)
    walk = OnlinePlanner(config, limits, left, right, com_xy, corrector=multibody.correct_fast)
    t = 0.0
    for command in commands:
        regeneration = walk.regenerate(t, command)
        yield multibody, regeneration.pattern
        t = walk.next_touchdown_s if walk.next_touchdown_s is not None else t + 0.8


# The stretch limit's knee (thigh = shank), less 3 degrees: the drop is made from the
# uncorrected pattern and blended into the last horizon's, so the corrected pattern's
# knee may come out slightly straighter.
LEAST_KNEE_DEG = math.degrees(2.0 * math.acos(StretchLimits().stretch_ratio)) - 3.0


def test_a_fast_step_after_slow_ones_needs_the_drop(robot: RobotModel) -> None:
    """Speeding up from 0.08 m to 0.28 m steps at the home CoM height would straighten
    the support knee below the limit; the drop keeps it bent."""
    slow, fast = WalkParameters(0.08, 0.18, 0.0), WalkParameters(0.28, 0.18, 0.0)
    least_with, least_without = 180.0, 180.0
    for multibody, pattern in _walk(robot, [slow, slow, fast, fast, fast, fast]):
        least_with = min(least_with, _executed_knees(multibody, pattern).min())
        bare = replace(pattern, pelvis_drop_m=None)
        least_without = min(least_without, _executed_knees(multibody, bare).min())
    print(f"least knee: {least_without:.1f} deg without the drop, {least_with:.1f} with")
    assert least_without < LEAST_KNEE_DEG
    assert least_with >= LEAST_KNEE_DEG


_commands = st.builds(
    WalkParameters,
    st.floats(-0.2, 0.3),
    st.floats(0.14, 0.30),
    st.floats(-math.radians(30.0), math.radians(30.0)),
)


# Over random commands the drop's target (23 deg) is met to within a few degrees; the
# property asks for the knee well clear of straight (its stop is at -2 deg).
PROPERTY_LEAST_KNEE_DEG = 15.0


@settings(max_examples=15, deadline=None, derandomize=True)
@given(st.lists(_commands, min_size=4, max_size=7))
def test_over_random_commands_every_executed_sample_keeps_the_knee_bent(
    robot: RobotModel, commands: list[WalkParameters]
) -> None:
    for multibody, pattern in _walk(robot, commands):
        assert _executed_knees(multibody, pattern).min() >= PROPERTY_LEAST_KNEE_DEG


def test_the_loop_lowers_the_pelvis_where_the_pattern_does(robot: RobotModel) -> None:
    """Setting off at full reach (0.3 m long, 0.3 m wide) in closed loop: the measured
    pelvis comes down by most of the planned drop (the IK follows the pattern's pelvis,
    not the flat height)."""
    sim = WalkingSimulation(robot, WalkConfig(), StabilizerGains())
    slow, fast = WalkParameters(0.0, 0.16, 0.0), WalkParameters(0.3, 0.3, 0.0)
    walking_z = sim.multibody.pelvis_height_m
    planned, lowest = 0.0, 0.0
    while sim.time_s < 7.0:
        command = slow if sim.time_s < 1.5 else fast
        record = sim.step(command)
        pattern = sim.planner.pattern
        if pattern.pelvis_drop_m is not None:
            planned = max(planned, float(pattern.pelvis_drop_m[pattern.index(record.t_s)]))
        lowest = max(lowest, walking_z - float(record.p_world_pelvis[2]))
        assert sim.check_end() is None
    assert planned > 0.01
    assert lowest > 0.7 * planned
