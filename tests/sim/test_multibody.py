"""Multi-body motion, RealZMP from inverse dynamics, and the ZMP correction."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from walker.control.multibody import HorizonMotion, MultibodyZmp
from walker.control.terrain_targets import KnownTerrainTargets
from walker.model import RobotModel
from walker.planning.config import WalkConfig
from walker.planning.footsteps import StepLimits, WalkParameters, stance_footsteps
from walker.planning.online import OnlinePlanner
from walker.terrain import Stairs, Terrain

pytestmark = pytest.mark.sim

VELOCITY_TOLERANCE = 1e-9  # m/s and rad/s
ACCELERATION_TOLERANCE = 1e-8  # m/s^2 and rad/s^2 (round-off / dt^2)
STATIC_ZMP_TOLERANCE_M = 1e-9
CORRECTED_RMS_MAX_MM = 2.0


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def multibody(robot: RobotModel) -> MultibodyZmp:
    return MultibodyZmp(robot, iterations=3, stride=1)


def home_stance(robot: RobotModel) -> tuple[np.ndarray, float]:
    d = mujoco.MjData(robot.model)
    robot.reset_home(d)
    sole_y = [d.site_xpos[robot.sole_site[s]][1] for s in ("left", "right")]
    return d.subtree_com[robot.pelvis_body][:2].copy(), float(np.ptp(sole_y))


def planner(
    robot: RobotModel, multibody: MultibodyZmp, corrector=None, max_steps: int | None = None
) -> OnlinePlanner:
    """forward.toml's walk timing, on the model's home CoM height."""
    com_xy, width_m = home_stance(robot)
    config = WalkConfig(
        com_height_m=multibody.com_height_m,
        single_support_s=0.7,
        double_support_s=0.1,
        initial_double_support_s=1.0,
        step_height_m=0.05,
    )
    left, right = stance_footsteps(width_m=width_m)
    limits = StepLimits(stance_width_m=width_m)
    return OnlinePlanner(config, limits, left, right, com_xy, "left", max_steps, corrector)


def test_motion_velocities_match_mj_differentiate_pos(
    robot: RobotModel, multibody: MultibodyZmp
) -> None:
    """A turning walk (the pelvis yaws by 60 deg): the vectorised central differences
    equal MuJoCo's, quaternion included."""
    plan = planner(robot, multibody)
    plan.regenerate(0.0, WalkParameters(0.1, 0.18, math.radians(20.0)))
    pattern = plan.pattern
    motion = multibody.motion(pattern)
    m, dt = multibody.model, pattern.dt_s
    assert np.ptp(pattern.sampled.left_foot[:, 3]) > math.radians(50.0)
    velocity = np.zeros(m.nv)
    forward = np.zeros(m.nv)
    backward = np.zeros(m.nv)
    worst_velocity = worst_acceleration = 0.0
    for i in range(1, len(pattern.t) - 1):
        mujoco.mj_differentiatePos(m, velocity, 2.0 * dt, motion.qpos[i - 1], motion.qpos[i + 1])
        worst_velocity = max(worst_velocity, float(np.max(np.abs(velocity - motion.qvel[i]))))
        mujoco.mj_differentiatePos(m, forward, dt, motion.qpos[i], motion.qpos[i + 1])
        mujoco.mj_differentiatePos(m, backward, dt, motion.qpos[i - 1], motion.qpos[i])
        acceleration = (forward - backward) / dt
        worst_acceleration = max(
            worst_acceleration, float(np.max(np.abs(acceleration - motion.qacc[i])))
        )
    assert worst_velocity < VELOCITY_TOLERANCE
    assert worst_acceleration < ACCELERATION_TOLERANCE
    assert np.max(np.abs(motion.qvel)) > 0.1  # it does move


def test_static_real_zmp_is_the_com_ground_projection(
    robot: RobotModel, multibody: MultibodyZmp
) -> None:
    """At rest the ground carries the weight only: p = CoM projection, whatever the pose
    (yawed pelvis, bent and spread legs: the torque frame and the moment arm matter)."""
    m = multibody.model
    d = mujoco.MjData(m)
    robot.reset_home(d)
    rng = np.random.default_rng(5)
    qpos = []
    expected = []
    for yaw in (0.0, 0.7, -2.0):
        q = d.qpos.copy()
        q[robot.root_qpos : robot.root_qpos + 3] += [0.3, -0.2, 0.0]
        q[robot.root_qpos + 3 : robot.root_qpos + 7] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        q[robot.joint_qpos] += rng.uniform(-0.2, 0.2, size=12)
        scratch = mujoco.MjData(m)
        scratch.qpos[:] = q
        mujoco.mj_kinematics(m, scratch)
        mujoco.mj_comPos(m, scratch)
        qpos.append(q)
        expected.append(scratch.subtree_com[robot.pelvis_body][:2].copy())
    zeros = np.zeros((len(qpos), m.nv))
    zmp = multibody.zmp(HorizonMotion(np.array(qpos), zeros, zeros))
    assert np.max(np.abs(zmp - np.array(expected))) < STATIC_ZMP_TOLERANCE_M


