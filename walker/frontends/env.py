"""A gymnasium environment around the closed walking loop (``walker/HRP2LWalk-v0``).

The agent does not drive the motors: every decision period it either steers the ZMP
walking stack like a joystick (``action_mode="command"``) or adds joint-angle
residuals on top of its IK references (``action_mode="joint_residual"``). The physics
is advanced by :class:`~walker.control.simulation.WalkingSimulation`, one 5 ms control period
at a time; :class:`gymnasium.envs.mujoco.MujocoEnv` provides rendering and seeding.
"""

# ruff: noqa: E402 - MUJOCO_GL is defaulted before anything imports mujoco

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
from pathlib import Path
from typing import Any


def _default_gl_for_rendering() -> None:
    """Headless ``rgb_array`` out of the box: EGL on a Linux machine without a display.

    MuJoCo picks its GL backend from ``MUJOCO_GL`` when it is first imported, so this
    runs before this module imports it. A ``MUJOCO_GL`` already set (``osmesa``,
    ``glfw``) is kept, and so is a machine with a display (GLFW then works). Where
    MuJoCo was imported before this module, its choice stands: set ``MUJOCO_GL=egl``
    in the environment then.
    """
    if sys.platform.startswith("linux") and not os.environ.get("MUJOCO_GL"):
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ["MUJOCO_GL"] = "egl"


_default_gl_for_rendering()

import mujoco  # noqa: E402 - after the GL default above, as are the imports below
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.envs.mujoco.mujoco_env import DEFAULT_SIZE

from walker.control.episode import Episode
from walker.control.records import EndReason
from walker.control.simulation import WalkingSimulation
from walker.errors import ActionError, ConfigError, LogError
from walker.logs.episode_log import EpisodeLog
from walker.model import COM_SENSOR, GYRO_SENSOR, SIDES, RobotModel

LEG_JOINTS = 12
"""Every biped walker drives has six joints a leg."""
from walker.planning.config import WalkConfig
from walker.planning.footsteps import Side, StepLimits, WalkParameters, other_side
from walker.planning.online import HORIZON_STEPS

ACTION_MODES = ("command", "joint_residual")

OBSERVATION_LAYOUT: tuple[tuple[str, int], ...] = (
    ("gravity_in_base", 3),
    ("linvel_base_in_base", 3),
    ("angvel_base_in_base", 3),
    ("joint_positions", LEG_JOINTS),
    ("joint_velocities", LEG_JOINTS),
    ("com_in_support", 3),
    ("zmp_in_support", 2),
    ("contact", 2),
    ("gait_phase", 2),
    ("support", 3),
    ("command", 3),
    ("footsteps_in_base", 3 * HORIZON_STEPS),
    ("target_velocity", 3),
)
"""Name and size of each observation block, in order (60 entries in all)."""

TARGET_VELOCITY_LOW = (-0.1, -0.05, -0.2)
"""Lower bounds of the sampled target (vx m/s, vy m/s, yaw rate rad/s)."""
TARGET_VELOCITY_HIGH = (0.3, 0.05, 0.2)
"""Upper bounds of the sampled target (vx m/s, vy m/s, yaw rate rad/s)."""

TRACKING_SIGMA2_LINEAR = 0.05
"""Squared velocity error (m/s)^2 at which the linear tracking term falls to 1/e."""
TRACKING_SIGMA2_YAW = 0.05
"""Squared yaw-rate error (rad/s)^2 at which the yaw tracking term falls to 1/e."""

DEFAULT_CAMERA_CONFIG: dict[str, Any] = {
    "type": int(mujoco.mjtCamera.mjCAMERA_TRACKING),
    # "trackbodyid" is set to the pelvis when the model is loaded.
    "distance": 3.0,
    "elevation": -20.0,
    "azimuth": 140.0,
}


def _axes(limits: StepLimits) -> tuple[tuple[float, float, float], ...]:
    """(min, neutral, max) of sx, sy, stheta."""
    return (
        (limits.sx_min_m, 0.0, limits.sx_max_m),
        (limits.sy_min_m, limits.stance_width_m, limits.sy_max_m),
        (-limits.stheta_max_rad, 0.0, limits.stheta_max_rad),
    )


