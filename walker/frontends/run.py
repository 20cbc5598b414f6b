"""``walker run``: one scenario through the closed loop, logged to MCAP and scored.

:func:`run_scenario` builds a :class:`~walker.control.simulation.WalkingSimulation` from a
:class:`~walker.scenario.Scenario`, feeds it the joystick timeline and the pushes one
control period at a time, logs every period, and returns a :class:`RunResult`: the run
metrics (the same :func:`~walker.metrics.compute_metrics` that ``walker report`` runs on
the log) checked against the scenario's expectations.

How a run ends is its *end reason*, logged as the detail of the last ``end`` event:

=================  ==================================================================
``completed``      the simulated time reached ``duration_s``
``fall``           the pelvis dropped or tilted past the fall limits
``divergence``     MuJoCo raised a warning, or the state became NaN
``sigint``         SIGINT (Ctrl-C) arrived; the run stops at the next control period
``sigterm``        SIGTERM arrived; likewise
``error: <msg>``   an exception escaped the loop (it is re-raised after logging)
=================  ==================================================================

Whatever ends the run, the log is closed, so it always has its summary and footer.
"""

from __future__ import annotations

import json
import math
import os
import signal
import statistics
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

import mujoco
import numpy as np

import walker
from walker.errors import ConfigError, LogError, ModelError, ScenarioError, WalkerError
from walker.logs.mcap_log import McapLogWriter, marker_entities, robot_entities
from walker.metrics import compute_metrics
from walker.model import JOINT_NAMES, RobotModel
from walker.control.multibody import MultibodyZmp
from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    Footstep,
    StepLimits,
    WalkParameters,
    plan_footsteps,
    stance_footsteps,
)
from walker.planning.online import OnlinePlanner, Regeneration
from walker.planning.pattern import Pattern, StartConstrainedSolver, solve_pattern
from walker.planning.schedule import (
    SampledSchedule,
    Schedule,
    build_schedule,
    midpoint,
    sample_schedule,
)
from walker.scenario import Scenario, command_at
from walker.control.simulation import WalkingSimulation
from walker.control.stabilizer import StabilizerGains

TF_EVERY = 4
"""Log ``/tf`` every this many control periods (50 Hz at 5 ms)."""
MARKERS_EVERY = 20
"""Log the footstep, ZMP and CoM markers on ``/scene`` every this many periods (10 Hz)."""
VIDEO_FPS = 30
VIDEO_SIZE = (480, 640)  # height, width in pixels
VIDEO_CAMERA = {"distance": 2.5, "azimuth": 140.0, "elevation": -15.0}
VIDEO_DEPENDENCY_MESSAGE = (
    "--video needs imageio and imageio-ffmpeg: pip install imageio imageio-ffmpeg"
)

_SIGNAL_REASONS = {signal.SIGINT: "sigint", signal.SIGTERM: "sigterm"}
_VISUAL_GROUP = 2  # the MJCF's "visual" default class (Menagerie convention)


@dataclass(frozen=True)
class ExpectationResult:
    """One checked expectation.

    Attributes:
        name: The ``[expect]`` key (``no_fall``, ``zmp_error_rms_mm_max``, ...).
        value: The run's value (NaN when the run gave nothing to measure).
        limit: The limit from the scenario.
        passed: Whether the value meets the limit.
    """

    name: str
    value: float | bool
    limit: float | bool
    passed: bool