def test_correction_of_the_first_three_step_regeneration(
    robot: RobotModel, multibody: MultibodyZmp
) -> None:
    """scenarios/forward.toml's walk (sx 0.2 m, sy 0.16 m, ten steps): the first full
    three-step horizon converges by at least 10x, to at most 2 mm RMS."""
    plan = planner(robot, multibody, corrector=multibody, max_steps=10)
    regeneration = plan.regenerate(0.0, WalkParameters(0.2, 0.16))
    pattern = regeneration.pattern
    assert len(pattern.schedule.steps) == 3
    records = pattern.correction
    assert [r["iteration"] for r in records] == [0, 1, 2, 3]
    rms_mm = [r["zmp_error_rms_mm"] for r in records]
    message = "ZMP error RMS per iteration: " + " -> ".join(f"{v:.3f}" for v in rms_mm) + " mm"
    print(message)
    assert rms_mm[-1] <= rms_mm[0] / 10.0, message
    assert rms_mm[-1] <= CORRECTED_RMS_MAX_MM, message
    # The correction keeps the start (x_0, x_1) continuous with the executing pattern,
    # which stands at rest at the home CoM.
    com_home = home_stance(robot)[0]
    assert pattern.com[0] == pytest.approx(com_home, abs=1e-12)
    assert pattern.com[1] == pytest.approx(com_home, abs=1e-12)


STAIRS = Terrain((Stairs(0.375, 0.12, 0.25, 4, known=True),))


def test_on_known_stairs_the_correction_converges_on_the_lifted_motion(robot: RobotModel) -> None:
    """The first regeneration climbs two 0.12 m treads (steps to x = 0.2, 0.5, 0.75).
    Corrected on the horizon lifted onto the stairs, its multi-body ZMP (on the soles'
    plane) meets the plan to 2 mm RMS; the flat plan's correction, moved the same way,
    misses it by more than 20 mm RMS: the lifted swings, the rising CoM and the legs'
    reach are what it leaves out."""
    patterns = {}
    for name, terrain in (("flat", None), ("lifted", STAIRS)):
        mb = MultibodyZmp(robot, iterations=3, stride=1)
        if terrain is not None:
            mb.terrain = KnownTerrainTargets(terrain, 0.03, robot.sole_size_m[0])
        plan = planner(robot, mb, corrector=mb, max_steps=10)
        plan.terrain = STAIRS
        patterns[name] = plan.regenerate(0.0, WalkParameters(0.25, 0.16)).pattern
    lifted = patterns["lifted"]
    assert [float(s.step.xy[0]) for s in lifted.schedule.steps] == pytest.approx([0.2, 0.5, 0.75])
    rms_mm = [r["zmp_error_rms_mm"] for r in lifted.correction]
    assert rms_mm[0] > 10.0 and rms_mm[-1] <= CORRECTED_RMS_MAX_MM, rms_mm
    judge = MultibodyZmp(robot, iterations=0, stride=1)
    judge.terrain = KnownTerrainTargets(STAIRS, 0.03, robot.sole_size_m[0])

    def rms_on_stairs_mm(pattern) -> float:
        error = judge.zmp(judge.motion(pattern)) - pattern.zmp_planned
        return float(1e3 * np.sqrt(np.mean(np.sum(error**2, axis=1))))

    assert rms_on_stairs_mm(lifted) <= CORRECTED_RMS_MAX_MM
    assert rms_on_stairs_mm(patterns["flat"]) > 20.0
    # The legs reach down from the lifted pelvis: the drop is deeper than the flat plan's.
    assert lifted.pelvis_drop_m is not None
    assert patterns["flat"].pelvis_drop_m is None or (
        lifted.pelvis_drop_m.max() > patterns["flat"].pelvis_drop_m.max() + 0.01
    )


def test_the_load_share_is_the_loops_support_weights(robot: RobotModel) -> None:
    from walker.control.multibody import left_share
    from walker.control.targets import support_weights

    mb = MultibodyZmp(robot, iterations=1, stride=2)
    pattern = (
        planner(robot, mb, corrector=mb, max_steps=10)
        .regenerate(0.0, WalkParameters(0.2, 0.16))
        .pattern
    )
    share = left_share(pattern)
    expected = [support_weights(pattern, k)["left"] for k in range(len(pattern.t))]
    np.testing.assert_allclose(share, expected, atol=1e-12)
    assert {0.0, 1.0} <= set(share) and ((share > 0.0) & (share < 1.0)).any()
