"""Joint-torque feedforward for the position servos, from inverse dynamics of the reference.

A position servo of stiffness kp deflects by tau / kp under load: with kp = 2e4 N m/rad
the support leg sags by millimetres, enough for the swing foot to strike the floor early.
Adding tau_ff / kp to the servo target cancels the deflection that the reference motion
itself causes. The torques come from ``mj_inverse`` of the IK reference (contacts
disabled): the free-joint rows are the wrench the ground must supply, shared by the feet
in contact (all to the support foot in single support, in proportion to the planned ZMP
in double support) and mapped to the joints with the sole Jacobians:

.. math::

    \\tau = \\tau_{inv} - \\sum_k J_{k,joints}^T w_k \\, J_{k,base}^{-T} \\tau_{inv,base}.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from walker.control.fast_paths import solve_vector
from walker.model import SIDES, RobotModel


class TorqueFeedforward:
    """Servo-target feedforward tau_ff / kp for the 12 joints.

    Args:
        robot: The robot model.
    """

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.model = copy.deepcopy(robot.model)  # a copy, not a second compile
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.data = mujoco.MjData(self.model)
        act = robot.actuator
        self.kp = self.model.actuator_gainprm[act, 0].copy()
        self.base = np.arange(robot.root_dof, robot.root_dof + 6)
        self.joints = robot.joint_dof
        self._jac = np.zeros((6, self.model.nv))  # rows: translation, rotation

    def torques(
        self, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray, weights: dict[str, float]
    ) -> np.ndarray:
        """Joint torques of the reference motion with the feet carrying the robot.

        Args:
            qpos: Reference configuration, shape (nq,).
            qvel: Reference velocity, shape (nv,).
            qacc: Reference acceleration, shape (nv,).
            weights: Share of the ground wrench per foot (summing to 1).

        Returns:
            Torques in joint order, shape (12,).
        """
        m, d = self.model, self.data
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        d.qacc[:] = qacc
        mujoco.mj_inverseSkip(m, d, mujoco.mjtStage.mjSTAGE_NONE, 1)  # no sensors: unread
        tau = d.qfrc_inverse[self.joints]  # an indexed copy
        base_wrench = d.qfrc_inverse[self.base]
        for side in SIDES:
            w = weights.get(side, 0.0)
            if w <= 0.0:
                continue
            J = self._jac
            mujoco.mj_jacSite(m, d, J[:3], J[3:], self.robot.sole_site[side])
            wrench = solve_vector(J[:, self.base].T, w * base_wrench)
            tau -= J[:, self.joints].T @ wrench
        return tau

    def servo_offset(self, tau: np.ndarray) -> np.ndarray:
        """Target offset that makes a servo of stiffness kp produce ``tau`` at rest."""
        return tau / self.kp
