"""The closed loop: pattern generation, mink IK and stabilizer over MuJoCo physics.

Every control period (``control_dt_s``, a whole multiple of the physics step):

1. measure: CoM and CoM velocity (``subtreecom``/``subtreelinvel`` sensors), ZMP from
   the ``contact`` sensors and from the ankle F/T sensors;
2. at every step cycle (touchdown), regenerate three future steps from the newest
   command, with the capture-point step adjustment from the measured DCM;
3. stabilize: DCM feedback into the ZMP command and ankle damping control;
4. mink IK turns the pelvis and sole targets into joint references;
5. ``mj_step(model, data, nstep=k)`` advances the physics under the position servos.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from walker.errors import ConfigError
from walker.control.feedforward import TorqueFeedforward
from walker.control.ik import LoopIk
from walker.control.measurement import ZmpMeasurement, ZmpSensors
from walker.metrics import support_polygon
from walker.model import COM_SENSOR, COM_VEL_SENSOR, JOINT_NAMES, SIDES, RobotModel
from walker.control.multibody import MultibodyZmp, pelvis_yaw
from walker.planning.config import WalkConfig
from walker.planning.footsteps import Side, StepLimits, WalkParameters, stance_footsteps
from walker.planning.online import OnlinePlanner, Regeneration
from walker.planning.schedule import SUPPORT_NAMES
from walker.control.stabilizer import Stabilizer, StabilizerGains

ANKLE_PITCH, ANKLE_ROLL = 4, 5  # within one leg's six joints (HRP-2 order)
SETTLE_S = 0.3
# Bounds of the swing-sole correction: x, y, z (m), roll, pitch (rad).
SWING_CORRECTION_MAX = np.array([0.01, 0.01, 0.005, 0.02, 0.02])


@dataclass(frozen=True)
class LoopSettings:
    """Periods and options of the control loop.

    Attributes:
        control_dt_s: Control period (HRP-2: 5 ms); a whole multiple of the physics step.
        ik_iterations: mink iterations per control period (warm-started).
        correction_iterations: Multi-body correction iterations per regeneration.
        correction_stride: Evaluate the multi-body ZMP every this many samples.
        fall_height_m: Pelvis height below which the robot has fallen.
        fall_tilt_rad: Pelvis tilt beyond which the robot has fallen.
        torque_feedforward: Add inverse-dynamics torques / kp to the servo targets.
        swing_correction_s: Time constant of the swing-sole height correction (closed
            loop only; 0 disables it).
        reference_lead_samples: The servos are sent the pattern this many samples ahead
            of now (1 = the end of this control period); more compensates the lag of
            the whole-body response behind the servo targets.
    """

    control_dt_s: float = 0.005
    ik_iterations: int = 1
    correction_iterations: int = 2
    correction_stride: int = 2
    fall_height_m: float = 0.45
    fall_tilt_rad: float = math.radians(40.0)
    torque_feedforward: bool = True
    swing_correction_s: float = 0.03
    reference_lead_samples: int = 4


@dataclass(frozen=True)
class ControlRecord:
    """One control period: the ``/walker/state`` record and what went to the servos."""

    state: dict[str, Any]
    q: np.ndarray
    q_ref: np.ndarray
    tau: np.ndarray
    regeneration: Regeneration | None


class WalkingSimulation:
    """The walking robot in MuJoCo, one control period per :meth:`step`.

    Args:
        robot: The compiled robot model.
        walk: Walk timing; its ``com_height_m`` should be the model's home CoM height.
        gains: Stabilizer gains (``enabled=False`` replays the pattern open loop).
        loop: Control-loop settings.
        first_swing: The foot that swings first after standing.
        max_steps: Stop after this many steps.

    Raises:
        ConfigError: The control period is not a whole multiple of the physics step.
    """

    def __init__(
        self,
        robot: RobotModel,
        walk: WalkConfig,
        gains: StabilizerGains,
        loop: LoopSettings | None = None,
        first_swing: Side = "left",
        max_steps: int | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        self.loop = loop or LoopSettings()
        sim_dt = float(self.model.opt.timestep)
        ratio = self.loop.control_dt_s / sim_dt
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ConfigError(
                f"control_dt_s = {self.loop.control_dt_s} s must be a whole multiple of the "
                f"physics timestep {sim_dt} s"
            )
        if abs(walk.dt_s - self.loop.control_dt_s) > 1e-12:
            raise ConfigError("the pattern is sampled at the control period: set walk.dt_s to it")
        self.substeps = int(round(ratio))
        self.walk = walk
        self.gains = gains
        self.first_swing: Side = first_swing
        self.max_steps = max_steps
        self.limits = StepLimits()
        self.sensors = ZmpSensors(robot)
        self.multibody = MultibodyZmp(
            robot, iterations=self.loop.correction_iterations, stride=self.loop.correction_stride
        )
        self.multibody.set_com_height(walk.com_height_m)
        self.ik = LoopIk(robot, iterations=self.loop.ik_iterations)
        self.stabilizer = Stabilizer(gains, walk.omega)
        self.feedforward = TorqueFeedforward(robot) if self.loop.torque_feedforward else None
        self.weight_n = robot.total_mass_kg * float(-self.model.opt.gravity[2])
        self.joint_residual = np.zeros(len(JOINT_NAMES))
        # Position actuators damp the joint velocity, not its error: leading the target
        # by (kv / kp) * dq_ref turns kp (q_ref - q) - kv dq into a true PD on the error.
        act = robot.actuator
        # A first-order command filter (actuator timeconst) lags a ramp by its time
        # constant: lead by that too.
        self.velocity_lead_s = 0.75 * (
            -self.model.actuator_biasprm[act, 2] / self.model.actuator_gainprm[act, 0]
            + self.model.actuator_dynprm[act, 0]
        )
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Back to the ``home`` keyframe, standing, with a fresh planner."""
        self.robot.reset_home(self.data)
        # Let the contacts settle (the keyframe has the soles exactly at the floor,
        # unloaded) before the clock starts, so the first samples measure a loaded stance.
        mujoco.mj_step(self.model, self.data, nstep=int(round(SETTLE_S / self.model.opt.timestep)))
        self.data.time = 0.0
        for w in self.data.warning:
            w.number = 0
        self.ik.reset(self.data.qpos)
        self.stabilizer.reset()
        left, right = stance_footsteps(
            x_m=0.0, y_m=0.0, width_m=float(np.ptp(self._sole_positions()[:, 1]))
        )
        self.limits = StepLimits(stance_width_m=abs(left.y_m - right.y_m))
        com_xy = self.data.subtree_com[self.robot.pelvis_body][:2].copy()
        corrector = self.multibody.correct_fast
        self.planner = OnlinePlanner(
            self.walk,
            self.limits,
            left,
            right,
            com_xy,
            self.first_swing,
            self.max_steps,
            corrector=corrector,
        )
        self.fell = False
        self.fall_reason = ""
        self._com_ref_now: np.ndarray | None = None
        self._qpos_hist: list[np.ndarray] = []
        self._com_ref_vel = np.zeros(3)
        self._swing_correction: dict[str, np.ndarray] = {side: np.zeros(5) for side in SIDES}
        self._last_dcm_error = np.zeros(2)
        self.last_measurement: ZmpMeasurement | None = None
        self.ik_error_max_m = 0.0

    def _sole_positions(self) -> np.ndarray:
        return np.array([self.data.site_xpos[self.robot.sole_site[s]] for s in SIDES])

    @property
    def time_s(self) -> float:
        """Simulated time."""
        return float(self.data.time)

    # ------------------------------------------------------------------ loop
    def _reference(self, k: int) -> tuple[np.ndarray, float, dict[str, np.ndarray]]:
        pattern = self.planner.pattern
        s = pattern.sampled
        k = min(k, len(pattern.t) - 1)
        yaw = float(pelvis_yaw(s.left_foot[k : k + 1, 3], s.right_foot[k : k + 1, 3])[0])
        c, si = math.cos(yaw), math.sin(yaw)
        offset = self.multibody.com_in_pelvis_m
        pelvis = np.array(
            [
                pattern.com[k, 0] - (c * offset[0] - si * offset[1]),
                pattern.com[k, 1] - (si * offset[0] + c * offset[1]),
                self.multibody.pelvis_height_m,
            ]
        )
        return pelvis, yaw, {"left": s.left_foot[k], "right": s.right_foot[k]}

    def step(self, command: WalkParameters | None) -> ControlRecord:
        """Advance one control period under ``command``.

        Args:
            command: The joystick command now (``None`` or a stop command: stand).

        Returns:
            The record of this period (measured against planned, at the period's start).
        """
        d, robot, dt = self.data, self.robot, self.loop.control_dt_s
        t = self.time_s
        meas = self.sensors.measure(d)
        self.last_measurement = meas
        com = robot.sensor_data(d, COM_SENSOR)
        com_vel = robot.sensor_data(d, COM_VEL_SENSOR)

        regeneration = None
        if self.planner.due(t, command):
            offset = None
            if self.planner.walking and self.gains.enabled and self.gains.step_adjustment:
                time_to_td = self.walk.double_support_s
                offset = self.stabilizer.step_offset(self._last_dcm_error, time_to_td)
            regeneration = self.planner.regenerate(t, command, offset)

        pattern = self.planner.pattern
        k = pattern.index(t)
        _, _, soles = self._reference(k)
        support = SUPPORT_NAMES[int(pattern.sampled.support[k])]
        planned_contact = {
            "left": support in ("double", "left"),
            "right": support in ("double", "right"),
        }
        feet_planned: dict[str, dict[str, Any]] = {
            side: {"pos": soles[side][:3], "yaw": float(soles[side][3])} for side in SIDES
        }
        # Only the stabilizer clamps its ZMP command to the planned support polygon.
        polygon = (
            support_polygon(feet_planned, planned_contact, robot.sole_size_m)
            if self.gains.enabled
            else np.zeros((0, 2))
        )
        com_ref = self._com_ref_now if self._com_ref_now is not None else com
        dcm_error = self.stabilizer.dcm_error(com, com_vel, com_ref, self._com_ref_vel)
        self._last_dcm_error = dcm_error
        zmp_command = pattern.zmp_planned[k].copy()
        out = None
        weights_next = self._support_weights(pattern, k + self.loop.reference_lead_samples)
        if self.gains.enabled:
            feet_in: dict[str, tuple[bool, float, np.ndarray, float]] = {
                side: (
                    meas.feet[side].in_contact,
                    meas.feet[side].normal_force_n,
                    meas.feet[side].cop_world,
                    float(soles[side][3]),
                )
                for side in SIDES
            }
            weights = self._support_weights(pattern, k)
            desired: dict[str, float] = {side: weights[side] * self.weight_n for side in SIDES}
            out = self.stabilizer.update(
                dt,
                pattern.zmp_planned[k],
                dcm_error,
                polygon,
                feet_in,
                meas.zmp_contact,
                desired,
            )
            zmp_command = out.zmp_command

        pelvis_next, yaw_next, soles_next = self._reference(k + self.loop.reference_lead_samples)
        if out is not None:
            self._update_swing_correction(dt, support, soles, meas, dcm_error)
            planned_soles, soles_next = soles_next, {}
            for side, pose in planned_soles.items():
                corr = self._swing_correction[side]
                soles_next[side] = np.array(
                    [
                        pose[0] + corr[0],
                        pose[1] + corr[1],
                        pose[2] + corr[2] + out.height_offsets[side],
                        pose[3],
                        corr[3],
                        corr[4],
                    ]
                )
        ik = self.ik.solve(pelvis_next, yaw_next, soles_next, dt)
        self.ik_error_max_m = max(self.ik_error_max_m, ik.error_m)
        if self._com_ref_now is None:
            com_ref = ik.com_world
        self._com_ref_vel = (ik.com_world - com_ref) / dt
        self._com_ref_now = ik.com_world

        qpos_ref = self.ik.configuration.q.copy()
        hist = self._qpos_hist
        hist.append(qpos_ref)
        if len(hist) > 3:
            hist.pop(0)
        qvel_ref = np.zeros(self.model.nv)
        qacc_ref = np.zeros(self.model.nv)
        if len(hist) >= 2:
            mujoco.mj_differentiatePos(self.model, qvel_ref, dt, hist[-2], hist[-1])
        if len(hist) == 3:
            v_prev = np.zeros(self.model.nv)
            mujoco.mj_differentiatePos(self.model, v_prev, dt, hist[-3], hist[-2])
            qacc_ref = (qvel_ref - v_prev) / dt
        q_ref = ik.q_joints + self.joint_residual
        if out is not None:
            for j, side in enumerate(SIDES):
                q_ref[6 * j + ANKLE_PITCH] += out.ankle_offsets[side][0]
                q_ref[6 * j + ANKLE_ROLL] += out.ankle_offsets[side][1]
        servo_target = q_ref + self.velocity_lead_s * qvel_ref[robot.joint_dof]
        if self.feedforward is not None:
            tau_ff = self.feedforward.torques(qpos_ref, qvel_ref, qacc_ref, weights_next)
            servo_target += self.feedforward.servo_offset(tau_ff)
        d.ctrl[robot.actuator] = servo_target

        state = self._state_record(
            t, com, com_ref, pattern, k, meas, support, dcm_error, zmp_command, ik.error_m
        )
        q = robot.joint_positions(d)
        tau = d.actuator_force[robot.actuator].copy()
        mujoco.mj_step(self.model, d, nstep=self.substeps)
        self._check_fall()
        return ControlRecord(state, q, q_ref, tau, regeneration)

    def _update_swing_correction(
        self,
        dt: float,
        support: str,
        soles: dict[str, np.ndarray],
        meas: ZmpMeasurement,
        dcm_error: np.ndarray,
    ) -> None:
        """Integrate the swing sole's measured pose error into its IK target.

        Ankle compliance and the stabilizer's ankle offsets tilt the robot by a few
        milliradians, which lowers and pitches the swing sole by about a millimetre at
        its heel: with a landing profile that is flat at touchdown, that is tens of
        milliseconds of early landing. The swing sole's world-frame error (x, y, z,
        roll, pitch) is integrated into its IK target while it is airborne (time
        constant ``swing_correction_s``) and released once it is in contact. It is
        suspended while the DCM error exceeds the ankles' reach (a push): then the
        body's tilt carries the swing foot towards where it must land, and holding the
        foot on its planned place would undo that passive step adjustment.
        """
        pushed = float(np.linalg.norm(dcm_error)) > self.gains.ankle_reach_m
        tau = self.loop.swing_correction_s
        for side in SIDES:
            swinging = support not in ("double", side)
            corr = self._swing_correction[side]
            if swinging and not pushed and not meas.feet[side].in_contact and tau > 0:
                site = self.robot.sole_site[side]
                R = self.data.site_xmat[site].reshape(3, 3)
                yaw = float(soles[side][3])
                c, s = math.cos(yaw), math.sin(yaw)
                # Tilt of the sole in its heading frame: roll about x, pitch about y.
                z_axis = R[:, 2]
                z_local = np.array([c * z_axis[0] + s * z_axis[1], -s * z_axis[0] + c * z_axis[1]])
                error = np.empty(5)
                error[:3] = soles[side][:3] - self.data.site_xpos[site]
                error[3] = z_local[1]  # roll error: -(measured roll)
                error[4] = -z_local[0]  # pitch error: -(measured pitch)
                corr += error * dt / tau
            else:
                corr -= corr * min(1.0, dt / 0.05)
            np.clip(corr, -SWING_CORRECTION_MAX, SWING_CORRECTION_MAX, out=corr)

    def _support_weights(self, pattern: Any, k: int) -> dict[str, float]:
        """Share of the ground wrench per foot: the support foot, or in double support
        the position of the planned ZMP along the line between the feet."""
        k = min(k, len(pattern.t) - 1)
        code = int(pattern.sampled.support[k])
        if code != 0:
            return {"left": 1.0 if code == 1 else 0.0, "right": 1.0 if code == 2 else 0.0}
        left = pattern.sampled.left_foot[k, :2]
        right = pattern.sampled.right_foot[k, :2]
        axis = left - right
        w = float(np.clip(np.dot(pattern.zmp_planned[k] - right, axis) / np.dot(axis, axis), 0, 1))
        return {"left": w, "right": 1.0 - w}

    def _state_record(
        self,
        t: float,
        com: np.ndarray,
        com_ref: np.ndarray,
        pattern: Any,
        k: int,
        meas: ZmpMeasurement,
        support: str,
        dcm_error: np.ndarray,
        zmp_command: np.ndarray,
        ik_error_m: float,
    ) -> dict[str, Any]:
        d, robot = self.data, self.robot
        feet = {}
        for side in SIDES:
            site = robot.sole_site[side]
            R = d.site_xmat[site].reshape(3, 3)
            feet[side] = {
                "pos": d.site_xpos[site].tolist(),
                "yaw": math.atan2(R[1, 0], R[0, 0]),
            }
        return {
            "t": round(t, 9),
            "com": com.tolist(),
            "com_planned": com_ref.tolist(),
            "zmp_reference": pattern.sampled.zmp_reference[k].tolist(),
            "zmp_planned": pattern.zmp_planned[k].tolist(),
            "zmp_measured": None if meas.zmp_contact is None else meas.zmp_contact.tolist(),
            "zmp_ft": None if meas.zmp_ft is None else meas.zmp_ft.tolist(),
            "zmp_command": zmp_command.tolist(),
            "dcm_error": dcm_error.tolist(),
            "support": support,
            "contact": {side: bool(meas.feet[side].in_contact) for side in SIDES},
            "feet": feet,
            "pelvis": {
                "pos": d.xpos[robot.pelvis_body].tolist(),
                "quat_wxyz": d.xquat[robot.pelvis_body].tolist(),
            },
            "ik_error_m": ik_error_m,
        }

    def _check_fall(self) -> None:
        d, robot = self.data, self.robot
        if not np.all(np.isfinite(d.qpos)) or not np.all(np.isfinite(d.qvel)):
            self.fell = True
            self.fall_reason = "divergence: the physics state became NaN"
            return
        z = float(d.xpos[robot.pelvis_body][2])
        up = d.xmat[robot.pelvis_body].reshape(3, 3)[:, 2]
        tilt = math.acos(max(-1.0, min(1.0, float(up[2]))))
        if z < self.loop.fall_height_m:
            self.fell, self.fall_reason = (
                True,
                f"pelvis height {z:.3f} m < {self.loop.fall_height_m} m",
            )
        elif tilt > self.loop.fall_tilt_rad:
            self.fell = True
            limit = math.degrees(self.loop.fall_tilt_rad)
            self.fall_reason = f"pelvis tilt {math.degrees(tilt):.1f} deg > {limit:.0f} deg"

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name (empty when none)."""
        numbers = self.data.warning.number
        if not numbers.any():
            return {}
        return {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(numbers) if n > 0}
