"""The closed loop: pattern generation, mink IK and stabilizer over MuJoCo physics.

Every control period (the walk's ``dt_s``, a whole multiple of the physics step),
:meth:`WalkingSimulation.step` runs five stages:

1. **measure**: CoM and CoM velocity (``subtreecom``/``subtreelinvel`` sensors), ZMP
   from the ``contact`` sensors and from the ankle F/T sensors;
2. **regenerate**: at every step cycle (touchdown), three future steps from the newest
   command, with the capture-point step adjustment from the measured DCM;
3. **stabilize**: the stabilizer component (walker's: DCM feedback into the ZMP
   command, ankle damping control, the foot force difference) and the swing-sole
   correction;
4. **IK**: mink turns the pelvis and sole targets into joint references;
5. **actuate**: servo targets with the velocity lead and the torque feedforward, then
   ``mj_step(model, data, nstep=k)`` advances the physics.

The pattern generator (stage 2), the stabilizer (stage 3) and the in-step push recovery
(stages 2-4) are components chosen by name (:mod:`walker.components`): the walk's
``generator``, and the ``[stabilizer]`` table's ``kind`` and ``push_recovery``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from walker.components.push_recovery import (
    PushRecoveryComponent,
    PushRecoveryContext,
    early_touchdown_s,
    swing_clock_s,
)
from walker.components.push_recovery import PushRecoveryInput as _PushRecoveryInput
from walker.components.registry import GENERATORS, PUSH_RECOVERIES, STABILIZERS
from walker.components.stabilizer import (
    FootInput,
    StabilizerComponent,
    StabilizerContext,
    StabilizerInput,
    StabilizerOutput,
)
from walker.control.contact_hold import ContactHold
from walker.control.feedforward import TorqueFeedforward
from walker.control.ground_adaptation import GroundAdaptation, PelvisLift
from walker.control.ik import SWING_ORIENTATION_COST, LoopIk
from walker.control.measurement import ZmpMeasurement, ZmpSensors
from walker.control.multibody import MultibodyZmp
from walker.control.records import ControlPeriod, EndReason, SolePose
from walker.control.stabilizer import StabilizerGains, dcm_error_xy
from walker.control.targets import (
    BodyTargets,
    SwingSoleCorrection,
    body_targets,
    height_offset_m,
    support_phase,
    support_weights,
)
from walker.control.terrain_targets import KnownTerrainTargets, swing_bounds_by_side
from walker.control.touchdown import TOUCHDOWN_FORCE_N, Timing, Touchdown, TouchdownDetector
from walker.errors import ConfigError
from walker.model import COM_SENSOR, COM_VEL_SENSOR, FEET_CONTACT_SENSOR, SIDES, RobotModel
from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    Footstep,
    Side,
    StepLimits,
    WalkParameters,
    other_side,
    stance_footsteps,
)
from walker.planning.geometry import support_polygon
from walker.planning.online import OnlinePlanner, Regeneration
from walker.planning.pattern import Pattern
from walker.planning.support import SupportPhase

RESTART_OFFSET_M = 0.04
"""A step moved further than this by push recovery restarts the plan from the measured
CoM state at its touchdown (smaller moves keep the plan's continuity), m."""
SETTLE_S = 0.3
"""The soles settle into the compliant contact for this long before the clock starts, s."""
LATE_HEIGHT_M = 0.02
"""A sole still this far above its landing at its planned touchdown, unloaded, is late
(:func:`late_landing`), m."""


@dataclass(frozen=True)
class LoopSettings:
    """Options of the control loop (its period is the walk's ``dt_s``).

    Attributes:
        ik_iterations: mink iterations per control period (warm-started).
        correction_iterations: Multi-body correction iterations per regeneration.
        correction_stride: Evaluate the multi-body ZMP every this many samples.
        fall_height_m: Pelvis height below which the robot has fallen; ``None`` for the
            robot's own (its description's ``walk.fall_height_m``).
        fall_tilt_rad: Pelvis tilt beyond which the robot has fallen.
        torque_feedforward: Add inverse-dynamics torques / kp to the servo targets.
        swing_correction_s: Time constant of the swing-sole height correction (closed
            loop only; 0 disables it).
        reference_lead_samples: The servos are sent the pattern this many samples ahead
            of now (1 = the end of this control period); more compensates the lag of
            the whole-body response behind the servo targets.
        swing_orientation_cost: The loop IK's orientation cost of a swinging sole
            (:data:`walker.control.ik.SWING_ORIENTATION_COST`); 1 weighs it as the
            pelvis and the supporting soles.
        terrain_correction: On known terrain, run the multi-body correction (and the
            pelvis drop) on the horizon lifted onto the terrain, as the loop moves
            (:attr:`MultibodyZmp.terrain <walker.control.multibody.MultibodyZmp.terrain>`);
            ``False`` corrects the flat plan.
    """

    ik_iterations: int = 1
    correction_iterations: int = 2
    correction_stride: int = 2
    fall_height_m: float | None = None
    fall_tilt_rad: float = math.radians(40.0)
    torque_feedforward: bool = True
    swing_correction_s: float = 0.03
    reference_lead_samples: int = 4
    swing_orientation_cost: float = SWING_ORIENTATION_COST
    terrain_correction: bool = True


@dataclass(frozen=True)
class _Sensed:
    """Stage 1's output: what the sensors say at the period's start."""

    measurement: ZmpMeasurement
    p_world_com: np.ndarray
    v_world_com: np.ndarray


def _sole_at(pattern: Pattern, side: str, t_s: float) -> np.ndarray:
    """The pattern's sole (x, y, z, yaw) of ``side`` at ``t_s``, linear between samples."""
    feet = pattern.sampled.left_foot if side == "left" else pattern.sampled.right_foot
    u = min(max((t_s - float(pattern.t[0])) / pattern.dt_s, 0.0), len(feet) - 1.0)
    k = min(int(u), len(feet) - 2)
    w = u - k
    return (1.0 - w) * feet[k] + w * feet[k + 1]


def late_landing(
    sole_z_m: float,
    landing_z_m: float,
    force_n: float,
    dcm_error_xy: np.ndarray,
    landing_xy: np.ndarray,
    support_xy: np.ndarray,
    away_m: float,
) -> float | None:
    """How high a foot due to land now still is, when the weight must wait for it.

    It must when the sole is more than :data:`LATE_HEIGHT_M` above its landing, carries
    less than the touchdown detector's load, and the DCM error points from the landing
    towards the support foot by more than ``away_m``: the body moves away from the late
    foot. A push towards the support foot does that: the robot rolls over that sole's
    outer edge and lifts the swing foot it carries, while the support sole alone can
    still hold the DCM. Where the body falls towards the late foot instead, the foot is
    about to land, and waiting would leave the weight behind it.

    Args:
        sole_z_m: The sole's measured height, m.
        landing_z_m: The plan's height of that sole at its touchdown, m.
        force_n: Its F/T normal force, N.
        dcm_error_xy: Measured minus planned DCM, shape (2,), m.
        landing_xy: Where the foot lands, shape (2,), m.
        support_xy: The other (support) sole, shape (2,), m.
        away_m: The least DCM error away from the landing, m.

    Returns:
        The sole's height above its landing, m, or ``None`` (land as planned).
    """
    height = sole_z_m - landing_z_m
    if height <= LATE_HEIGHT_M or force_n >= TOUCHDOWN_FORCE_N:
        return None
    towards = np.asarray(support_xy, dtype=float) - np.asarray(landing_xy, dtype=float)
    norm = float(np.hypot(towards[0], towards[1]))
    if norm < 1e-9:
        return None
    away = (float(dcm_error_xy[0]) * towards[0] + float(dcm_error_xy[1]) * towards[1]) / norm
    return height if away > away_m else None


def robot_step_limits(robot: RobotModel, stance_width_m: float | None = None) -> StepLimits:
    """The step reach of a robot: its description's ``walk.reach`` and its soles.

    Args:
        robot: The robot.
        stance_width_m: The distance between the feet when standing; default the
            ``home`` keyframe's.
    """
    if stance_width_m is None:
        data = mujoco.MjData(robot.model)
        robot.reset_home(data)
        y = [float(data.site_xpos[robot.sole_site[s]][1]) for s in SIDES]
        stance_width_m = abs(y[0] - y[1])
    length_m, width_m = robot.sole_size_m
    return StepLimits(
        **robot.description.reach,
        stance_width_m=stance_width_m,
        sole_length_m=length_m,
        sole_width_m=width_m,
    )


class WalkingSimulation:
    """The walking robot in MuJoCo, one control period per :meth:`step`.

    Args:
        robot: The compiled robot model.
        walk: The walk; a ``None`` cart height becomes the model's home CoM height, and
            gravity is the model's (:meth:`WalkConfig.for_model`).
        gains: The ``[stabilizer]`` table: which stabilizer and push recovery run
            (``kind``, ``push_recovery``; ``enabled=False`` or ``kind="none"`` replays
            the pattern open loop), and walker's own gains.
        loop: Control-loop settings.

    Raises:
        ConfigError: The control period is not a whole multiple of the physics step.
        UnknownComponentError: A component named in ``walk`` or ``gains`` is not
            installed.
    """

    def __init__(
        self,
        robot: RobotModel,
        walk: WalkConfig,
        gains: StabilizerGains,
        loop: LoopSettings | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        self.loop = loop or LoopSettings()
        self.walk = walk.for_model(robot.home_com_height_m, float(-self.model.opt.gravity[2]))
        sim_dt = float(self.model.opt.timestep)
        ratio = self.walk.dt_s / sim_dt
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ConfigError(
                f"the control period dt_s = {self.walk.dt_s} s must be a whole multiple of "
                f"the physics timestep {sim_dt} s"
            )
        self.substeps = int(round(ratio))
        self.gains = gains
        self.fall_height_m = (
            self.loop.fall_height_m
            if self.loop.fall_height_m is not None
            else robot.description.fall_height_m
        )
        self.sensors = ZmpSensors(robot)
        self.multibody = MultibodyZmp(
            robot, iterations=self.loop.correction_iterations, stride=self.loop.correction_stride
        )
        home_pelvis_height_m = self.multibody.pelvis_height_m
        self.multibody.set_com_height(self.walk.z_c_m)
        # Walking away from the home height: a smooth transition while standing first.
        self.height_change_m = self.multibody.pelvis_height_m - home_pelvis_height_m
        if abs(self.height_change_m) < 1e-9:
            self.height_change_m = 0.0
        # The IK and the feedforward run on the robot with its upper body welded at
        # home (its own model where it has no other joints): the upper body's servos
        # hold it there, so the legs-only model moves as the robot does.
        self.ik = LoopIk(
            robot.legs,
            iterations=self.loop.ik_iterations,
            swing_orientation_cost=self.loop.swing_orientation_cost,
        )
        self.stabilizer: StabilizerComponent | None = None
        if gains.enabled:
            context = StabilizerContext(
                self.walk.dt_s, self.walk.omega, self.walk.z_c_m, self.walk.gravity_m_s2,
                robot.total_mass_kg, robot.sole_size_m, gains,
            )  # fmt: skip
            self.stabilizer = STABILIZERS.factory(gains.kind)(gains.kind_params, context)
        recovery = gains.push_recovery
        if self.stabilizer is None or not gains.step_adjustment:
            recovery = "none"
        self.recovering = recovery != "none"
        """Whether a push recovery runs (closed loop, ``step_adjustment``, not ``none``)."""
        self.push_recovery: PushRecoveryComponent = PUSH_RECOVERIES.factory(recovery)(
            None, PushRecoveryContext(self.walk.dt_s, self.walk.omega, gains)
        )
        self.swing_correction = SwingSoleCorrection(
            robot, self.loop.swing_correction_s, gains.ankle_reach_m
        )
        self.feedforward = TorqueFeedforward(robot.legs) if self.loop.torque_feedforward else None
        self.touchdowns = TouchdownDetector()
        """Early and late touchdowns from the F/T sensors (counted over the run)."""
        self.ground: GroundAdaptation | None = (
            GroundAdaptation(self.touchdowns)
            if self.stabilizer is not None and gains.touchdown_adaptation
            else None
        )
        """Closed loop: the sole and pelvis targets follow the ground the feet find."""
        holding = gains.contact_hold and self.recovering and self.ground is None
        holding = holding and robot.terrain.flat
        self.contact_hold: ContactHold | None = ContactHold() if holding else None
        """A moved swing that touches down early in a sagittal push stops descending
        (:mod:`walker.control.contact_hold`; on the flat floor only: on terrain the
        ground adaptation or the known terrain's lift sets the swing's height)."""
        self.pelvis_lift = {
            ahead: PelvisLift(self.walk.dt_s) for ahead in (False, True)
        }  # fmt: skip
        """The pelvis lifts of the targets now and of those the servos are sent (ahead)."""
        self.known_terrain = KnownTerrainTargets.of(
            robot.terrain, self.walk.step_height_m, robot.sole_size_m[0]
        )
        """The targets lifted onto the terrain the planner is told of."""
        if self.loop.terrain_correction:
            self.multibody.terrain = self.known_terrain
        self._sole_pitch: dict[Side, float] = {"left": 0.0, "right": 0.0}
        self._swing_bounds: tuple[np.ndarray, dict[Side, tuple[np.ndarray, np.ndarray]]] | None
        self._swing_bounds = None  # the swings' bounds in the pattern (its support codes)
        self._feet_contact_adr = robot.sensor[FEET_CONTACT_SENSOR][0]
        self.weight_n = robot.total_mass_kg * float(-self.model.opt.gravity[2])
        self.joint_residual = np.zeros(len(robot.joint_names))
        # Indices of the ankle joints in the leg joints, where the stabilizer's offsets go.
        self.ankle_pitch_index = {s: robot.ankle_index[s][0] for s in SIDES}
        self.ankle_roll_index = {s: robot.ankle_index[s][1] for s in SIDES}
        # Position actuators damp the joint velocity, not its error: leading the target
        # by (kv / kp) * dq_ref turns kp (q_ref - q) - kv dq into a true PD on the error.
        act = robot.actuator
        # A first-order command filter (actuator timeconst) lags a ramp by its time
        # constant: lead by that too (dynprm[0] is a time constant only for filters).
        filtered = np.isin(
            self.model.actuator_dyntype[act],
            [mujoco.mjtDyn.mjDYN_FILTER, mujoco.mjtDyn.mjDYN_FILTEREXACT],
        )
        self.velocity_lead_s = 0.75 * (
            -self.model.actuator_biasprm[act, 2] / self.model.actuator_gainprm[act, 0]
            + np.where(filtered, self.model.actuator_dynprm[act, 0], 0.0)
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
        self.ik.reset(self.robot.legs_qpos(self.data.qpos))
        self.multibody.reset()
        if self.stabilizer is not None:
            self.stabilizer.reset()
        self.swing_correction.reset()
        self.push_recovery.reset()
        self.touchdowns.reset()
        if self.contact_hold is not None:
            self.contact_hold.reset()
        if self.ground is not None:
            self.ground.reset()
        for lift in self.pelvis_lift.values():
            lift.reset()
        left, right = stance_footsteps(
            x_m=0.0, y_m=0.0, width_m=float(np.ptp(self._sole_positions()[:, 1]))
        )
        self.limits = robot_step_limits(self.robot, stance_width_m=abs(left.y_m - right.y_m))
        com_xy = self.data.subtree_com[self.robot.pelvis_body][:2].copy()
        self.planner = OnlinePlanner(
            self.walk,
            self.limits,
            left,
            right,
            com_xy,
            self.walk.first_swing,
            self.walk.max_steps,
            corrector=self.multibody.correct_fast,
            terrain=None if self.known_terrain is None else self.known_terrain.terrain,
            generator=GENERATORS.factory(self.walk.generator),
        )
        self._com_ref_now: np.ndarray | None = None
        self._sole_heights: list[list[float]] = []
        self._sensed: _Sensed | None = None
        self._restart_reference = False
        self._qpos_hist: list[np.ndarray] = []
        self._qvel_prev = np.zeros(self.robot.legs.model.nv)
        self._polygon_key: tuple[tuple[float, float, float], ...] | None = None
        self._polygon = np.zeros((0, 2))
        self._qacc_zero = np.zeros(self.robot.legs.model.nv)
        self._com_ref_vel = np.zeros(3)
        self._last_dcm_error = np.zeros(2)
        self._sole_z_now = {side: 0.0 for side in SIDES}
        self.last_measurement: ZmpMeasurement | None = None
        self.data.xfrc_applied[:] = 0.0

    def _sole_positions(self) -> np.ndarray:
        return np.array([self.data.site_xpos[self.robot.sole_site[s]] for s in SIDES])

    @property
    def closed_loop(self) -> bool:
        """Whether a stabilizer runs (else the pattern is replayed open loop)."""
        return self.stabilizer is not None

    @property
    def time_s(self) -> float:
        """Simulated time."""
        return float(self.data.time)

    @property
    def control_dt_s(self) -> float:
        """The control period: the pattern's sampling period."""
        return self.walk.dt_s

    def apply_force(self, body_id: int, force_world_n: np.ndarray) -> None:
        """Hold an external force (world frame, N) on a body's centre of mass until changed.

        Args:
            body_id: The MuJoCo body.
            force_world_n: The force, shape (3,); zeros remove it.
        """
        self.data.xfrc_applied[body_id, :3] = force_world_n

    # ------------------------------------------------------------------ loop
    def step(self, command: WalkParameters | None) -> ControlPeriod:
        """Advance one control period under ``command``.

        Args:
            command: The joystick command now (``None`` or a stop command: stand).

        Returns:
            The record of this period (measured against planned, at the period's start).
        """
        t = self.time_s
        sensed = self._measure()
        self._sensed = sensed
        regeneration = self._regenerate(t, command)
        pattern = self.planner.pattern
        k = pattern.index(t)
        support = support_phase(pattern, k)
        touchdown = self._detect_touchdown(t, support, sensed)
        # The load shares now and at the targets the servos are sent, once a period.
        weights = support_weights(pattern, k)
        weights_ahead = support_weights(pattern, k + self.loop.reference_lead_samples)
        if self.ground is not None:
            z_soles = dict(zip(SIDES, self._sole_heights[-1], strict=True))  # read just now
            self.ground.update(t, self.walk.dt_s, support, touchdown, z_soles)
            for ahead, w in ((False, weights), (True, weights_ahead)):
                self.pelvis_lift[ahead].update(self.ground.pelvis_offset_m(w))
        com_ref = self._com_ref_now if self._com_ref_now is not None else sensed.p_world_com
        dcm_error = dcm_error_xy(
            sensed.p_world_com, sensed.v_world_com, com_ref, self._com_ref_vel, self.walk.omega
        )
        self._last_dcm_error = dcm_error
        if touchdown is not None and self.contact_hold is not None:
            touchdown = self._hold_contact(touchdown, t, support, dcm_error)
        if self.recovering:
            stance = self.planner.left if support is SupportPhase.LEFT else self.planner.right
            self.push_recovery.update(
                _PushRecoveryInput(t, pattern, k, support, stance, dcm_error, self.limits)
            )
        now = self._adjusted(body_targets(pattern, k, self.multibody, self._height_offset(t)), t)
        if self.contact_hold is not None:
            # The plan's sole heights now: where a swing that touches down early in the
            # next period is held (the servos are sent the targets lead samples ahead,
            # so the hold draws the leg back by the profile's descent over them).
            self._sole_z_now = {side: float(now.soles[side][2]) for side in SIDES}
        now = self._on_ground(now, k)
        out = self._stabilize(t, k, now.soles, support, weights, sensed, com_ref, dcm_error)
        zmp_command = out.zmp_command if out is not None else pattern.zmp_planned[k].copy()
        ik_error_m, q_ref = self._solve_ik(k, out)
        if self._com_ref_now is None:
            com_ref = self.ik_com
        self._com_ref_vel = (self.ik_com - com_ref) / self.walk.dt_s
        if self._restart_reference:
            # A pattern restarted from the measured state: its first difference is a jump.
            self._com_ref_vel = sensed.v_world_com.copy()
            self._restart_reference = False
        self._com_ref_now = self.ik_com
        record = self._record(
            t, sensed, com_ref, k, support, dcm_error, zmp_command, ik_error_m, q_ref, regeneration,
        )  # fmt: skip
        if touchdown is not None:
            record = replace(record, touchdown=touchdown)
        self._actuate(q_ref, weights_ahead)
        return record

    def _measure(self) -> _Sensed:
        """Stage 1: the ZMP from contacts and F/T, the CoM and its velocity."""
        d, robot = self.data, self.robot
        meas = self.sensors.measure(d)
        self.last_measurement = meas
        return _Sensed(meas, robot.sensor_data(d, COM_SENSOR), robot.sensor_data(d, COM_VEL_SENSOR))

    def _detect_touchdown(
        self, t: float, support: SupportPhase, sensed: _Sensed
    ) -> Touchdown | None:
        """Stage 1 too: a swing foot that met the ground off its planned time."""
        feet = sensed.measurement.feet
        # The F/T ground reaction takes the foot as static: a swing foot accelerating
        # at a reads m a of force in the air (60 N at the start of a descent down a
        # stair). Its vertical acceleration, differenced from the measured sole
        # heights, puts that back: f = f_FT + m a_z.
        heights = self._sole_heights
        heights.append([float(self.data.site_xpos[self.robot.sole_site[s], 2]) for s in SIDES])
        if len(heights) > 3:
            heights.pop(0)
        force = {}
        for i, s in enumerate(SIDES):
            accel = 0.0
            if len(heights) == 3:
                accel = (heights[2][i] - 2.0 * heights[1][i] + heights[0][i]) / self.walk.dt_s**2
            force[s] = feet[s].ft_normal_force_n + self.sensors.foot_mass_kg[s] * accel
        upcoming: dict[Side, float | None] = {"left": None, "right": None}
        for planned in self.planner.pattern.schedule.steps:
            side = planned.step.side
            if upcoming[side] is None and planned.t_touchdown_s >= t - 1e-9:
                upcoming[side] = planned.t_touchdown_s
        return self.touchdowns.update(t, support, force, upcoming)

    def _hold_contact(
        self, touchdown: Touchdown, t: float, support: SupportPhase, dcm_error: np.ndarray
    ) -> Touchdown:
        """An early touchdown of a swing the push recovery moved and the plan still has
        in the air, in a sagittal push: its height is held where it touched
        (:class:`ContactHold`); the touchdown then says so."""
        hold = self.contact_hold
        side = touchdown.side
        if (
            hold is None
            or touchdown.timing is not Timing.EARLY
            or support.supports(side)
            or self.push_recovery.swing_xy(side, t) is None
        ):
            return touchdown
        z_m = self._sole_z_now[side]
        stance = self.planner.foot(other_side(side))
        if not hold.touched_down(side, z_m, dcm_error, stance.yaw_rad):
            return touchdown
        return replace(touchdown, held_m=z_m)

    def _swing_phase(self, side: Side, k: int) -> float | None:
        """How far ``side``'s planned swing has come at sample ``k`` of the pattern, in
        (0, 1]: (k - k0) / (k1 - k0) from the last sample before the swing, k0, to the
        first after it, k1 (one sample ahead of the swing's own phase, which starts at
        0 on its first sample); ``None`` where the plan has that foot on the ground."""
        codes = self.planner.pattern.sampled.support
        if self._swing_bounds is None or self._swing_bounds[0] is not codes:
            self._swing_bounds = (codes, swing_bounds_by_side(codes))
        k = min(k, len(codes) - 1)
        if codes[k] != (SupportPhase.RIGHT if side == "left" else SupportPhase.LEFT):
            return None
        before, after = self._swing_bounds[1][side]
        k0, k1 = int(before[k]), int(after[k])
        return (k - k0) / max(k1 - k0, 1)

    def _on_ground(self, targets: BodyTargets, k: int, ahead: bool = False) -> BodyTargets:
        """The targets at sample ``k`` lifted onto known terrain
        (:class:`~walker.control.terrain_targets.KnownTerrainTargets`, which also sets
        the soles' pitch for :meth:`_tilted`) and onto the ground the feet found
        (:class:`~walker.control.ground_adaptation.GroundAdaptation`, the pelvis by its
        lag :attr:`pelvis_lift`, of the targets ``ahead`` or of now); on the flat floor
        unchanged, the very same arrays, while every touchdown was on time."""
        if self.known_terrain is not None:
            targets, self._sole_pitch = self.known_terrain.apply(self.planner.pattern, k, targets)
        ground = self.ground
        if ground is None:
            return targets
        support = support_phase(self.planner.pattern, k)
        offsets: dict[Side, float] = {
            s: ground.sole_offset_m(
                s, float(targets.soles[s][2]), support.supports(s), self._swing_phase(s, k)
            )
            for s in SIDES
        }
        lift = self.pelvis_lift[ahead].lift_m
        if lift == 0.0 and all(o == 0.0 for o in offsets.values()):
            return targets
        soles: dict[str, np.ndarray] = {}
        for side in SIDES:
            sole = targets.soles[side].copy()
            sole[2] += offsets[side]
            soles[side] = sole
        pelvis = targets.p_world_pelvis.copy()
        pelvis[2] += lift
        return replace(targets, p_world_pelvis=pelvis, soles=soles)

    def _tilted(self, side: str, sole: np.ndarray) -> np.ndarray:
        """A sole target (x, y, z, yaw[, roll, pitch]) laid on the known ground's slope."""
        pitch = self._sole_pitch["left" if side == "left" else "right"]
        if len(sole) == 4:
            return np.array([*sole, 0.0, pitch])
        out = sole.copy()
        out[5] += pitch
        return out

    def _height_offset(self, t_s: float) -> float:
        return height_offset_m(t_s, self.height_change_m, self.walk.height_transition_s)

    def transitioning(self, t_s: float) -> bool:
        """Whether the start-up height transition is still under way at ``t_s``."""
        return self.height_change_m != 0.0 and t_s < self.walk.height_transition_s

    def _regenerate(self, t: float, command: WalkParameters | None) -> Regeneration | None:
        """Stage 2: three future steps at every step cycle, from the newest command.

        While the start-up height transition runs, the robot stands: the CoM is at rest
        in the ground plane, so the cart-table model holds whatever z_c(t) does.
        """
        if self.transitioning(t):
            command = None
        early = early_touchdown_s(self.push_recovery) if self.planner.walking else None
        landing_early = early is not None and t >= early[0] - 0.25 * self.walk.dt_s
        if not landing_early and not self.planner.due(t, command):
            return None
        offset = None
        if self.planner.walking:
            offset = self.push_recovery.step_offset_xy(
                self._last_dcm_error, self.walk.double_support_s
            )
        landed = self.push_recovery.landed_step(t)
        measured = None
        steps = self.planner.pattern.schedule.steps
        moved_m = 0.0
        if landed is not None and steps:
            moved_m = float(np.hypot(*(landed.xy - steps[0].step.xy)))
        late_m = None if landing_early else self._late(t, landed)
        zmp_now = None
        if (moved_m > RESTART_OFFSET_M or landing_early or late_m is not None) and (
            self._sensed is not None
        ):
            # The step was moved, or landed early, to absorb a push, or the weight waits
            # for it: plan on from the measured state.
            measured = (self._sensed.p_world_com, self._sensed.v_world_com)
            self._restart_reference = True
            if late_m is not None:
                zmp_now = self._sensed.measurement.zmp_contact
        regeneration = self.planner.regenerate(
            t, command, offset, landed=landed, com_state_xy=measured, early=landing_early,
            late_height_m=late_m,
            lead_in_s=None if late_m is None else self.gains.late_touchdown_wait_s,
            zmp_now_xy=zmp_now,
        )  # fmt: skip
        hold = self.contact_hold
        if hold is not None and hold.side is not None:
            # A held step has landed: its release starts now, on the loop's clock, so
            # the servo targets (lead samples ahead) drop by about half the excess at
            # once (on their own clock, continuous, 7 fewer of the 363 pushes of the
            # README's eleven-instant grid stood).
            hold.landed(t, float(_sole_at(self.planner.pattern, hold.side, t)[2]))
        return regeneration

    def _late(self, t: float, landed: Footstep | None) -> float | None:
        """:func:`late_landing` for the step landing on the plan at ``t``, when the
        weight may wait (closed loop, ``late_touchdown_wait_s`` > 0, the ground
        adaptation off: with it, a late sole searches down onto the ground)."""
        wait_s = self.gains.late_touchdown_wait_s
        if self.stabilizer is None or self.ground is not None or wait_s <= 0.0:
            return None
        if not (self.planner.walking and self._sensed is not None):
            return None
        step = self.planner.landing_now(t, landed)
        if step is None:
            return None
        side = step.side
        support = self.planner.foot(other_side(side))
        landing_z = float(_sole_at(self.planner.pattern, side, t)[2])
        if self.known_terrain is not None:
            # The plan's soles are on the floor; the loop lifts them onto the terrain.
            landing_z += float(self.known_terrain.terrain.height_m(step.x_m, step.y_m))
        return late_landing(
            float(self.data.site_xpos[self.robot.sole_site[side], 2]),
            landing_z,
            self._sensed.measurement.feet[side].ft_normal_force_n,
            self._last_dcm_error,
            step.xy,
            support.xy,
            self.gains.ankle_reach_m,
        )

    def _adjusted(self, targets: BodyTargets, t_s: float) -> BodyTargets:
        """The targets with the swing foot on its adjusted path (push recovery), if any:
        moved in the ground plane, and on a retimed step its height and yaw taken from
        the pattern on the step's sped-up clock; a swing held where it touched down
        early, and its release once landed (:attr:`contact_hold`)."""
        for side in SIDES:
            xy = self.push_recovery.swing_xy(side, t_s)
            if xy is not None:
                sole = targets.soles[side].copy()
                sole[:2] = xy
                clock_s = swing_clock_s(self.push_recovery, side, t_s)
                if clock_s is not None:
                    sole[2:4] = _sole_at(self.planner.pattern, side, clock_s)[2:4]
                targets = replace(targets, soles={**targets.soles, side: sole})
        hold = self.contact_hold
        if hold is not None and hold.side is not None:
            side = hold.side
            z_m = hold.height_m(side, t_s, float(targets.soles[side][2]))
            if z_m != targets.soles[side][2]:
                sole = targets.soles[side].copy()
                sole[2] = z_m
                targets = replace(targets, soles={**targets.soles, side: sole})
        return targets

    def _stabilize(
        self,
        t: float,
        k: int,
        soles: dict[str, np.ndarray],
        support: SupportPhase,
        weights: dict[str, float],
        sensed: _Sensed,
        com_ref: np.ndarray,
        dcm_error: np.ndarray,
    ) -> StabilizerOutput | None:
        """Stage 3: the stabilizer component's offsets, then the swing correction.

        Returns ``None`` open loop (the pattern is replayed as planned).
        """
        if self.stabilizer is None:
            return None
        meas = sensed.measurement
        placements = tuple(
            (float(soles[s][0]), float(soles[s][1]), float(soles[s][3]))
            for s in SIDES
            if support.supports(s)
        )
        # The supporting soles stand still for whole phases: the hull is made once a phase.
        if placements != self._polygon_key:
            self._polygon_key = placements
            self._polygon = support_polygon(placements, self.robot.sole_size_m)
        polygon = self._polygon
        feet: dict[Side, FootInput] = {
            side: FootInput(
                meas.feet[side].in_contact,
                meas.feet[side].normal_force_n,
                meas.feet[side].cop_world,
                float(soles[side][3]),
            )
            for side in SIDES
        }
        desired = {side: weights[side] * self.weight_n for side in SIDES}
        out = self.stabilizer.update(
            StabilizerInput(
                t_s=t,
                dt_s=self.walk.dt_s,
                support=support,
                zmp_planned_xy=self.planner.pattern.zmp_planned[k],
                zmp_measured_xy=meas.zmp_contact,
                dcm_error_xy=dcm_error,
                p_world_com=sensed.p_world_com,
                v_world_com=sensed.v_world_com,
                p_world_com_planned=com_ref,
                support_polygon_xy=polygon,
                feet=feet,
                desired_force_n=desired,
            )
        )
        pitch: dict[str, float] | None = None
        if self.known_terrain is not None:
            pitch = {"left": self._sole_pitch["left"], "right": self._sole_pitch["right"]}
        self.swing_correction.update(
            self.walk.dt_s, support, soles, meas, dcm_error, self.data, pitch
        )
        return out

    def _solve_ik(self, k: int, out: StabilizerOutput | None) -> tuple[float, np.ndarray]:
        """Stage 4: mink IK on the targets a few samples ahead, plus the ankle offsets.

        Returns:
            The IK error (m) and the joint references (rad, ``robot.joint_names`` order).
        """
        lead = self.loop.reference_lead_samples
        ahead = body_targets(
            self.planner.pattern,
            k + lead,
            self.multibody,
            self._height_offset(self.time_s + lead * self.walk.dt_s),
        )
        ahead = self._adjusted(ahead, self.time_s + lead * self.walk.dt_s)
        ahead = self._on_ground(ahead, k + lead, ahead=True)
        soles = ahead.soles
        if out is not None:
            soles = self.swing_correction.apply(soles, out.height_offsets)
        if self.known_terrain is not None:
            soles = {s: self._tilted(s, sole) for s, sole in soles.items()}
        support = support_phase(self.planner.pattern, k + lead)
        self.ik.set_support({side: support.supports(side) for side in SIDES})
        ik = self.ik.solve(ahead.p_world_pelvis, ahead.pelvis_yaw_rad, soles, self.walk.dt_s)
        self.ik_com = ik.com_world
        q_ref = ik.q_joints + self.joint_residual
        if out is not None:
            for side in SIDES:
                q_ref[self.ankle_pitch_index[side]] += out.ankle_offsets[side][0]
                q_ref[self.ankle_roll_index[side]] += out.ankle_offsets[side][1]
        return ik.error_m, q_ref

    def _actuate(self, q_ref: np.ndarray, weights_ahead: dict[str, float]) -> None:
        """Stage 5: servo targets (velocity lead, torque feedforward, its load shares
        ``weights_ahead`` those of the targets sent), then the physics.

        The reference velocity and acceleration difference the last three IK
        configurations; the previous period's velocity is kept rather than differenced
        again (the same numbers: the same two configurations).
        """
        model, robot, dt = self.model, self.robot, self.walk.dt_s
        legs = robot.legs
        qpos_ref = self.ik.configuration.q.copy()  # in the legs-only model's layout
        hist = self._qpos_hist
        hist.append(qpos_ref)
        if len(hist) > 3:
            hist.pop(0)
        qvel_ref = np.zeros(legs.model.nv)
        qacc_ref = self._qacc_zero
        if len(hist) >= 2:
            mujoco.mj_differentiatePos(legs.model, qvel_ref, dt, hist[-2], hist[-1])
        if len(hist) == 3:
            qacc_ref = (qvel_ref - self._qvel_prev) / dt
        self._qvel_prev = qvel_ref
        servo_target = q_ref + self.velocity_lead_s * qvel_ref[legs.joint_dof]
        if self.feedforward is not None:
            tau_ff = self.feedforward.torques(qpos_ref, qvel_ref, qacc_ref, weights_ahead)
            servo_target += self.feedforward.servo_offset(tau_ff)
        self.data.ctrl[robot.actuator] = servo_target
        mujoco.mj_step(model, self.data, nstep=self.substeps)

    def _record(
        self,
        t: float,
        sensed: _Sensed,
        com_ref: np.ndarray,
        k: int,
        support: SupportPhase,
        dcm_error: np.ndarray,
        zmp_command: np.ndarray,
        ik_error_m: float,
        q_ref: np.ndarray,
        regeneration: Regeneration | None,
    ) -> ControlPeriod:
        d, robot = self.data, self.robot
        p = self.planner.pattern
        soles = {}
        for side in SIDES:
            site = robot.sole_site[side]
            R = d.site_xmat[site]  # row-major 3x3: R[1, 0] and R[0, 0] are entries 3 and 0
            soles[side] = SolePose(d.site_xpos[site].copy(), math.atan2(R[3], R[0]))
        return ControlPeriod(
            t_s=round(t, 9),
            p_world_com=sensed.p_world_com,
            p_world_com_planned=com_ref.copy(),
            zmp_reference_xy=p.sampled.zmp_reference[k].copy(),
            zmp_planned_xy=p.zmp_planned[k].copy(),
            zmp_command_xy=np.array(zmp_command, dtype=float),
            dcm_error_xy=dcm_error,
            support=support,
            measurement=sensed.measurement,
            soles=soles,
            p_world_pelvis=d.xpos[robot.pelvis_body].copy(),
            quat_wxyz_world_pelvis=d.xquat[robot.pelvis_body].copy(),
            ik_error_m=ik_error_m,
            q_rad=robot.joint_positions(d),
            q_ref_rad=q_ref,
            tau_nm=d.actuator_force[robot.actuator].copy(),
            regeneration=regeneration,
            feet_touching=bool(d.sensordata[self._feet_contact_adr] > 0.0),
        )

    # ------------------------------------------------------------------ checks
    def check_end(self) -> tuple[EndReason, str] | None:
        """Whether the state ended the episode: NaN physics, or the pelvis down or tilted.

        Returns:
            ``(reason, detail)``, or ``None`` while the robot walks on.
        """
        d = self.data
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            return EndReason.DIVERGENCE, "the physics state became NaN"
        return self.check_fall()

    def check_fall(self) -> tuple[EndReason, str] | None:
        """:meth:`check_end` for a state already known to be finite: the pelvis down
        or tilted past the fall limits."""
        d, robot = self.data, self.robot
        body = robot.pelvis_body
        z = float(d.xpos[body, 2])
        up_z = float(d.xmat[body, 8])  # R[2, 2]: the pelvis z axis' world z
        tilt = math.acos(max(-1.0, min(1.0, up_z)))
        if z < self.fall_height_m:
            return EndReason.FALL, f"pelvis height {z:.3f} m < {self.fall_height_m} m"
        if tilt > self.loop.fall_tilt_rad:
            limit = math.degrees(self.loop.fall_tilt_rad)
            return EndReason.FALL, f"pelvis tilt {math.degrees(tilt):.1f} deg > {limit:.0f} deg"
        return None

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name (empty when none)."""
        numbers = self.data.warning.number
        if not numbers.any():
            return {}
        return {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(numbers) if n > 0}
