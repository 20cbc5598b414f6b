"""Closed-form leg IK against MuJoCo's forward kinematics of the model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from walker.model import SIDES, RobotModel
from walker.robots.leg_ik import leg_ik

pytestmark = pytest.mark.sim

ANGLE_TOLERANCE_RAD = 1e-9
SAMPLES = 200
RANGE_FRACTION = 0.6  # of each joint's half-range about its middle: the knee stays bent


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


def test_leg_ik_recovers_random_joint_angles(robot: RobotModel) -> None:
    m = robot.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(20240601)
    low, high = robot.joint_range[:, 0], robot.joint_range[:, 1]
    middle, half = 0.5 * (low + high), 0.5 * (high - low)
    assert middle[3] - RANGE_FRACTION * half[3] > 0.3  # knee bent by > 17 deg

    q = middle + RANGE_FRACTION * half * rng.uniform(-1.0, 1.0, size=(SAMPLES, 12))
    quat = rng.normal(size=(SAMPLES, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pelvis = rng.uniform(-0.5, 0.5, size=(SAMPLES, 3))
    frames: dict[str, dict[str, list[np.ndarray]]] = {
        s: {"hip": [], "R_pelvis": [], "ankle": [], "R_foot": []} for s in SIDES
    }
    for i in range(SAMPLES):
        d.qpos[:] = m.qpos0
        d.qpos[robot.root_qpos : robot.root_qpos + 3] = pelvis[i]
        d.qpos[robot.root_qpos + 3 : robot.root_qpos + 7] = quat[i]
        d.qpos[robot.joint_qpos] = q[i]
        mujoco.mj_kinematics(m, d)
        R_world_pelvis = d.xmat[robot.pelvis_body].reshape(3, 3).copy()
        p_world_pelvis = d.xpos[robot.pelvis_body].copy()
        for side in SIDES:
            f = frames[side]
            f["hip"].append(p_world_pelvis + R_world_pelvis @ robot.leg[side].hip_in_pelvis_m)
            f["R_pelvis"].append(R_world_pelvis)
            # The foot body's origin is the ankle point, where both ankle axes meet.
            f["ankle"].append(d.xpos[robot.foot_body[side]].copy())
            f["R_foot"].append(d.xmat[robot.foot_body[side]].reshape(3, 3).copy())

    for k, side in enumerate(SIDES):
        a = {key: np.array(value) for key, value in frames[side].items()}
        leg = robot.leg[side]
        angles = leg_ik(a["hip"], a["R_pelvis"], a["ankle"], a["R_foot"], leg.thigh_m, leg.shank_m)
        error = np.abs(angles - q[:, 6 * k : 6 * k + 6])
        assert np.max(error) < ANGLE_TOLERANCE_RAD, f"{side}: {np.max(error):.3g} rad"


def test_stretched_target_gives_the_straight_knee(robot: RobotModel) -> None:
    leg = robot.leg["left"]
    hip = np.array([[0.0, 0.0, 1.0]])
    ankle = np.array([[0.0, 0.0, 0.0]])  # 1 m below: beyond the 0.6 m leg
    eye = np.eye(3)[None]
    angles = leg_ik(hip, eye, ankle, eye, leg.thigh_m, leg.shank_m)
    assert np.all(np.isfinite(angles))
    assert angles[0, 3] == pytest.approx(0.0, abs=ANGLE_TOLERANCE_RAD)