def _json_number(value: Any) -> Any:
    """NaN and infinities as ``None``, so that the result dumps as strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run; :meth:`as_dict` is what ``walker run --json`` prints.

    Attributes:
        scenario: The scenario's name.
        passed: All expectations met, no fall, and the run completed.
        fell: The robot fell (a ``fall`` event was logged).
        end_reason: See the module docstring.
        sim_time_s: Time of the last logged state, s.
        wall_time_s: Wall-clock time of the simulation loop, s.
        zmp_error_rms_mm: RMS of |measured - planned ZMP|, mm.
        zmp_error_max_mm: Max of |measured - planned ZMP|, mm.
        zmp_margin_min_mm: Least margin of the measured ZMP inside the support polygon, mm.
        ft_zmp_rms_mm: RMS of |F/T ZMP - contact ZMP|, mm.
        distance_m: Distance covered by the measured CoM, m.
        distance_planned_m: Distance covered by the planned CoM, m.
        distance_error_ratio: Relative error of the distance covered.
        steps: Footsteps that landed.
        max_step_offset_m: Largest capture-point step adjustment, m.
        ik_error_max_mm: Largest IK task error over the run, mm.
        regeneration_ms_median: Median wall time of a pattern regeneration, ms.
        log: The MCAP log written.
        expectations: The checked ``[expect]`` entries.
        stabilizer: Whether the stabilizer ran.
        warnings: MuJoCo warnings raised, by name.
    """

    scenario: str
    passed: bool
    fell: bool
    end_reason: str
    sim_time_s: float
    wall_time_s: float
    zmp_error_rms_mm: float
    zmp_error_max_mm: float
    zmp_margin_min_mm: float
    ft_zmp_rms_mm: float
    distance_m: float
    distance_planned_m: float
    distance_error_ratio: float
    steps: int
    max_step_offset_m: float
    ik_error_max_mm: float
    regeneration_ms_median: float
    log: str
    expectations: tuple[ExpectationResult, ...] = ()
    stabilizer: bool = True
    warnings: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values; NaN becomes ``None``."""
        out = {k: _json_number(v) for k, v in asdict(self).items() if k != "expectations"}
        out["expectations"] = [
            {k: _json_number(v) for k, v in asdict(e).items()} for e in self.expectations
        ]
        return out


# ------------------------------------------------------------------------------ setup


def home_com_height_m(robot: RobotModel) -> float:
    """Height of the CoM at the ``home`` keyframe, m (the default cart height)."""
    return robot.home_com_height_m


def walk_config(scenario: Scenario, robot: RobotModel) -> WalkConfig:
    """The planner's :class:`WalkConfig` from the scenario's ``[walk]`` table."""
    walk = scenario.walk
    com_height_m = walk.com_height_m
    if com_height_m is None:
        com_height_m = home_com_height_m(robot)
    return WalkConfig(
        com_height_m=com_height_m,
        single_support_s=walk.single_support_s,
        double_support_s=walk.double_support_s,
        initial_double_support_s=walk.initial_double_support_s,
        step_height_m=walk.step_height_m,
    )


def stabilizer_gains(scenario: Scenario, enabled: bool | None = None) -> StabilizerGains:
    """The stabilizer gains of the scenario; ``enabled=False`` forces it off."""
    s = scenario.stabilizer
    on = s.enabled if enabled is None else (s.enabled and enabled)
    return StabilizerGains(
        enabled=on,
        dcm_gain=s.dcm_gain,
        ankle_damping=s.ankle_damping,
        step_adjustment=s.step_adjustment,
    )


def default_log_path(scenario: Scenario) -> Path:
    """``logs/<scenario name>.mcap`` under the current directory (``logs/`` is created)."""
    directory = Path.cwd() / "logs"
    try:
        directory.mkdir(exist_ok=True)
    except OSError as exc:
        raise LogError(f"{directory}: cannot create the log directory ({exc.strerror})") from exc
    return Path("logs") / f"{scenario.name}.mcap"


def check_output_path(path: Path, what: str = "log") -> None:
    """Raise unless ``path`` can be created or overwritten.

    Args:
        path: The file to write.
        what: ``"log"``, ``"video"`` or ``"plot"``, for the message.

    Raises:
        LogError: For a log path: it is a directory, its directory is missing, or
            either is not writable.
        WalkerError: The same for any other output.
    """
    error = LogError if what == "log" else WalkerError
    if path.is_dir():
        raise error(f"{path}: is a directory; expected a {what} file path")
    directory = path.parent
    if directory.exists() and not directory.is_dir():
        raise error(f"{path}: {directory} is not a directory")
    if not directory.is_dir():
        raise error(f"{path}: {what} directory {directory} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise error(f"{path}: {what} file is not writable")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise error(f"{path}: {what} directory {directory} is not writable")


def _push_bodies(scenario: Scenario, robot: RobotModel) -> list[int]:
    ids = []
    for i, push in enumerate(scenario.pushes):
        body_id = mujoco.mj_name2id(robot.model, mujoco.mjtObj.mjOBJ_BODY, push.body)
        if body_id < 0:
            raise ScenarioError(
                scenario.path, f"push[{i}].body", f"no body {push.body!r} in the model"
            )
        ids.append(body_id)
    return ids


def robot_bodies(robot: RobotModel) -> list[int]:
    """Ids of the bodies in the robot's kinematic tree (the pelvis and below)."""
    m = robot.model
    root = int(m.body_rootid[robot.pelvis_body])
    return [b for b in range(1, m.nbody) if int(m.body_rootid[b]) == root]


