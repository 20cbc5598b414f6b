"""The multi-body motion of a pattern, its ZMP from MuJoCo inverse dynamics, and the
ZMP correction of the cart-table CoM.

1. The pelvis follows the cart CoM with the constant CoM-in-pelvis offset measured at
   ``home``; the soles follow the pattern; leg IK gives the joints: the closed form
   where the legs have HRP-2's intersecting axes, else the batched numeric IK
   (:class:`walker.robots.leg_ik.NumericLegIk`), warm-started from the last pass.
2. Velocities and accelerations come from central differences of the configurations.
3. ``mj_inverse`` on a copy of the model with contacts disabled gives, at the free
   joint, the whole external wrench the ground must supply. Its force part is in the
   world frame; its torque part is in the pelvis frame about the pelvis origin. Rotated
   to the world and moved to the floor origin, it gives
   :math:`p_x = -\\tau_y / f_z`, :math:`p_y = \\tau_x / f_z`.
4. :func:`walker.planning.pattern.apply_correction` then applies
   :math:`x := x - A^{-1}(p^* - p_d)`; repeat.

On known terrain (:attr:`MultibodyZmp.terrain`) the horizon moves as the loop does: the
soles and the pelvis are lifted and the soles pitched as
:class:`~walker.control.terrain_targets.KnownTerrainTargets` lifts the loop's targets,
the pelvis drop keeps the legs within reach of the lifted soles, and the ZMP is taken
on the horizontal plane the measurement uses, at the height
:math:`z_v = w_L g_L + w_R g_R` of the soles' ground weighted by their planned share of
the load (in single support, the supporting sole's ground):
:math:`p_x = -\\tau_y(z_v) / f_z`, with the torque taken about :math:`(0, 0, z_v)`. The
correction then also takes up what the cart table leaves out there: the ground
reference's vertical acceleration :math:`\\ddot z_g` and the swing's rise over the
treads.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from walker.control.leg_stretch import StretchLimits, needed_drop_m, smoothed_drop_m
from walker.control.terrain_targets import KnownTerrainTargets
from walker.model import SIDES, RobotModel
from walker.planning.pattern import Pattern, StartConstrainedSolver, apply_correction
from walker.planning.support import SupportPhase
from walker.planning.swing import quintic_blend
from walker.robots.leg_ik import NumericLegIk, leg_ik, rot_y, rot_z


@dataclass(frozen=True)
class HorizonMotion:
    """Generalised positions, velocities and accelerations along a horizon.

    Attributes:
        qpos: Shape (N, nq).
        qvel: Shape (N, nv).
        qacc: Shape (N, nv).
        plane_m: Height of the horizontal plane the ZMP is taken on, shape (N,), m;
            ``None``: the floor, z = 0.
    """

    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    plane_m: np.ndarray | None = None


def pelvis_yaw(left_yaw: np.ndarray, right_yaw: np.ndarray) -> np.ndarray:
    """Pelvis heading halfway between the feet (circular mean), shape (N,)."""
    diff = (right_yaw - left_yaw + np.pi) % (2.0 * np.pi) - np.pi
    return left_yaw + 0.5 * diff


def left_share(pattern: Pattern) -> np.ndarray:
    """The left sole's share of the ground wrench at every sample, shape (N,): 1 or 0
    in single support, in double support the planned ZMP's place along the line between
    the feet, clipped to [0, 1] (:func:`walker.control.targets.support_weights` at
    every sample)."""
    s = pattern.sampled
    share = np.where(s.support == SupportPhase.LEFT, 1.0, 0.0)
    double = s.support == SupportPhase.DOUBLE
    axis = s.left_foot[double, :2] - s.right_foot[double, :2]
    along = np.einsum("ij,ij->i", pattern.zmp_planned[double] - s.right_foot[double, :2], axis)
    share[double] = np.clip(along / np.einsum("ij,ij->i", axis, axis), 0.0, 1.0)
    return share


def solved_samples(n: int) -> np.ndarray:
    """The samples of n that the numeric IK solves: the even ones and the last."""
    idx = np.arange(0, n, 2)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def midpoints_filled(values: np.ndarray, n: int) -> np.ndarray:
    """All n samples from those at :func:`solved_samples`, the rest by interpolation.

    An odd sample between even samples :math:`2j` and :math:`2j + 2` is the Catmull-Rom
    midpoint :math:`(-q_{2j-2} + 9 q_{2j} + 9 q_{2j+2} - q_{2j+4}) / 16`, exact for
    cubics, so central differences of the result keep their second order; at the two
    ends, where a neighbour is missing, it is the quadratic's through the three nearest
    (:math:`(3 q_0 + 6 q_2 - q_4) / 8`), exact for quadratics.

    Args:
        values: Values at :func:`solved_samples` of n, shape (len, k).
        n: Number of samples wanted.

    Returns:
        Shape (n, k).
    """
    m = (n + 1) // 2  # even samples
    out = np.empty((n, values.shape[1]))
    even = values[:m]
    out[0::2] = even
    if n % 2 == 0:
        out[n - 1] = values[m]
    mid = 0.5 * (even[:-1] + even[1:])
    if m >= 3:
        mid[0] = (3.0 * even[0] + 6.0 * even[1] - even[2]) / 8.0
        mid[-1] = (3.0 * even[-1] + 6.0 * even[-2] - even[-3]) / 8.0
    if m >= 4:
        mid[1:-1] = (-even[:-3] + 9.0 * even[1:-2] + 9.0 * even[2:-1] - even[3:]) / 16.0
    out[1 : 2 * m - 2 : 2] = mid
    return out


class MultibodyZmp:
    """Evaluates and corrects the multi-body ZMP of patterns for one robot model.

    Args:
        robot: The robot; its home keyframe defines the CoM-in-pelvis offset.
        iterations: Correction iterations per pattern.
        stride: Evaluate the ZMP on every ``stride``-th sample (linear interpolation
            between); 1 evaluates every sample.
    """

    def __init__(self, robot: RobotModel, iterations: int = 3, stride: int = 1) -> None:
        self.robot = robot
        self.iterations = iterations
        self.stride = stride
        # The upper body is held at home: the inverse dynamics runs on the robot's
        # legs-only model (its own model where it has no other joints; the same masses).
        legs = robot.legs
        self.model = copy.deepcopy(legs.model)  # a copy, not a second compile
        m = self.model
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.data = mujoco.MjData(m)
        self.root_qpos, self.root_dof = legs.root_qpos, legs.root_dof
        self.joint_qpos = legs.joint_qpos
        legs.reset_home(self.data)
        pelvis = legs.pelvis_body
        R = self.data.xmat[pelvis].reshape(3, 3)
        self.com_in_pelvis_m = R.T @ (self.data.subtree_com[pelvis] - self.data.xpos[pelvis])
        self.com_height_m = float(self.data.subtree_com[pelvis][2])
        self.pelvis_height_m = float(self.data.xpos[pelvis][2])
        self.timing_ms: dict[str, float] = {"ik": 0.0, "inverse_dynamics": 0.0, "solve": 0.0}
        # Legs without HRP-2's structure: the numeric IK, one solver (and warm start) a leg.
        self.numeric_ik = (
            {side: NumericLegIk(robot.chain[side]) for side in SIDES} if robot.leg is None else None
        )
        self._horizon_start_s: float | None = None
        self.stretch = StretchLimits()
        # The last horizon's pelvis drop, for continuity at the next regeneration.
        self._last_drop: tuple[float, np.ndarray] | None = None
        self.terrain: KnownTerrainTargets | None = None
        """Known terrain: the horizon's soles and pelvis are lifted onto it as the loop
        lifts its targets, and the ZMP is taken on the plane of the soles' ground."""
        self._home_joints = {
            side: robot.home_qpos[robot.joint_qpos[6 * k : 6 * k + 6]]
            for k, side in enumerate(SIDES)
        }

    def reset(self) -> None:
        """Forget the numeric IK's warm starts: a new episode plans as the first did
        (the same seed, the same result)."""
        self._horizon_start_s = None
        self._last_drop = None
        if self.numeric_ik is not None:
            for ik in self.numeric_ik.values():
                ik.reset()

    def set_com_height(self, com_height_m: float) -> None:
        """Walk with the CoM at ``com_height_m``: the pelvis moves by the difference from
        ``home`` (the CoM-in-pelvis offset is kept)."""
        self.pelvis_height_m += com_height_m - self.com_height_m
        self.com_height_m = com_height_m

    def pelvis_trajectory(self, pattern: Pattern) -> tuple[np.ndarray, np.ndarray]:
        """Pelvis positions (N, 3) and yaws (N,) that put the CoM on the pattern."""
        s = pattern.sampled
        yaw = pelvis_yaw(s.left_foot[:, 3], s.right_foot[:, 3])
        R = rot_z(yaw)
        pos = np.empty((len(yaw), 3))
        pos[:, :2] = pattern.com
        pos[:, 2] = self.com_height_m
        pos -= R @ self.com_in_pelvis_m
        pos[:, 2] = self.pelvis_height_m
        if pattern.pelvis_drop_m is not None:
            pos[:, 2] -= pattern.pelvis_drop_m
        return pos, yaw

    def pelvis_drop(self, pattern: Pattern) -> np.ndarray | None:
        """The pelvis drop that keeps both legs within reach over the horizon
        (:mod:`walker.control.leg_stretch`), continuous with the last horizon's at this
        one's start; ``None`` when no sample needs one."""
        pos, yaw = self.pelvis_trajectory(replace(pattern, pelvis_drop_m=None))
        s = pattern.sampled
        soles = {"left": s.left_foot, "right": s.right_foot}
        if self.terrain is not None:
            # On known terrain the legs reach from the lifted pelvis to the lifted soles.
            lifted = self.terrain.horizon(pattern)
            pos[:, 2] += lifted.pelvis_lift_m
            soles = {side: lifted.soles[side] for side in SIDES}
        need = needed_drop_m(pos, yaw, soles, self.robot.leg_span, self.stretch.stretch_ratio)
        dt, t0 = pattern.dt_s, float(pattern.t[0])
        drop = smoothed_drop_m(need, dt, self.stretch)
        before = 0.0
        if self._last_drop is not None:
            last_t0, last = self._last_drop
            k = int(round((t0 - last_t0) / dt))
            before = float(last[k]) if 0 <= k < len(last) else 0.0
        if before != drop[0]:
            # Blend from the executing horizon's drop over the rise time.
            n = min(len(drop), max(2, int(round(self.stretch.smoothing_s / dt))))
            fade = 1.0 - quintic_blend(np.arange(n) / (n - 1))
            drop[:n] = np.maximum(drop[:n] + (before - drop[0]) * fade, 0.0)
        self._last_drop = (t0, drop)
        return drop if drop.any() else None

    def motion(self, pattern: Pattern) -> HorizonMotion:
        """Configurations of the pattern by leg IK, with central differences.

        One sample before the horizon is built from the executing pattern's CoM
        (``com_before``) with the feet of sample 0, which are at rest at a regeneration
        instant (touchdown), so that sample 0 gets a central difference too.
        """
        robot, m = self.robot, self.model
        n, dt = len(pattern.t), pattern.dt_s
        pos, yaw = self.pelvis_trajectory(pattern)
        before = pos[0].copy()
        before[:2] += pattern.com_before - pattern.com[0]
        pos = np.concatenate([before[None], pos])
        yaw = np.concatenate([yaw[:1], yaw])
        feet: dict[str, np.ndarray] = {
            "left": pattern.sampled.left_foot, "right": pattern.sampled.right_foot
        }  # fmt: skip
        pitch: dict[str, np.ndarray] | None = None
        plane_m = None
        if self.terrain is not None:
            lifted = self.terrain.horizon(pattern)
            pos[1:, 2] += lifted.pelvis_lift_m
            pos[0, 2] = pos[1, 2]
            feet = {side: lifted.soles[side] for side in SIDES}
            pitch = {side: lifted.pitch_rad[side] for side in SIDES}
            share = left_share(pattern)
            plane_m = share * lifted.ground_m["left"] + (1.0 - share) * lifted.ground_m["right"]
        R_pelvis = rot_z(yaw)
        qpos = np.zeros((n + 1, m.nq))
        root, dof = self.root_qpos, self.root_dof
        qpos[:, root : root + 3] = pos
        qpos[:, root + 3] = np.cos(0.5 * yaw)
        qpos[:, root + 6] = np.sin(0.5 * yaw)
        if self.numeric_ik is not None:
            # Warm starts at the same times: a new horizon starts later than the last.
            t0 = float(pattern.t[0])
            if self._horizon_start_s is not None:
                shift = int(round((t0 - self._horizon_start_s) / dt))
                for ik in self.numeric_ik.values():
                    ik.advance(shift // 2)  # it solves every second sample
            self._horizon_start_s = t0
        for k, side in enumerate(SIDES):
            sole = np.concatenate([feet[side][:1], feet[side]])
            R_sole = rot_z(sole[:, 3])
            if pitch is not None:
                R_sole = R_sole @ rot_y(np.concatenate([pitch[side][:1], pitch[side]]))
            if self.numeric_ik is not None:
                # Solved on every second sample, the others interpolated (fourth order).
                ik = self.numeric_ik[side]
                start = self._home_joints[side] if ik.warm_start is None else None
                at = solved_samples(n + 1)
                solved = ik.solve(pos[at], R_pelvis[at], sole[at, :3], R_sole[at], start)
                angles = midpoints_filled(solved, n + 1)
            else:
                assert robot.leg is not None  # no numeric IK: the closed form applies
                leg = robot.leg[side]
                hip = pos + R_pelvis @ leg.hip_in_pelvis_m
                ankle = sole[:, :3].copy()
                upright = pitch is None and not leg.ankle_in_sole_m[:2].any()
                if upright:
                    ankle[:, 2] += leg.ankle_to_sole_m
                else:
                    ankle += R_sole @ leg.ankle_in_sole_m
                angles = leg_ik(hip, R_pelvis, ankle, R_sole, leg.thigh_m, leg.shank_m)
            qpos[:, self.joint_qpos[6 * k : 6 * k + 6]] = angles
        # Generalised coordinates minus the quaternion, plus the yaw: the pelvis only
        # yaws, so d(yaw)/dt is its angular velocity in both world and pelvis frames
        # (what mj_differentiatePos gives for this motion; checked in the tests).
        coords = np.delete(qpos, np.s_[root + 3 : root + 7], axis=1)
        coords = np.insert(coords, dof + 3, np.zeros((2, n + 1)), axis=1)
        coords = np.insert(coords, dof + 5, np.unwrap(yaw), axis=1)
        padded = np.concatenate([coords, 2 * coords[-1:] - coords[-2:-1]])
        qvel = (padded[2:] - padded[:-2]) / (2.0 * dt)
        qacc = (padded[2:] - 2.0 * padded[1:-1] + padded[:-2]) / (dt * dt)
        return HorizonMotion(qpos[1:], qvel, qacc, plane_m)

    def zmp(self, motion: HorizonMotion, still_from: int | None = None) -> np.ndarray:
        """Multi-body ZMP at every sample from ``mj_inverse``, shape (N, 2)."""
        m, d = self.model, self.data
        n = motion.qpos.shape[0]
        idx = np.arange(0, n, self.stride)
        if still_from is not None and self.stride > 1 and still_from < n:
            # The final double-support hold: feet still, CoM settling; a coarse grid
            # follows its slow multi-body ZMP as well as the fine one.
            coarse = 4 * self.stride
            idx = np.concatenate([idx[idx < still_from], np.arange(still_from, n, coarse)])
        if idx[-1] != n - 1:
            idx = np.append(idx, n - 1)
        wrench = np.empty((len(idx), 6))
        a = self.root_dof
        qpos, qvel, qacc = motion.qpos[idx], motion.qvel[idx], motion.qacc[idx]
        d_qpos, d_qvel, d_qacc, d_qfrc = d.qpos, d.qvel, d.qacc, d.qfrc_inverse
        inverse, no_stage = mujoco.mj_inverseSkip, mujoco.mjtStage.mjSTAGE_NONE
        for j in range(len(idx)):
            d_qpos[:] = qpos[j]
            d_qvel[:] = qvel[j]
            d_qacc[:] = qacc[j]
            inverse(m, d, no_stage, 1)  # skip the sensors
            wrench[j] = d_qfrc[a : a + 6]
        quat = qpos[:, self.root_qpos + 3 : self.root_qpos + 7]
        pos = motion.qpos[idx, self.root_qpos : self.root_qpos + 3]
        force = wrench[:, :3]
        yaw = 2.0 * np.arctan2(quat[:, 3], quat[:, 0])
        torque = np.einsum("nij,nj->ni", rot_z(yaw), wrench[:, 3:])
        if motion.plane_m is not None:
            pos = pos.copy()
            pos[:, 2] -= motion.plane_m[idx]
        torque_floor = torque + np.cross(pos, force)
        zmp = np.stack(
            [-torque_floor[:, 1] / force[:, 2], torque_floor[:, 0] / force[:, 2]], axis=1
        )
        if len(idx) == n:
            return zmp
        t = np.arange(n)
        return np.stack([np.interp(t, idx, zmp[:, 0]), np.interp(t, idx, zmp[:, 1])], axis=1)

    def evaluate(self, pattern: Pattern) -> np.ndarray:
        """Multi-body ZMP p* of a pattern, shape (N, 2), timing IK and inverse dynamics."""
        t0 = time.perf_counter()
        motion = self.motion(pattern)
        t1 = time.perf_counter()
        hold = pattern.schedule.phases[-1]
        still_from = pattern.index(hold.t_start_s) if hold.kind == "double" else None
        zmp = self.zmp(motion, still_from)
        t2 = time.perf_counter()
        self.timing_ms["ik"] += 1e3 * (t1 - t0)
        self.timing_ms["inverse_dynamics"] += 1e3 * (t2 - t1)
        return zmp

    def correct(
        self, pattern: Pattern, solver: StartConstrainedSolver, report_final: bool = True
    ) -> Pattern:
        """Iterate the multi-body correction; record the ZMP error of each iteration.

        Args:
            pattern: The uncorrected cart-table pattern.
            solver: Its factored solver.
            report_final: Evaluate the ZMP once more after the last correction, so the
                record ends with the corrected error (costs one more evaluation).

        Returns:
            The corrected pattern with ``correction`` filled: iteration 0 is the
            uncorrected error.
        """
        records: list[dict] = []
        drop = self.pelvis_drop(pattern)
        if drop is not None:
            pattern = replace(pattern, pelvis_drop_m=drop)
        for iteration in range(self.iterations + 1):
            if iteration == self.iterations and not report_final:
                break
            zmp = self.evaluate(pattern)
            error_mm = 1e3 * np.linalg.norm(zmp - pattern.zmp_planned, axis=1)
            records.append(
                {
                    "iteration": iteration,
                    "zmp_error_rms_mm": float(np.sqrt(np.mean(error_mm**2))),
                    "zmp_error_max_mm": float(np.max(error_mm)),
                }
            )
            if iteration == self.iterations:
                break
            t0 = time.perf_counter()
            pattern = apply_correction(pattern, solver, zmp)
            self.timing_ms["solve"] += 1e3 * (time.perf_counter() - t0)
        return replace(pattern, correction=tuple(records))

    def correct_fast(self, pattern: Pattern, solver: StartConstrainedSolver) -> Pattern:
        """Corrector for the control loop: no final evaluation (nothing reads it)."""
        return self.correct(pattern, solver, report_final=False)

    def __call__(self, pattern: Pattern, solver: StartConstrainedSolver) -> Pattern:
        """Corrector hook for :class:`walker.planning.online.OnlinePlanner`."""
        return self.correct(pattern, solver)