def command_from_action(action: np.ndarray, limits: StepLimits) -> WalkParameters:
    """Map a ``[-1, 1]^3`` action to walk parameters, piecewise linearly per axis.

    For each axis with range :math:`[s_{min}, s_{max}]` and neutral value :math:`s_0`
    (sx: 0, sy: the stance width, stheta: 0),

    .. math::

        s = s_0 + a\\,(s_0 - s_{min}) \\;\\; (a < 0), \\qquad
        s = s_0 + a\\,(s_{max} - s_0) \\;\\; (a \\ge 0),

    so that ``a = 0`` steps in place at the stance width.

    Args:
        action: Shape (3,), each entry in [-1, 1].
        limits: The step's reach.

    Returns:
        The walk parameters (sx, sy, stheta).
    """
    values = [
        neutral + a * ((neutral - low) if a < 0 else (high - neutral))
        for a, (low, neutral, high) in zip(action, _axes(limits), strict=True)
    ]
    return WalkParameters(sx_m=values[0], sy_m=values[1], stheta_rad=values[2])


def action_from_command(params: WalkParameters, limits: StepLimits) -> np.ndarray:
    """The inverse of :func:`command_from_action`: walk parameters to ``[-1, 1]^3``."""
    out = np.zeros(3)
    values = (params.sx_m, params.sy_m, params.stheta_rad)
    for i, (s, (low, neutral, high)) in enumerate(zip(values, _axes(limits), strict=True)):
        span = (neutral - low) if s < neutral else (high - neutral)
        out[i] = (s - neutral) / span if span > 0 else 0.0
    return np.clip(out, -1.0, 1.0)