def robot_geoms(robot: RobotModel) -> list[dict[str, Any]]:
    """The robot's visual geoms as :func:`~walker.logs.mcap_log.robot_entities` records.

    Geoms of the ``visual`` group (2) when the model has any, else every geom of the
    robot; planes (the floor) are never included.
    """
    m = robot.model
    bodies = set(robot_bodies(robot))
    geoms = [
        g
        for g in range(m.ngeom)
        if int(m.geom_bodyid[g]) in bodies and m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE
    ]
    visual = [g for g in geoms if int(m.geom_group[g]) == _VISUAL_GROUP]
    out = []
    for g in visual or geoms:
        out.append(
            {
                "body_name": m.body(int(m.geom_bodyid[g])).name,
                "type": mujoco.mjtGeom(int(m.geom_type[g])).name.removeprefix("mjGEOM_").lower(),
                "size": m.geom_size[g].tolist(),
                "pos": m.geom_pos[g].tolist(),
                "quat_wxyz": m.geom_quat[g].tolist(),
                "rgba": m.geom_rgba[g].tolist(),
            }
        )
    return out


def _finite(sim: WalkingSimulation, record: Any) -> bool:
    """The physics state, the servo references, the measured CoM and the plan are finite.

    Everything in the state record derives from these (a recursive scan of the record
    cost 4 % of the loop).
    """
    data = sim.data
    return bool(
        np.isfinite(data.qpos).all()
        and np.isfinite(data.qvel).all()
        and np.isfinite(record.q_ref).all()
        and np.isfinite(record.state["com"]).all()
        and np.isfinite(record.state["zmp_planned"]).all()
        and np.isfinite(record.state["com_planned"]).all()
    )


def describe_command(command: WalkParameters | None) -> str:
    """The detail of a ``command`` event."""
    if command is None:
        return "stand"
    if command.stop:
        return "stop"
    return (
        f"sx={command.sx_m:g} m sy={command.sy_m:g} m "
        f"stheta={math.degrees(command.stheta_rad):g} deg"
    )


def _footstep_records(regeneration: Regeneration) -> list[dict[str, Any]]:
    return footstep_records(regeneration.pattern.schedule.steps)


def footstep_records(planned: Any) -> list[dict[str, Any]]:
    """Planned steps (``PlannedStep``) as ``/walker/footsteps`` entries."""
    return [
        {
            "side": p.step.side,
            "x": p.step.x_m,
            "y": p.step.y_m,
            "yaw": p.step.yaw_rad,
            "t_touchdown": p.t_touchdown_s,
        }
        for p in planned
    ]


@contextmanager
def _signal_flag() -> Iterator[dict[str, str | None]]:
    """Catch SIGINT and SIGTERM while the block runs; the flag names the signal.

    Handlers can only be installed from the main thread; elsewhere the block runs with
    the process's handlers unchanged.
    """
    flag: dict[str, str | None] = {"reason": None}

    def handler(signum: int, frame: FrameType | None) -> None:
        flag["reason"] = _SIGNAL_REASONS.get(signal.Signals(signum), "sigint")

    previous: dict[signal.Signals, Any] = {}
    try:
        for sig in _SIGNAL_REASONS:
            previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread
        pass
    try:
        yield flag
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextmanager
def _mujoco_warning_messages() -> Iterator[list[str]]:
    """Collect MuJoCo's warning texts while the block runs, instead of printing them.

    By default MuJoCo prints a warning to stderr and appends it to ``MUJOCO_LOG.TXT``
    in the current directory; a run logs it as its ``divergence`` event instead. The
    handler is process-wide, so the previous one is restored afterwards.
    """
    messages: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: messages.append(" ".join(str(text).split())))
    try:
        yield messages
    finally:
        mujoco.set_mju_user_warning(previous)


class _VideoRecorder:
    """Offscreen frames at :data:`VIDEO_FPS` of simulated time, tracking the pelvis."""

    def __init__(self, path: Path, robot: RobotModel, data: mujoco.MjData) -> None:
        try:
            import imageio.v2 as imageio
            import imageio_ffmpeg  # noqa: F401  (the writer's backend)
        except ImportError as exc:
            raise WalkerError(VIDEO_DEPENDENCY_MESSAGE) from exc
        self.robot = robot
        self.data = data
        height, width = VIDEO_SIZE
        try:
            self.renderer = mujoco.Renderer(robot.model, height, width)
        except Exception as exc:  # no GL context: EGL/OSMesa missing or MUJOCO_GL unset
            message = " ".join(str(exc).split())
            raise WalkerError(
                f"--video cannot render offscreen ({message}); set MUJOCO_GL=egl or "
                "MUJOCO_GL=osmesa"
            ) from exc
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = VIDEO_CAMERA["distance"]
        self.camera.azimuth = VIDEO_CAMERA["azimuth"]
        self.camera.elevation = VIDEO_CAMERA["elevation"]
        self.writer = imageio.get_writer(str(path), fps=VIDEO_FPS, codec="libx264", quality=7)
        self.next_frame_s = 0.0
        self.frames = 0

    def maybe_capture(self, t_s: float) -> None:
        """Render a frame if simulated time has reached the next frame time."""
        if t_s + 1e-9 < self.next_frame_s:
            return
        self.camera.lookat[:] = self.data.xpos[self.robot.pelvis_body]
        self.renderer.update_scene(self.data, camera=self.camera)
        self.writer.append_data(self.renderer.render())
        self.frames += 1
        self.next_frame_s = self.frames / VIDEO_FPS

    def close(self) -> None:
        try:
            self.writer.close()
        finally:
            self.renderer.close()


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan


