"""Whole-body IK of the control loop, with mink.

Targets: the pelvis pose (position and yaw, as the book's "pelvis follows the CoM":
the corrected pattern is the pelvis trajectory that makes the multi-body ZMP match the
plan, so tracking the pelvis, not a CoM task, reproduces exactly the motion whose ZMP
was corrected) and both sole poses. The limits are built once here, not on every call
(``limits=None`` would rebuild them at every solve). The IK state is kinematic: it is
warm-started from the previous solution every control period.
"""

from __future__ import annotations

import math
from ctypes import c_int
from dataclasses import dataclass

import daqp
import mink
import mujoco
import numpy as np

from walker.control import fast_paths
from walker.control.fast_paths import mink_native
from walker.control.vec import norm
from walker.model import SIDES, SOLE_SITE, RobotModel


@dataclass(frozen=True)
class IkResult:
    """One IK solve.

    Attributes:
        q_joints: The 12 leg joint references, in ``RobotModel.joint_names`` order.
        com_world: CoM of the IK configuration (the planned multi-body CoM), (3,).
        error_m: Largest position error among the pelvis and sole targets.
        iterations: QP iterations this solve took.
    """

    q_joints: np.ndarray
    com_world: np.ndarray
    error_m: float
    iterations: int = 1


def _se3(
    position: np.ndarray, yaw_rad: float, roll_rad: float = 0.0, pitch_rad: float = 0.0
) -> mink.SE3:
    """Pose from a position and roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), as a new
    SE3 (the loop writes into its targets' arrays in place with :func:`_write_pose`)."""
    wxyz_xyz = np.empty(7)
    _write_pose(wxyz_xyz, position, yaw_rad, roll_rad, pitch_rad)
    return mink.SE3(wxyz_xyz=wxyz_xyz)


RETRY_ERROR_M = 0.005
"""An IK error above this after the warm-started iterations earns more iterations, m."""
MAX_EXTRA_ITERATIONS = 8
"""At most this many more iterations a period."""
DAMPING = 1e-8
"""mink's Levenberg-Marquardt damping on every dof."""
SWING_ORIENTATION_COST = 0.1
"""Orientation cost of a swinging sole's task (the pelvis's and a supporting sole's are 1).

Where a target is out of reach (a swing lifted over a riser puts the ankle pitch at its
75 degree limit before the sole is level), the weighted least squares spreads the
residual over every task: with equal costs it tilts the pelvis and moves the
supporting leg, and the supporting sole's ZMP runs from heel to toe. Softer, the swing
sole's orientation takes the residual itself."""


def _write_pose(
    wxyz_xyz: np.ndarray, position: np.ndarray, yaw_rad: float, roll_rad: float, pitch_rad: float
) -> None:
    """A pose's quaternion (w, x, y, z) and position, written into an SE3's array.

    The quaternion of R = Rz(yaw) Ry(pitch) Rx(roll) is written out directly: mink's
    ``SO3.from_rpy_radians`` composes three exponentials and cost 40 % of a solve.
    """
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    wxyz_xyz[:] = (
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
        position[0],
        position[1],
        position[2],
    )