def command_from_velocity(
    velocity: np.ndarray, step_s: float, limits: StepLimits, swing: Side
) -> WalkParameters:
    """Walk parameters that realise a body velocity, one step of ``step_s`` at a time.

    With :math:`T` the step cycle and :math:`w` the stance width,
    :math:`s_x = v_x T` and :math:`s_\\theta = \\omega_z T`. Side-stepping by
    :math:`v_y T` per step needs alternating widths: the step whose swing foot leads
    (the left foot for :math:`v_y > 0`) lands :math:`w + 2 |v_y| T` from the support
    foot and the trailing one :math:`w`. Each value is clipped to the reach.

    Args:
        velocity: (vx m/s, vy m/s, yaw rate rad/s) in the heading frame, shape (3,).
        step_s: One step cycle T, s.
        limits: The step's reach.
        swing: The foot that swings in the step to plan.

    Returns:
        The walk parameters of that step.
    """
    vx, vy, wz = (float(v) for v in velocity)
    leading = (vy > 0) == (swing == "left")
    sy = limits.stance_width_m + (2.0 * abs(vy) * step_s if leading and vy != 0 else 0.0)
    return WalkParameters(
        sx_m=float(np.clip(vx * step_s, limits.sx_min_m, limits.sx_max_m)),
        sy_m=float(np.clip(sy, limits.sy_min_m, limits.sy_max_m)),
        stheta_rad=float(np.clip(wz * step_s, -limits.stheta_max_rad, limits.stheta_max_rad)),
    )


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class HRP2LWalkEnv(MujocoEnv, utils.EzPickle):
    """## Description

    The HRP-2L-like biped of ``models/hrp2l`` walks under walker's closed loop: online
    ZMP pattern generation (three footsteps regenerated at every step cycle), mink IK
    and the DCM / ankle-damping stabilizer, over MuJoCo physics with position servos.
    The agent acts once per decision period (``decision_period_s``, default 0.1 s =
    20 control periods of 5 ms) and is rewarded for tracking a target velocity
    (vx, vy, yaw rate) in its heading frame while keeping the measured ZMP on the
    planned one.

    ## Action Space

    A ``Box(-1, 1, float32)``. Finite values outside [-1, 1] are clipped; an action with
    NaN or inf, or of the wrong shape, raises :class:`walker.errors.ActionError`.

    * ``action_mode="command"`` (default), shape (3,): the joystick. Each axis maps
      piecewise linearly (:func:`command_from_action`) onto the step's reach, -1 to the
      minimum, 0 to the neutral value, +1 to the maximum:

      | index | parameter | -1       | 0                    | +1       |
      |-------|-----------|----------|----------------------|----------|
      | 0     | sx (m)    | -0.20    | 0                    | 0.30     |
      | 1     | sy (m)    | 0.14     | stance width (0.16)  | 0.30     |
      | 2     | stheta    | -30 deg  | 0                    | 30 deg   |

      The command is passed to the walking stack every control period and takes effect
      at the next regeneration (the next touchdown), as a joystick does. Action 0 steps
      in place. ``sy`` is the lateral distance between consecutive feet, so a constant
      sy widens the stance; side-stepping needs sy alternating step by step.
    * ``action_mode="joint_residual"``, shape (12,): ``action * residual_scale_rad`` is
      added to the IK joint references (in ``RobotModel.joint_names`` order,
      rad) for the whole decision period. The walking command is then the target
      velocity converted to steps by :func:`command_from_velocity`: sx = vx T,
      stheta = yaw_rate T (T = 0.8 s step cycle), sy = stance width, widened by
      2 |vy| T on the steps whose swing foot leads; each clipped to the reach.

    ## Observation Space

    A ``Box(-inf, inf, (60,), float32)``; ``observation_structure`` maps each block to
    its slice. "Base" is the pelvis frame; the "support frame" is the planned support
    sole (position and yaw), or in double support the midpoint of both soles with
    their mean yaw.

    | index | block                 | unit  | content                                   |
    |-------|-----------------------|-------|-------------------------------------------|
    | 0-2   | gravity_in_base       | -     | unit gravity vector in the base frame     |
    | 3-5   | linvel_base_in_base   | m/s   | pelvis linear velocity, base frame        |
    | 6-8   | angvel_base_in_base   | rad/s | IMU gyro (base frame)                     |
    | 9-20  | joint_positions       | rad   | the 12 leg joints, joint_names order      |
    | 21-32 | joint_velocities      | rad/s | the 12 leg joints                         |
    | 33-35 | com_in_support        | m     | measured CoM in the support frame         |
    | 36-37 | zmp_in_support        | m     | measured ZMP (contact sensors) in the     |
    |       |                       |       | support frame; zeros with no contact      |
    | 38-39 | contact               | 0/1   | left, right foot in contact (> 10 N)      |
    | 40-41 | gait_phase            | -     | sin, cos of 2 pi x phase in the step      |
    |       |                       |       | cycle (phase 0 while standing)            |
    | 42-44 | support               | 0/1   | one-hot planned support: double, left,    |
    |       |                       |       | right                                     |
    | 45-47 | command               | -     | walk command in force, normalized to      |
    |       |                       |       | [-1, 1] as in the command action          |
    | 48-56 | footsteps_in_base     | m,rad | next 3 planned footsteps (x, y, yaw each) |
    |       |                       |       | relative to the pelvis position and yaw;  |
    |       |                       |       | padded with the feet's current poses      |
    | 57-59 | target_velocity       | SI    | vx (m/s), vy (m/s), yaw rate (rad/s)      |

    All entries are copies; after a physics divergence non-finite entries read 0.

    ## Rewards

    With :math:`v` the CoM velocity averaged over the decision period in the heading
    frame at its start, :math:`\\omega` the pelvis yaw rate, :math:`v^*, \\omega^*` the
    target, :math:`e_{zmp}` the mean distance between the measured and the planned ZMP
    over the period's control periods with contact, and :math:`a` the clipped action:

    .. math::

        r = w_f \\tfrac{1}{2}\\left(e^{-|v_{xy} - v^*_{xy}|^2 / 0.05}
            + e^{-(\\omega - \\omega^*)^2 / 0.05}\\right)
            + r_h [\\text{not fallen}] - w_{zmp}\\, e_{zmp} - w_{ctrl} |a|^2

    ``info`` holds each term (``reward_forward``, ``reward_healthy``, ``reward_zmp``,
    ``reward_ctrl``, the costs negative) and ``fell``, ``fall_reason``, ``sim_time_s``,
    ``x_position``, ``y_position`` (measured CoM, m), ``x_velocity``, ``y_velocity``,
    ``yaw_rate``, ``zmp_error_m`` and ``target_velocity``.

    ## Starting State

    The ``home`` keyframe (standing on both feet, knees bent), with
    ``uniform(-reset_noise_scale, reset_noise_scale)`` rad added to each leg joint
    (default 0: a fixed seed gives identical observations). The target velocity is
    ``reset(options={"target_velocity": [vx, vy, yaw_rate]})``, else the constructor's
    ``target_velocity``, else drawn from ``self.np_random`` uniformly within
    :data:`TARGET_VELOCITY_LOW` .. :data:`TARGET_VELOCITY_HIGH`
    ((-0.1, 0.3) m/s, (-0.05, 0.05) m/s, (-0.2, 0.2) rad/s).

    ## Episode End

    ### Termination
    The robot falls (pelvis below its description's fall height, 0.45 m for the
    HRP-2L, or tilted more than 40 deg), the physics
    diverges (NaN), or MuJoCo raises a warning. ``info["fall_reason"]`` says which.
    A fall never raises.

    ### Truncation
    ``walker/HRP2LWalk-v0`` is registered with ``max_episode_steps=1000`` (100 s at the
    default decision period).

    ## Arguments

    | argument               | default     | description                                  |
    |------------------------|-------------|----------------------------------------------|
    | `action_mode`          | `"command"` | `"command"` or `"joint_residual"`            |
    | `decision_period_s`    | `0.1`       | env step, a whole multiple of 5 ms           |
    | `residual_scale_rad`   | `0.05`      | joint residual at action +-1 (rad)           |
    | `target_velocity`      | `None`      | fixed (vx, vy, yaw_rate), else sampled       |
    | `forward_reward_weight`| `1.0`       | w_f                                          |
    | `healthy_reward`       | `1.0`       | r_h per step while not fallen                |
    | `zmp_cost_weight`      | `10.0`      | w_zmp, per metre of ZMP error                |
    | `ctrl_cost_weight`     | `0.01`      | w_ctrl                                       |
    | `stabilizer`           | `True`      | DCM / ankle / step-adjustment feedback on    |
    | `reset_noise_scale`    | `0.0`       | joint noise at reset (rad)                   |
    | `log_path`             | `None`      | a directory (made if missing): each episode is logged |
    |                        |             | to `episode_NNNN.mcap` there (give each env  |
    |                        |             | of a vector env its own directory)           |
    | `robot`                | `"hrp2l"`   | a robot of `models/` (`hrp2l`, `talos`, `g1`) |
    | `scenario`             | `None`      | a scenario file: its `[walk]` (but no step   |
    |                        |             | limit), `[stabilizer]` and `[terrain]`; the  |
    |                        |             | agent gives the commands                     |
    | `xml_file`             | `None`      | MJCF scene instead of the robot's own model  |
    | `render_mode`          | `None`      | `"human"`, `"rgb_array"`, `"depth_array"`    |
    | `width`, `height`      | `480`       | rendered frame size (pixels)                 |
    | `camera_name`, `camera_id`, `default_camera_config` | | as in MujocoEnv    |

    Raises:
        ConfigError: An argument is out of range (action mode, period, scale, target),
            or ``xml_file`` is given with a scenario that has a ``[terrain]``.
        LogError: ``log_path`` cannot be made a directory.
        ModelError: ``xml_file`` does not compile or lacks what walker needs.
        ScenarioError: ``scenario`` is not a valid scenario file.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"]}

    def __init__(
        self,
        action_mode: str = "command",
        decision_period_s: float = 0.1,
        residual_scale_rad: float = 0.05,
        target_velocity: tuple[float, float, float] | None = None,
        forward_reward_weight: float = 1.0,
        healthy_reward: float = 1.0,
        zmp_cost_weight: float = 10.0,
        ctrl_cost_weight: float = 0.01,
        stabilizer: bool = True,
        reset_noise_scale: float = 0.0,
        log_path: str | Path | None = None,
        xml_file: str | Path | None = None,
        robot: str = "hrp2l",
        scenario: str | Path | None = None,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_id: int | None = None,
        camera_name: str | None = None,
        default_camera_config: dict[str, Any] | None = None,
    ) -> None:
        utils.EzPickle.__init__(
            self,
            action_mode=action_mode,
            decision_period_s=decision_period_s,
            residual_scale_rad=residual_scale_rad,
            target_velocity=target_velocity,
            forward_reward_weight=forward_reward_weight,
            healthy_reward=healthy_reward,
            zmp_cost_weight=zmp_cost_weight,
            ctrl_cost_weight=ctrl_cost_weight,
            stabilizer=stabilizer,
            reset_noise_scale=reset_noise_scale,
            log_path=log_path,
            xml_file=xml_file,
            robot=robot,
            scenario=scenario,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_id=camera_id,
            camera_name=camera_name,
            default_camera_config=default_camera_config,
        )
        if action_mode not in ACTION_MODES:
            raise ConfigError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        for name, value in (
            ("residual_scale_rad", residual_scale_rad),
            ("decision_period_s", decision_period_s),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ConfigError(f"{name} must be a positive finite number, got {value!r}")
        for name, value in (
            ("forward_reward_weight", forward_reward_weight),
            ("healthy_reward", healthy_reward),
            ("zmp_cost_weight", zmp_cost_weight),
            ("ctrl_cost_weight", ctrl_cost_weight),
            ("reset_noise_scale", reset_noise_scale),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"{name} must be a finite number >= 0, got {value!r}")
        self._action_mode = action_mode
        self._residual_scale_rad = float(residual_scale_rad)
        self._fixed_target = (
            None if target_velocity is None else self._check_target(target_velocity)
        )
        self._forward_reward_weight = float(forward_reward_weight)
        self._healthy_reward = float(healthy_reward)
        self._zmp_cost_weight = float(zmp_cost_weight)
        self._ctrl_cost_weight = float(ctrl_cost_weight)
        self._reset_noise_scale = float(reset_noise_scale)
        self._log_dir = None if log_path is None else Path(log_path)
        if self._log_dir is not None:
            try:
                self._log_dir.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise LogError(f"{self._log_dir}: cannot create log_path ({exc.strerror})") from exc

        self.robot = RobotModel(xml_file, robot=robot)
        walk = WalkConfig()
        gains = self.robot.stabilizer_gains(enabled=bool(stabilizer))
        if scenario is not None:
            from walker.retarget import scenario_for_robot
            from walker.scenario import load_scenario

            setting = scenario_for_robot(load_scenario(scenario), self.robot)
            if xml_file is not None and not setting.terrain.flat:
                raise ConfigError(
                    f"xml_file and {scenario}'s [terrain] cannot be combined: the terrain "
                    "is built into the robot's own model"
                )
            self.robot = self.robot.with_terrain(setting.terrain)
            walk = dataclasses.replace(setting.walk, max_steps=None)
            gains = dataclasses.replace(
                setting.stabilizer, enabled=bool(stabilizer) and setting.stabilizer.enabled
            )
        self.sim = WalkingSimulation(self.robot, walk, gains)
        self._stabilizer = bool(stabilizer)
        control_dt_s = self.sim.control_dt_s
        periods = decision_period_s / control_dt_s
        if periods < 1 - 1e-9 or abs(periods - round(periods)) > 1e-6:
            raise ConfigError(
                f"decision_period_s = {decision_period_s} s must be a whole multiple of the "
                f"control period {control_dt_s} s"
            )
        self._control_periods = int(round(periods))
        self._decision_period_s = self._control_periods * control_dt_s

        size = sum(n for _, n in OBSERVATION_LAYOUT)
        observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)
        MujocoEnv.__init__(
            self,
            str(self.robot.path.resolve()),
            self._control_periods * self.sim.substeps,
            observation_space=observation_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_id=camera_id,
            camera_name=camera_name,
            default_camera_config=(
                {**DEFAULT_CAMERA_CONFIG, "trackbodyid": self.robot.pelvis_body}
                if default_camera_config is None
                else default_camera_config
            ),
        )
        self.metadata = {
            "render_modes": ["human", "rgb_array", "depth_array"],
            "render_fps": int(np.round(1.0 / self.dt)),
        }
        self.observation_structure: dict[str, slice] = {}
        start = 0
        for name, n in OBSERVATION_LAYOUT:
            self.observation_structure[name] = slice(start, start + n)
            start += n

        self._target = np.zeros(3) if self._fixed_target is None else self._fixed_target.copy()
        self._command = WalkParameters(sx_m=0.0, sy_m=self.sim.limits.stance_width_m)
        self._reset_options: dict[str, Any] = {}
        self._episode = -1
        self._log: EpisodeLog | None = None
        self.episode = Episode(self.sim)

    # ------------------------------------------------------------------ MujocoEnv hooks
    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """Hand MujocoEnv the simulation's own model and data, so that rendering shows
        the robot the walking loop steps."""
        model = self.sim.model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, self.sim.data

    def _set_action_space(self) -> spaces.Box:
        n = 3 if self._action_mode == "command" else LEG_JOINTS
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        return self.action_space

    # ------------------------------------------------------------------ checks
    @staticmethod
    def _check_target(value: Any) -> np.ndarray:
        try:
            target = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"target_velocity must be 3 numbers, got {value!r}") from exc
        if target.shape != (3,) or not np.all(np.isfinite(target)):
            raise ConfigError(
                f"target_velocity must be 3 finite numbers (vx m/s, vy m/s, yaw rate rad/s), "
                f"got {value!r}"
            )
        return target

    def _check_action(self, action: Any) -> np.ndarray:
        """The action as float64, clipped to [-1, 1].

        Raises:
            ActionError: Wrong shape, not numeric, or NaN / inf.
        """
        expected = self.action_space.shape
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ActionError(
                f"action must be numeric of shape {expected}, got {action!r}"
            ) from exc
        if a.shape != expected:
            raise ActionError(f"action has shape {a.shape}; expected {expected}")
        if not np.all(np.isfinite(a)):
            raise ActionError(f"action contains NaN or inf: {a.tolist()}")
        return np.clip(a, -1.0, 1.0)

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset to the home pose; ``options`` may hold ``"target_velocity"``.

        Raises:
            ConfigError: An unknown option, or a target velocity that is not 3 finite
                numbers.
        """
        options = dict(options or {})
        unknown = sorted(set(options) - {"target_velocity"})
        if unknown:
            raise ConfigError(f"unknown reset option(s) {unknown}; allowed: ['target_velocity']")
        self._reset_options = options
        return super().reset(seed=seed, options=options)

    def reset_model(self) -> np.ndarray:
        self._end_episode(EndReason.RESET)
        sim, robot = self.sim, self.robot
        sim.reset()
        sim.joint_residual[:] = 0.0
        if self._reset_noise_scale > 0:
            s = self._reset_noise_scale
            self.data.qpos[robot.joint_qpos] += self.np_random.uniform(-s, s, LEG_JOINTS)
            mujoco.mj_forward(self.model, self.data)
        if "target_velocity" in self._reset_options:
            self._target = self._check_target(self._reset_options["target_velocity"])
        elif self._fixed_target is not None:
            self._target = self._fixed_target.copy()
        else:
            self._target = self.np_random.uniform(TARGET_VELOCITY_LOW, TARGET_VELOCITY_HIGH)
        if self._action_mode == "command":
            self._command = WalkParameters(sx_m=0.0, sy_m=sim.limits.stance_width_m)
        else:
            self._command = self._velocity_command()
        self._episode += 1
        self._open_log()
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        com = self.robot.sensor_data(self.data, COM_SENSOR)
        return {
            "x_position": float(com[0]),
            "y_position": float(com[1]),
            "sim_time_s": self.sim.time_s,
            "target_velocity": self._target.copy(),
        }

    def step(  # type: ignore[override]  # MujocoEnv's stub types info as dict[str, float64]
        self, action: Any
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Advance one decision period (``decision_period_s / 5 ms`` control periods).

        Raises:
            ActionError: The action has NaN or inf, or the wrong shape.
        """
        a = self._check_action(action)
        sim, robot = self.sim, self.robot
        command: WalkParameters | None = None
        if self._action_mode == "command":
            command = command_from_action(a, sim.limits)
            sim.joint_residual[:] = 0.0
        else:
            sim.joint_residual[:] = a * self._residual_scale_rad
        t0 = sim.time_s
        com0 = robot.sensor_data(self.data, COM_SENSOR)
        yaw0 = _yaw(self.data.xmat[robot.pelvis_body].reshape(3, 3))
        zmp_errors: list[float] = []
        episode = self.episode
        for _ in range(self._control_periods):
            self._command = command if command is not None else self._velocity_command()
            rec = episode.step(self._command)
            if rec is not None and rec.zmp_measured_xy is not None:
                error = rec.zmp_measured_xy - rec.zmp_planned_xy
                zmp_errors.append(float(np.hypot(error[0], error[1])))
            if episode.end is not None:
                break
        end = episode.end
        terminated = end is not None and end.reason in (EndReason.FALL, EndReason.DIVERGENCE)
        fall_reason = end.detail if end is not None else ""

        elapsed = max(sim.time_s - t0, 1e-9)
        com1 = robot.sensor_data(self.data, COM_SENSOR)
        yaw1 = _yaw(self.data.xmat[robot.pelvis_body].reshape(3, 3))
        v_world = (com1[:2] - com0[:2]) / elapsed
        c, s = math.cos(yaw0), math.sin(yaw0)
        v_heading = np.array([c * v_world[0] + s * v_world[1], -s * v_world[0] + c * v_world[1]])
        yaw_rate = _wrap(yaw1 - yaw0) / elapsed
        if not np.all(np.isfinite(v_heading)) or not math.isfinite(yaw_rate):
            v_heading, yaw_rate = np.zeros(2), 0.0
        e_lin2 = float(np.sum((v_heading - self._target[:2]) ** 2))
        e_yaw2 = (yaw_rate - float(self._target[2])) ** 2
        tracking = 0.5 * (
            math.exp(-e_lin2 / TRACKING_SIGMA2_LINEAR) + math.exp(-e_yaw2 / TRACKING_SIGMA2_YAW)
        )
        zmp_error_m = float(np.mean(zmp_errors)) if zmp_errors else 0.0
        reward_forward = self._forward_reward_weight * tracking
        reward_healthy = 0.0 if terminated else self._healthy_reward
        zmp_cost = self._zmp_cost_weight * zmp_error_m
        ctrl_cost = self._ctrl_cost_weight * float(np.sum(a**2))
        reward = reward_forward + reward_healthy - zmp_cost - ctrl_cost

        observation = self._get_obs()
        info = {
            "reward_forward": reward_forward,
            "reward_healthy": reward_healthy,
            "reward_zmp": -zmp_cost,
            "reward_ctrl": -ctrl_cost,
            "fell": terminated,
            "fall_reason": fall_reason,
            "sim_time_s": sim.time_s,
            "x_position": float(com1[0]),
            "y_position": float(com1[1]),
            "x_velocity": float(v_heading[0]),
            "y_velocity": float(v_heading[1]),
            "yaw_rate": float(yaw_rate),
            "zmp_error_m": zmp_error_m,
            "target_velocity": self._target.copy(),
        }
        if terminated:
            self._close_log()
        if self.render_mode == "human":
            self.render()
        return observation, float(reward), terminated, False, info

    def close(self) -> None:
        """Close the episode's log and the renderer."""
        self._end_episode(EndReason.CLOSED)
        super().close()

    # ------------------------------------------------------------------ commands
    def _next_swing(self) -> Side:
        steps = self.sim.planner.pattern.schedule.steps
        return other_side(steps[0].step.side) if steps else self.sim.walk.first_swing

    def _velocity_command(self) -> WalkParameters:
        return command_from_velocity(
            self._target, self.sim.walk.step_s, self.sim.limits, self._next_swing()
        )

    # ------------------------------------------------------------------ observation
    def _support_code(self) -> int:
        pattern = self.sim.planner.pattern
        return int(pattern.sampled.support[pattern.index(self.sim.time_s)])

    def _sole_poses(self) -> dict[str, tuple[np.ndarray, float]]:
        d, robot = self.data, self.robot
        return {
            side: (
                d.site_xpos[robot.sole_site[side]].copy(),
                _yaw(d.site_xmat[robot.sole_site[side]].reshape(3, 3)),
            )
            for side in SIDES
        }

    def _get_obs(self) -> np.ndarray:
        d, robot, sim = self.data, self.robot, self.sim
        R_world_base = d.xmat[robot.pelvis_body].reshape(3, 3).copy()
        p_world_base = d.xpos[robot.pelvis_body].copy()
        yaw_base = _yaw(R_world_base)
        gravity_in_base = R_world_base.T @ np.array([0.0, 0.0, -1.0])
        v_world_base = d.qvel[robot.root_dof : robot.root_dof + 3].copy()
        linvel_in_base = R_world_base.T @ v_world_base
        gyro = robot.sensor_data(d, GYRO_SENSOR)
        q = d.qpos[robot.joint_qpos].copy()
        dq = d.qvel[robot.joint_dof].copy()

        code = self._support_code()
        soles = self._sole_poses()
        if code == 1:
            origin, yaw_support = soles["left"]
        elif code == 2:
            origin, yaw_support = soles["right"]
        else:
            origin = 0.5 * (soles["left"][0] + soles["right"][0])
            yaw_support = math.atan2(
                math.sin(soles["left"][1]) + math.sin(soles["right"][1]),
                math.cos(soles["left"][1]) + math.cos(soles["right"][1]),
            )
        R_support = _rot_z(yaw_support)
        com = robot.sensor_data(d, COM_SENSOR)
        com_in_support = R_support.T @ (com - origin)
        meas = sim.sensors.measure(d)
        zmp_in_support = np.zeros(2)
        if meas.zmp_contact is not None:
            zmp_in_support = R_support[:2, :2].T @ (meas.zmp_contact - origin[:2])
        contact = np.array([float(meas.feet[side].in_contact) for side in SIDES])

        touchdown = sim.planner.next_touchdown_s
        phase = 0.0
        if touchdown is not None:
            phase = float(np.clip(1.0 - (touchdown - sim.time_s) / sim.walk.step_s, 0.0, 1.0))
        gait_phase = np.array([math.sin(2 * math.pi * phase), math.cos(2 * math.pi * phase)])
        support = np.zeros(3)
        support[code] = 1.0
        command = action_from_command(self._command, sim.limits)

        footsteps = self._footsteps_in_base(p_world_base, yaw_base)
        obs = np.concatenate(
            [
                gravity_in_base,
                linvel_in_base,
                gyro,
                q,
                dq,
                com_in_support,
                zmp_in_support,
                contact,
                gait_phase,
                support,
                command,
                footsteps,
                self._target,
            ]
        ).astype(np.float32)
        if not np.all(np.isfinite(obs)):
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        return obs

    def _footsteps_in_base(self, p_world_base: np.ndarray, yaw_base: float) -> np.ndarray:
        """Next planned footsteps (x, y, yaw) in the pelvis heading frame, (9,)."""
        planner = self.sim.planner
        steps = [
            (p.step.side, p.step.x_m, p.step.y_m, p.step.yaw_rad)
            for p in planner.pattern.schedule.steps[:HORIZON_STEPS]
        ]
        latest = {
            "left": (planner.left.x_m, planner.left.y_m, planner.left.yaw_rad),
            "right": (planner.right.x_m, planner.right.y_m, planner.right.yaw_rad),
        }
        for planned_side, x, y, yaw in steps:
            latest[planned_side] = (x, y, yaw)
        side: Side = other_side(steps[-1][0]) if steps else self.sim.walk.first_swing
        while len(steps) < HORIZON_STEPS:
            steps.append((side, *latest[side]))
            side = other_side(side)
        c, s = math.cos(yaw_base), math.sin(yaw_base)
        out = np.zeros(3 * HORIZON_STEPS)
        for i, (_, x, y, yaw) in enumerate(steps):
            dx, dy = x - p_world_base[0], y - p_world_base[1]
            out[3 * i : 3 * i + 3] = (c * dx + s * dy, -s * dx + c * dy, _wrap(yaw - yaw_base))
        return out

    # ------------------------------------------------------------------ logging
    def _scenario_text(self) -> str:
        target = [float(v) for v in self._target]
        return "\n".join(
            [
                "# gymnasium episode of walker/HRP2LWalk-v0",
                "[env]",
                f'action_mode = "{self._action_mode}"',
                f"decision_period_s = {self._decision_period_s:g}",
                f"residual_scale_rad = {self._residual_scale_rad:g}",
                f"target_velocity = {json.dumps(target)}",
                f"stabilizer = {str(self._stabilizer).lower()}",
                f"reset_noise_scale = {self._reset_noise_scale:g}",
                f"episode = {self._episode}",
                "",
            ]
        )

    def _open_log(self) -> None:
        """A new episode: its log (when logging) hears every period from the episode."""
        self.episode = Episode(self.sim)
        if self._log_dir is None:
            return
        self._log = EpisodeLog(
            self._log_dir / f"episode_{self._episode:04d}.mcap",
            self.robot,
            self.sim.data,
            self._scenario_text(),
        )
        self.episode.recorders.append(self._log)
        target = f"target_velocity = {self._target.tolist()}"
        self._log.start(self.sim.time_s, target, self.sim.planner.pattern)

    def _end_episode(self, reason: EndReason) -> None:
        """End the running episode (reset or close) and close its log."""
        episode = getattr(self, "episode", None)  # None when __init__ failed early
        if episode is not None and episode.end is None:
            episode.finish(reason)
        self._close_log()

    def _close_log(self) -> None:
        if getattr(self, "_log", None) is not None:
            assert self._log is not None
            self._log.close()
            self._log = None