@dataclass
class _Tally:
    """What the loop accumulates for the result."""

    states: list[dict[str, Any]] = field(default_factory=list)
    regeneration_ms: list[float] = field(default_factory=list)
    steps: int = 0
    max_step_offset_m: float = 0.0
    ik_error_max_m: float = 0.0
    end_reason: str = "completed"
    fell: bool = False
    end_s: float = 0.0  # simulated time at which the run ended


class _Loop:
    """The control loop of one run: commands and pushes in, log records out."""

    def __init__(
        self,
        scenario: Scenario,
        sim: WalkingSimulation,
        log: McapLogWriter,
        push_bodies: list[int],
        recorder: _VideoRecorder | None,
        bar: Any,
    ) -> None:
        self.scenario = scenario
        self.sim = sim
        self.log = log
        self.push_bodies = push_bodies
        self.recorder = recorder
        self.bar = bar
        self.robot = sim.robot
        self.bodies = robot_bodies(sim.robot)
        self.body_names = [sim.model.body(b).name for b in self.bodies]
        self.tally = _Tally()
        self.pushing = [False] * len(scenario.pushes)

    def _apply_pushes(self, t: float) -> None:
        """Set ``xfrc_applied`` for the pushes active at ``t``; pushes on one body add."""
        xfrc = self.sim.data.xfrc_applied
        for body in self.push_bodies:
            xfrc[body, :3] = 0.0
        for i, (push, body) in enumerate(zip(self.scenario.pushes, self.push_bodies, strict=True)):
            active = push.t_s <= t + 1e-9 < push.t_s + push.duration_s
            if active and not self.pushing[i]:
                force = ", ".join(f"{f:g}" for f in push.force_n)
                self.log.event(t, "push", f"{push.body} [{force}] N for {push.duration_s:g} s")
            if active:
                xfrc[body, :3] += push.force_n
            self.pushing[i] = active

    def _log_scene(self, t: float, state: dict[str, Any]) -> None:
        pattern = self.sim.planner.pattern
        upcoming = [
            {"side": p.step.side, "x": p.step.x_m, "y": p.step.y_m, "yaw": p.step.yaw_rad}
            for p in pattern.schedule.steps
            if p.t_touchdown_s > t
        ]
        entities = marker_entities(
            t, upcoming, state["zmp_measured"], state["com"], self.robot.sole_size_m
        )
        self.log.scene(t, entities)

    def _log_tf(self, t: float) -> None:
        d = self.sim.data
        self.log.transforms(
            t,
            (
                ("world", name, d.xpos[b], d.xquat[b])
                for b, name in zip(self.bodies, self.body_names, strict=True)
            ),
        )

    def run(self, flag: dict[str, str | None], mujoco_messages: list[str]) -> _Tally:
        """Step until the scenario's duration, a fall, a divergence or a signal.

        Args:
            flag: Set by the signal handler; its ``reason`` ends the loop.
            mujoco_messages: MuJoCo's warning texts, collected while the loop runs.
        """
        sim, log, tally, scenario = self.sim, self.log, self.tally, self.scenario
        dt = sim.loop.control_dt_s
        n_periods = int(math.ceil(scenario.duration_s / dt - 1e-9))
        last_command: WalkParameters | None = None
        for k in range(n_periods):
            if flag["reason"] is not None:
                tally.end_reason = flag["reason"]
                return tally
            t = sim.time_s
            tally.end_s = t
            command = command_at(scenario, t)
            if command != last_command:
                log.event(t, "command", describe_command(command))
                last_command = command
            self._apply_pushes(t)
            if self.recorder is not None:
                self.recorder.maybe_capture(t)
            record = sim.step(command)
            tally.end_s = sim.time_s
            state = record.state
            if not _finite(sim, record):
                log.event(t, "divergence", "the state became NaN")
                tally.end_reason = "divergence"
                return tally
            log.state(state)
            log.joints(t, JOINT_NAMES, record.q, record.q_ref, record.tau)
            tally.states.append(state)
            tally.ik_error_max_m = max(tally.ik_error_max_m, float(state.get("ik_error_m", 0.0)))
            regeneration = record.regeneration
            if regeneration is not None:
                steps = _footstep_records(regeneration)
                log.footsteps(regeneration.t_s, steps, regeneration.total_ms)
                log.event(
                    regeneration.t_s,
                    "regenerate",
                    f"{len(steps)} steps in {regeneration.total_ms:.1f} ms",
                )
                tally.regeneration_ms.append(regeneration.total_ms)
                if regeneration.landed is not None:
                    tally.steps += 1
                offset = float(np.linalg.norm(regeneration.step_offset_xy))
                tally.max_step_offset_m = max(tally.max_step_offset_m, offset)
            if k % TF_EVERY == 0:
                self._log_tf(t)
            if k % MARKERS_EVERY == 0:
                self._log_scene(t, state)
            if self.bar is not None and k % MARKERS_EVERY == 0:
                self.bar.update(min(sim.time_s, scenario.duration_s) - self.bar.n)
            warnings = sim.warnings()
            if warnings:
                detail = ", ".join(f"{name} x{count}" for name, count in warnings.items())
                if mujoco_messages:
                    detail += f" ({mujoco_messages[0]})"
                # MuJoCo resets a simulation whose state blew up, its clock included:
                # the run ended one control period after this period's start.
                tally.end_s = t + dt
                log.event(tally.end_s, "divergence", f"MuJoCo warnings: {detail}")
                tally.end_reason = "divergence"
                return tally
            if sim.fell:
                reason = sim.fall_reason or "fell"
                if reason.startswith("divergence"):
                    log.event(sim.time_s, "divergence", reason)
                    tally.end_reason = "divergence"
                else:
                    log.event(sim.time_s, "fall", reason)
                    tally.end_reason = "fall"
                    tally.fell = True
                return tally
        return tally