class LoopIk:
    """mink IK from pelvis and sole targets to joint references.

    Args:
        robot: The robot model (IK runs on its own copy of the model's data).
        iterations: QP iterations per control period (warm-started).
        solver: QP solver name for mink.
        retry_error_m: Above this IK error, more iterations follow.
        max_extra_iterations: At most this many more a period.
        swing_orientation_cost: Orientation cost of a sole that is not supporting
            (:meth:`set_support`); 1 weighs it as the others.
    """

    def __init__(
        self,
        robot: RobotModel,
        iterations: int = 2,
        solver: str = "daqp",
        retry_error_m: float = RETRY_ERROR_M,
        max_extra_iterations: int = MAX_EXTRA_ITERATIONS,
        swing_orientation_cost: float = SWING_ORIENTATION_COST,
    ) -> None:
        self.robot = robot
        self.iterations = iterations
        self.solver = solver
        self.retry_error_m = retry_error_m
        self.max_extra_iterations = max_extra_iterations
        self.swing_orientation_cost = swing_orientation_cost
        self._supporting: dict[str, bool] = {side: True for side in SIDES}
        self.extra_iterations = 0
        """Iterations beyond ``iterations`` so far (the cost of holding the targets)."""
        self.failed_solves = 0
        """QP solves the solver gave up on so far (each kept the configuration as it was)."""
        self.configuration = mink.Configuration(robot.model)
        data = mujoco.MjData(robot.model)
        robot.reset_home(data)
        self.configuration.update(data.qpos.copy())
        self.pelvis_task = mink.FrameTask(
            robot.pelvis_name, "body", position_cost=1.0, orientation_cost=1.0
        )
        self.sole_tasks = {
            side: mink.FrameTask(SOLE_SITE[side], "site", position_cost=1.0, orientation_cost=1.0)
            for side in SIDES
        }
        self.tasks = [self.pelvis_task, *self.sole_tasks.values()]
        for task in self.tasks:
            task.set_target(mink.SE3.identity())
        self.limits = [mink.ConfigurationLimit(robot.model)]
        limit = self.limits[0]
        # The QP that mink.solve_ik builds, with its constant parts made once: the
        # configuration limit's G = [P; -P] and DAQP's lower bounds and senses.
        self._nv = robot.model.nv
        P = limit.projection_matrix if limit.projection_matrix is not None else np.zeros((0, 0))
        self._G = np.vstack([P, -P])
        self._blower = np.full(self._G.shape[0], -1e30)
        self._sense = np.zeros(self._G.shape[0], dtype=c_int)
        self._dq_max = np.empty(self._nv)
        self._dq_min = np.empty(self._nv)
        # The fast path covers what this robot has: hinge limits, no ball joints, and
        # mink's compiled Lie-group operations (walker.control.fast_paths).
        self._direct = solver == "daqp" and fast_paths.mink_direct_qp(limit)
        # Per task: its frame's id, Jacobian function and (persistent) pose rows.
        self._frames = []
        if self._direct:
            for task in self.tasks:
                rows = fast_paths.frame_rows(self.configuration, task.frame_name, task.frame_type)
                self._frames.append((task, *rows))
        self._jac_world = np.empty((6, self._nv))

    def _solve_daqp(self, dt_s: float, damping: float) -> np.ndarray:
        """``mink.solve_ik(config, tasks, dt_s, "daqp", damping, limits=self.limits)``.

        The same QP, term by term as mink assembles it (so the same velocity to the
        last bit), without rebuilding its constant parts and without the qpsolvers
        layer: the task residuals are mink's, the joint limits' G is built once, and
        DAQP is called directly. (mink's ``check_limits`` with ``safety_break=False``
        only logs at debug level, so it is left out.)
        """
        config, nv = self.configuration, self._nv
        jacobians, errors, mu_total = [], [], 0.0
        model, data, jac = config.model, config.data, self._jac_world
        for task, frame_id, jac_function, xpos, xmat in self._frames:
            # FrameTask.compute_qp_residual, its native path step by step.
            frame = mink_native.xmat_xpos_to_wxyz_xyz(xmat, xpos)
            jac_function(model, data, jac[:3], jac[3:], frame_id)
            jac_local = mink_native.se3_rotation_adjoint_from_xmat(xmat) @ jac
            target = task.transform_target_to_world.wxyz_xyz  # type: ignore[union-attr]
            error = mink_native.se3_rminus(target, frame)
            T_tb = mink_native.se3_inverse_multiply(target, frame)
            jacobian = -mink_native.se3_jlog(T_tb) @ jac_local
            weighted_jacobian, weighted_error, mu = fast_paths.weighted(task, error, jacobian)
            jacobians.append(weighted_jacobian)
            errors.append(weighted_error)
            mu_total += mu
        W = np.concatenate(jacobians)  # vstack of 2-D blocks, without its atleast_2d pass
        H = W.T @ W
        c = -(np.concatenate(errors) @ W)
        H.flat[:: nv + 1] += damping + mu_total
        limit, q = self.limits[0], config.q
        mujoco.mj_differentiatePos(limit.model, self._dq_max, 1.0, q, limit.upper)
        mujoco.mj_differentiatePos(limit.model, self._dq_min, 1.0, limit.lower, q)
        h = np.concatenate(
            (limit.gain * self._dq_max[limit.indices], limit.gain * self._dq_min[limit.indices])
        )
        x, _, exitflag, _ = daqp.solve(H, c, self._G, h, self._blower, self._sense)
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return x / dt_s

    def set_support(self, supporting: dict[str, bool]) -> None:
        """Which soles support the robot at the targets solved next: a swinging sole's
        orientation weighs :attr:`swing_orientation_cost`, a supporting one's 1."""
        for side in SIDES:
            if supporting[side] != self._supporting[side]:
                cost = 1.0 if supporting[side] else self.swing_orientation_cost
                self.sole_tasks[side].set_orientation_cost(cost)
                self._supporting[side] = supporting[side]

    def reset(self, qpos: np.ndarray) -> None:
        """Warm start from a full configuration, both soles supporting."""
        self.configuration.update(np.asarray(qpos, dtype=float).copy())
        self.set_support({side: True for side in SIDES})

    def solve(
        self,
        pelvis_world: np.ndarray,
        pelvis_yaw_rad: float,
        soles: dict[str, np.ndarray],
        dt_s: float,
    ) -> IkResult:
        """Joint references that put the pelvis and soles on their targets.

        Args:
            pelvis_world: Pelvis origin, shape (3,).
            pelvis_yaw_rad: Pelvis heading.
            soles: Per side, the sole centre x, y, z and yaw, shape (4,), optionally
                followed by roll and pitch (shape (6,)); the plan keeps soles flat.
            dt_s: The control period (mink's integration step).

        Returns:
            The joint references, the CoM of the IK configuration and the IK error.
        """
        # Each task keeps one target SE3, rewritten in place (FrameTask.set_target
        # would store a copy of a fresh one): mink reads only its wxyz_xyz.
        target = self.pelvis_task.transform_target_to_world
        assert target is not None  # set in __init__
        _write_pose(target.wxyz_xyz, pelvis_world, pelvis_yaw_rad, 0.0, 0.0)
        for side in SIDES:
            pose = soles[side]
            roll, pitch = (pose[4], pose[5]) if len(pose) >= 6 else (0.0, 0.0)
            target = self.sole_tasks[side].transform_target_to_world
            assert target is not None  # set in __init__
            _write_pose(target.wxyz_xyz, pose, pose[3], roll, pitch)
        config = self.configuration
        for _ in range(self.iterations):
            self._iterate(dt_s)
        error = self._error(pelvis_world, soles)
        # Near a stretched leg one warm-started iteration can lose the target; where it
        # is off by more than retry_error_m, iterate again (a few periods a run; at
        # 2-4 mm the HRP-2L's marginal push_swing_side survival turned into a fall).
        extra = 0
        while error > self.retry_error_m and extra < self.max_extra_iterations:
            self._iterate(dt_s)
            error = self._error(pelvis_world, soles)
            extra += 1
        self.extra_iterations += extra
        data = config.data
        return IkResult(
            config.q[self.robot.joint_qpos].copy(),
            data.subtree_com[self.robot.pelvis_body].copy(),
            error,
            self.iterations + extra,
        )

    def _iterate(self, dt_s: float) -> None:
        """One QP step of mink's, integrated into the configuration.

        A QP the solver gives up on (``mink.NoSolutionFound``; seen once, with targets a
        discarded experiment made jump by centimetres) keeps the configuration as it was
        for this iteration and is counted in :attr:`failed_solves`, so that the run goes
        on from the last solution rather than ending in an error.
        """
        config = self.configuration
        try:
            velocity = (
                self._solve_daqp(dt_s, DAMPING)
                if self._direct
                else mink.solve_ik(
                    config, self.tasks, dt_s, self.solver, damping=DAMPING, limits=self.limits
                )
            )
        except mink.NoSolutionFound:
            self.failed_solves += 1
            return
        config.integrate_inplace(velocity, dt_s)

    def _error(self, pelvis_world: np.ndarray, soles: dict[str, np.ndarray]) -> float:
        """Largest position error of the pelvis and the soles, m."""
        data = self.configuration.data
        error = norm(data.xpos[self.robot.pelvis_body] - pelvis_world)
        for side in SIDES:
            site = self.robot.sole_site[side]
            error = max(error, norm(data.site_xpos[site] - soles[side][:3]))
        return error