# ------------------------------------------------------------------------------ run


def run_scenario(
    scenario: Scenario,
    *,
    robot: RobotModel | None = None,
    log_path: str | os.PathLike[str] | None = None,
    stabilizer: bool | None = None,
    progress: bool = False,
    video_path: str | os.PathLike[str] | None = None,
) -> RunResult:
    """Simulate a scenario, log it, and check it against its expectations.

    Args:
        scenario: The scenario to run.
        robot: The compiled model; loaded from the default scene when ``None``.
        log_path: The MCAP file to write; ``logs/<scenario name>.mcap`` when ``None``.
        stabilizer: ``False`` forces the stabilizer off; ``None`` or ``True`` keeps the
            scenario's setting.
        progress: Show a tqdm bar over simulated time on stderr.
        video_path: Also render an MP4 (640x480, 30 fps) to this file; needs imageio,
            imageio-ffmpeg and an offscreen GL (``MUJOCO_GL=egl`` or ``osmesa``).

    Returns:
        The run's result. A run that fell, diverged or was interrupted by SIGINT or
        SIGTERM returns normally, with ``passed`` false and its ``end_reason``.

    Raises:
        LogError: The log (or video) path cannot be written; raised before simulating.
        ScenarioError: A push names a body the model lacks.
        ModelError: The model's timestep does not divide the control period.
        WalkerError: ``video_path`` is given but imageio is missing or GL fails.
        Exception: Anything raised inside the loop, re-raised after the log got its
            ``end`` event (``error: <message>``) and was closed; a note on the
            exception names the log.
    """
    robot = robot if robot is not None else RobotModel()
    path = Path(log_path) if log_path is not None else default_log_path(scenario)
    check_output_path(path, "log")
    video = Path(video_path) if video_path is not None else None
    if video is not None:
        check_output_path(video, "video")
    push_bodies = _push_bodies(scenario, robot)

    gains = stabilizer_gains(scenario, stabilizer)
    try:
        sim = WalkingSimulation(
            robot,
            walk_config(scenario, robot),
            gains,
            first_swing=scenario.walk.first_swing,
            max_steps=scenario.walk.max_steps,
        )
    except ConfigError as exc:  # the model's timestep does not fit the control period
        raise ModelError(f"{robot.path}: {exc}") from exc
    metadata = {
        "scenario": scenario.text,
        "version": walker.__version__,
        "model_sha256": robot.sha256,
        "sole_size_m": json.dumps(list(robot.sole_size_m)),
        "scenario_path": str(scenario.path),
    }
    # The renderer first: without GL the run fails before any log is written.
    recorder = _VideoRecorder(video, robot, sim.data) if video is not None else None
    try:
        log = McapLogWriter(path, metadata)
    except BaseException:
        if recorder is not None:
            recorder.close()
        raise
    bar: Any = None
    wall_start = time.perf_counter()
    try:
        if progress:
            from tqdm import tqdm

            bar = tqdm(
                total=scenario.duration_s, unit="s", desc=scenario.name, leave=False,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s "
                "[{elapsed}<{remaining}]",
            )  # fmt: skip
        log.scene(0.0, robot_entities(robot_geoms(robot)))
        log.event(0.0, "start", scenario.name)
        initial = sim.planner.pattern
        log.footsteps(0.0, footstep_records(initial.schedule.steps), initial.solve_ms)
        loop = _Loop(scenario, sim, log, push_bodies, recorder, bar)
        with _signal_flag() as flag, _mujoco_warning_messages() as mujoco_messages:
            try:
                tally = loop.run(flag, mujoco_messages)
            except BaseException as exc:
                message = " ".join(str(exc).split()) or type(exc).__name__
                log.event(sim.time_s, "end", f"error: {message}")
                exc.add_note(f"log: {path} (closed; its last event is end, error: ...)")
                raise
        log.event(tally.end_s, "end", tally.end_reason)
    finally:
        wall_time_s = time.perf_counter() - wall_start
        if bar is not None:
            bar.close()
        try:
            if recorder is not None:
                recorder.close()
        finally:
            log.close()
    return _result(scenario, robot, sim, tally, path, gains.enabled, wall_time_s)


def _result(
    scenario: Scenario,
    robot: RobotModel,
    sim: WalkingSimulation,
    tally: _Tally,
    path: Path,
    stabilizer: bool,
    wall_time_s: float,
) -> RunResult:
    measured = compute_metrics(tally.states, robot.sole_size_m)
    # NaN stays NaN here (an expectation on a NaN metric fails); only JSON needs None.
    metrics: dict[str, Any] = {**asdict(measured), "fell": tally.fell}
    metrics["end_reason"] = tally.end_reason
    checked = []
    for expectation in scenario.expect:
        value, ok = expectation.check(metrics)
        checked.append(ExpectationResult(expectation.key, value, expectation.limit, ok))
    passed = all(e.passed for e in checked) and not tally.fell and tally.end_reason == "completed"

    return RunResult(
        scenario=scenario.name,
        passed=passed,
        fell=tally.fell,
        end_reason=tally.end_reason,
        sim_time_s=measured.sim_time_s,
        wall_time_s=wall_time_s,
        zmp_error_rms_mm=measured.zmp_error_rms_mm,
        zmp_error_max_mm=measured.zmp_error_max_mm,
        zmp_margin_min_mm=measured.zmp_margin_min_mm,
        ft_zmp_rms_mm=measured.ft_zmp_rms_mm,
        distance_m=measured.distance_m,
        distance_planned_m=measured.distance_planned_m,
        distance_error_ratio=measured.distance_error_ratio,
        steps=tally.steps,
        max_step_offset_m=tally.max_step_offset_m,
        ik_error_max_mm=1e3 * tally.ik_error_max_m,
        regeneration_ms_median=_median(tally.regeneration_ms),
        log=str(path),
        expectations=tuple(checked),
        stabilizer=stabilizer,
        warnings=sim.warnings(),
    )


# ------------------------------------------------------------------------------ plan

PLAN_CORRECTION_ITERATIONS = 3
CART_TABLE_REPEATS = 50


@dataclass(frozen=True)
class PlanResult:
    """The offline pattern of a scenario's command timeline (``walker plan``).

    Attributes:
        scenario: The scenario's name.
        duration_s: Planned time span, s.
        dt_s: Sampling period of the pattern, s.
        com_height_m: Cart height z_c, m.
        steps: Footsteps that landed before ``duration_s``.
        solve_ms: Median wall time of the cart-table CoM solve per regeneration, ms.
        regeneration_ms: Median wall time of a full three-step regeneration, multi-body
            correction included, ms (NaN when the scenario never plans three steps).
        cart_table_3steps_us: Median wall time of the CoM solve alone for a three-step
            horizon, µs.
        correction: ZMP error per correction iteration (0 = uncorrected) of the first
            three-step regeneration while walking.
        correction_all: ``{t, steps, correction}`` of every regeneration.
        footsteps: The landed footsteps, ``{side, x, y, yaw, t_touchdown}``.
        stance: The initial left and right soles, ``{side, x, y, yaw}``.
        adjustment_max_mm: Largest start adjustment of the ZMP over the executed parts.
        samples: The executed parts of the regenerations, stitched: arrays ``t`` (N,),
            ``zmp_reference``, ``zmp_planned``, ``com`` (cart), ``zmp_multibody_before``
            and ``zmp_multibody_after`` (the multi-body ZMP of the uncorrected and the
            corrected pattern), all (N, 2), ``left_foot`` and ``right_foot`` (N, 4: x,
            y, z, yaw) and ``support`` (N,: 0 double, 1 left, 2 right).
    """

    scenario: str
    duration_s: float
    dt_s: float
    com_height_m: float
    steps: int
    solve_ms: float
    regeneration_ms: float
    cart_table_3steps_us: float
    correction: tuple[dict[str, float], ...]
    correction_all: tuple[dict[str, Any], ...]
    footsteps: tuple[dict[str, Any], ...]
    stance: tuple[dict[str, Any], ...]
    adjustment_max_mm: float
    samples: dict[str, np.ndarray]

    def as_dict(self, samples: bool = True) -> dict[str, Any]:
        """Plain JSON-ready values (arrays as lists, NaN as ``None``).

        Args:
            samples: Include the stitched samples (the bulk of the output).
        """
        out: dict[str, Any] = {}
        for name in (
            "scenario", "duration_s", "dt_s", "com_height_m", "steps", "solve_ms",
            "regeneration_ms", "cart_table_3steps_us", "adjustment_max_mm",
        ):  # fmt: skip
            out[name] = _json_number(getattr(self, name))
        out["correction"] = [dict(c) for c in self.correction]
        out["correction_all"] = [dict(c) for c in self.correction_all]
        out["footsteps"] = [dict(s) for s in self.footsteps]
        out["stance"] = [dict(s) for s in self.stance]
        if samples:
            out["samples"] = {k: v.tolist() for k, v in self.samples.items()}
        return out


def home_stance(robot: RobotModel) -> tuple[Footstep, Footstep, np.ndarray]:
    """The soles and the CoM at the ``home`` keyframe.

    Returns:
        ``(left, right, com_xy)``: the soles side by side at their home distance around
        their midpoint, and the home CoM's x, y.
    """
    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    left_xy = data.site_xpos[robot.sole_site["left"]][:2]
    right_xy = data.site_xpos[robot.sole_site["right"]][:2]
    mid = 0.5 * (left_xy + right_xy)
    width = float(np.linalg.norm(left_xy - right_xy))
    left, right = stance_footsteps(x_m=float(mid[0]), y_m=float(mid[1]), width_m=width)
    return left, right, data.subtree_com[robot.pelvis_body][:2].copy()


def _grid_index(t_s: float, dt_s: float) -> int:
    """The first sample index at or after ``t_s``."""
    return int(math.ceil(t_s / dt_s - 1e-6))


def _cart_table_solve_us(
    schedule: Schedule, sampled: SampledSchedule, config: WalkConfig, com_xy: np.ndarray
) -> float:
    times = []
    for _ in range(CART_TABLE_REPEATS):
        start = time.perf_counter()
        solve_pattern(schedule, sampled, config, com_xy, com_xy)
        times.append(1e6 * (time.perf_counter() - start))
    return float(statistics.median(times))


def plan_scenario(scenario: Scenario, *, robot: RobotModel | None = None) -> PlanResult:
    """Generate a scenario's walking pattern offline, without physics.

    The planner starts from the model's home stance and follows the command timeline
    as the control loop would, but jumps from one regeneration instant to the next: at
    t = 0, then at every touchdown while walking, or, while standing, at the next
    command or when the standing horizon runs out. Every new pattern gets
    :data:`PLAN_CORRECTION_ITERATIONS` multi-body corrections on every sample. The part
    of each pattern that runs until the next regeneration is kept and stitched.

    Args:
        scenario: The scenario; only its walk settings and commands are used.
        robot: The compiled model; loaded from the default scene when ``None``.

    Returns:
        The stitched pattern, its timings and the correction record.
    """
    robot = robot if robot is not None else RobotModel()
    config = walk_config(scenario, robot)
    multibody = MultibodyZmp(robot, iterations=PLAN_CORRECTION_ITERATIONS, stride=1)
    multibody.set_com_height(config.com_height_m)
    left, right, com_xy = home_stance(robot)
    limits = StepLimits(stance_width_m=float(np.linalg.norm(left.xy - right.xy)))
    uncorrected: list[Pattern] = []

    def corrector(pattern: Pattern, solver: StartConstrainedSolver) -> Pattern:
        uncorrected.append(pattern)  # kept by reference: costs nothing inside the timing
        return multibody.correct(pattern, solver, report_final=True)

    planner = OnlinePlanner(
        config, limits, left, right, com_xy, scenario.walk.first_swing,
        scenario.walk.max_steps, corrector=corrector,
    )  # fmt: skip
    dt = config.dt_s
    end_index = _grid_index(scenario.duration_s, dt)
    command_times = [c.t_s for c in scenario.commands]
    parts: list[tuple[Regeneration, Pattern]] = []
    k = 0
    while k < end_index:
        t = k * dt
        regeneration = planner.regenerate(t, command_at(scenario, t))
        parts.append((regeneration, uncorrected[-1]))
        touchdown = planner.next_touchdown_s
        if touchdown is not None:
            t_next = touchdown
        else:
            later = [c for c in command_times if c > t + 1e-9]
            t_next = planner.pattern.t[-1] - 0.5 * config.tail_s
            if later:
                t_next = min(t_next, later[0])
        k = max(k + 1, _grid_index(t_next, dt))

    samples = _stitch(parts, multibody, dt, end_index)
    footsteps = tuple(
        {
            "side": r.landed.side,
            "x": r.landed.x_m,
            "y": r.landed.y_m,
            "yaw": r.landed.yaw_rad,
            "t_touchdown": r.t_s,
        }
        for r, _ in parts
        if r.landed is not None
    )
    full = [r for r, _ in parts if len(r.pattern.schedule.steps) == 3]
    walking = [r for r in full if r.landed is not None]
    first = walking[0] if walking else (full[0] if full else None)
    if first is not None:
        cart_us = _cart_table_solve_us(
            first.pattern.schedule, first.pattern.sampled, config, first.pattern.com[0]
        )
    else:
        support = right if scenario.walk.first_swing == "left" else left
        steps = plan_footsteps(support, [WalkParameters(sx_m=0.2)] * 3, limits)
        schedule = build_schedule(0.0, left, right, None, midpoint(left, right), steps, config)
        cart_us = _cart_table_solve_us(schedule, sample_schedule(schedule, config), config, com_xy)
    return PlanResult(
        scenario=scenario.name,
        duration_s=scenario.duration_s,
        dt_s=dt,
        com_height_m=config.com_height_m,
        steps=len(footsteps),
        solve_ms=_median([r.pattern.solve_ms for r, _ in parts]),
        regeneration_ms=_median([r.total_ms for r in full]),
        cart_table_3steps_us=cart_us,
        correction=tuple(first.pattern.correction) if first is not None else (),
        correction_all=tuple(
            {
                "t": r.t_s,
                "steps": len(r.pattern.schedule.steps),
                "correction": [dict(c) for c in r.pattern.correction],
            }
            for r, _ in parts
        ),
        footsteps=footsteps,
        stance=tuple(
            {"side": f.side, "x": f.x_m, "y": f.y_m, "yaw": f.yaw_rad} for f in (left, right)
        ),
        adjustment_max_mm=1e3 * float(np.max(np.linalg.norm(samples.pop("adjustment"), axis=1))),
        samples=samples,
    )


def _stitch(
    parts: list[tuple[Regeneration, Pattern]],
    multibody: MultibodyZmp,
    dt_s: float,
    end_index: int,
) -> dict[str, np.ndarray]:
    """Concatenate each regeneration's samples up to the next one (the last: to the end)."""
    chunks: dict[str, list[np.ndarray]] = {}
    for i, (regeneration, before) in enumerate(parts):
        pattern = regeneration.pattern
        k_start = _grid_index(regeneration.t_s, dt_s)
        k_stop = _grid_index(parts[i + 1][0].t_s, dt_s) if i + 1 < len(parts) else end_index + 1
        n = min(k_stop - k_start, len(pattern.t))
        s = pattern.sampled
        fields = {
            "t": pattern.t,
            "zmp_reference": s.zmp_reference,
            "zmp_planned": pattern.zmp_planned,
            "com": pattern.com,
            "zmp_multibody_before": multibody.evaluate(before),
            "zmp_multibody_after": multibody.evaluate(pattern),
            "left_foot": s.left_foot,
            "right_foot": s.right_foot,
            "support": s.support,
            "adjustment": pattern.zmp_adjustment,
        }
        for name, values in fields.items():
            chunks.setdefault(name, []).append(np.asarray(values)[:n])
    return {name: np.concatenate(values) for name, values in chunks.items()}
