"""The episode log: one MCAP file per episode, written the same way by every driver.

:class:`EpisodeLog` is an :class:`~walker.control.episode.EpisodeRecorder`: ``walker
run``, the gym env and sweeps hand it to their :class:`~walker.control.episode.Episode`
and it writes the run metadata, the robot's geometry (again every second, so that a
viewer that seeks still finds it), the commands, the pushes, every regeneration's
footsteps, the state and joints of every control period, the body poses and markers,
and the end. Its times never run backwards: an end stamped before the last period
logged (the gym env's reset zeroes the clock before the episode is ended) is logged
at the end of that period. This is the one place where the loop's typed records
become log messages (see ``logs/README.md`` for the channels, field by field).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import numpy as np

import walker
from walker.control.episode import Push
from walker.control.records import ControlPeriod, EndReason, EpisodeEnd
from walker.logs.scene import (
    FrameTransformsBuffer,
    marker_entities,
    robot_bodies,
    robot_entities,
    robot_geoms,
    stamp,
    terrain_entity,
)
from walker.logs.writer import McapLogWriter
from walker.model import SIDES, RobotModel
from walker.planning.footsteps import StepClip, WalkParameters
from walker.planning.geometry import support_polygon
from walker.planning.online import Regeneration
from walker.planning.pattern import Pattern
from walker.planning.schedule import PlannedStep

TF_EVERY = 4
"""Log ``/tf`` every this many control periods (50 Hz at 5 ms)."""
MARKERS_EVERY = 20
"""Log the footstep, ZMP, CoM and support markers on ``/markers`` every this many
periods (10 Hz)."""
BATCH_PERIODS = 20
"""Encode the control periods this many at a time (0.1 s at 5 ms): see
:meth:`EpisodeLog.period`. A process killed outright loses these besides the
writer's unfinished chunk."""
ROBOT_EVERY = 200
"""Log the robot's geometry on ``/robot`` every this many periods (1 s), besides the
start: a viewer that seeks shows the robot again within a second."""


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


def describe_clip(clip: StepClip) -> str:
    """The detail of a ``clip`` event: why the next step was clipped, and to what."""
    return (
        f"{clip.reason}: requested {describe_command(clip.requested)}, "
        f"applied {describe_command(clip.applied)}"
    )


def describe_push(push: Push) -> str:
    """The detail of a ``push`` event."""
    force = ", ".join(f"{f:g}" for f in push.force_n)
    return f"{push.body} [{force}] N for {push.duration_s:g} s"


def step_timing_detail(regeneration: Regeneration) -> str | None:
    """The ``step_timing`` event of a regeneration: the step that landed came down
    earlier than planned (push recovery), or the weight waited for it, still in the air
    at its touchdown; ``None`` for neither."""
    r, landed = regeneration, regeneration.landed
    if landed is None:
        return None
    if r.planned_touchdown_s is not None:
        planned_s = r.planned_touchdown_s
        return (
            f"{landed.side} landed at {r.t_s:.3f} s instead of {planned_s:.3f} s "
            f"({planned_s - r.t_s:.3f} s early)"
        )
    if r.late_height_m is not None:
        height_mm = 1e3 * r.late_height_m
        late = f"{landed.side} still {height_mm:.0f} mm above its landing at {r.t_s:.3f} s"
        if r.lead_in_s is None:
            return f"{late}: the walk stops from the measured state"
        return f"{late}: the weight waits {r.lead_in_s:.2f} s"
    return None


def footstep_records(planned: Sequence[PlannedStep]) -> list[dict[str, Any]]:
    """Planned steps as ``/walker/footsteps`` entries."""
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


def _xy_or_none(value: Any) -> list[float] | None:
    return None if value is None else value.tolist()


def measured_support_polygon(record: ControlPeriod, sole_size_m: Sequence[float]) -> Any:
    """Corners (m, world) of the support polygon of the soles measured in contact."""
    soles = [
        (float(sole.p_world_sole[0]), float(sole.p_world_sole[1]), float(sole.yaw_rad))
        for side, sole in record.soles.items()
        if record.in_contact(side)
    ]
    return support_polygon(soles, sole_size_m) if soles else []


def state_message(record: ControlPeriod) -> dict[str, Any]:
    """The ``/walker/state`` message of one control period (with ``touchdown``, side,
    ``early``/``late`` and Δt, in a period where a foot touched down off the plan)."""
    out: dict[str, Any] = {
        "t": record.t_s,
        "com": record.p_world_com.tolist(),
        "com_planned": record.p_world_com_planned.tolist(),
        "zmp_reference": record.zmp_reference_xy.tolist(),
        "zmp_planned": record.zmp_planned_xy.tolist(),
        "zmp_measured": _xy_or_none(record.zmp_measured_xy),
        "zmp_ft": _xy_or_none(record.zmp_ft_xy),
        "zmp_command": record.zmp_command_xy.tolist(),
        "dcm_error": record.dcm_error_xy.tolist(),
        "support": record.support.label,
        "contact": {side: record.in_contact(side) for side in SIDES},
        "feet": {
            side: {"pos": sole.p_world_sole.tolist(), "yaw": sole.yaw_rad}
            for side, sole in record.soles.items()
        },
        "pelvis": {
            "pos": record.p_world_pelvis.tolist(),
            "quat_wxyz": record.quat_wxyz_world_pelvis.tolist(),
        },
        "ik_error_m": record.ik_error_m,
        "feet_touching": record.feet_touching,
    }
    if record.touchdown is not None:  # only then: a flat walk's states stay as they were
        td = record.touchdown
        out["touchdown"] = {"side": td.side, "timing": td.timing.value, "dt_s": td.dt_s}
    return out


class EpisodeLog:
    """Writes one episode to an MCAP file.

    Args:
        path: The ``.mcap`` file (its directory must exist).
        robot: The model (geometry, body names, its hash and sole size for metadata).
        data: The simulation's data, whose body poses go to ``/tf``.
        scenario_text: What ran, as text (the scenario's TOML, or the env's settings).
        extra_metadata: More metadata entries (``scenario_path``, ``seed``, ...).

    Raises:
        LogError: The file cannot be created.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        robot: RobotModel,
        data: mujoco.MjData,
        scenario_text: str,
        extra_metadata: Mapping[str, str] | None = None,
    ) -> None:
        metadata = {
            "scenario": scenario_text,
            "version": walker.__version__,
            "model_sha256": robot.sha256,
            "robot": robot.name,
            "sole_size_m": json.dumps(list(robot.sole_size_m)),
            "wall_clock_start": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "wall_clock_start_unix_ns": str(time.time_ns()),
            "log_time": "simulation time since the episode start",
            **(extra_metadata or {}),
        }
        self.writer = McapLogWriter(path, metadata)
        self.path = self.writer.path
        self.robot = robot
        self._data = data
        self.bodies = robot_bodies(robot)
        self.joint_names = robot.joint_names
        self._feet_touching = False
        self.body_names = [robot.model.body(b).name for b in self.bodies]
        self._tf = FrameTransformsBuffer("world", self.body_names)
        self.geoms = robot_geoms(robot)
        self._terrain = terrain_entity(robot)
        self._periods = 0
        self._pending: list[tuple[ControlPeriod, tuple[np.ndarray, np.ndarray] | None]] = []
        self._pattern: Pattern | None = None
        self._t_latest_s = 0.0

    def start(self, t_s: float, name: str, pattern: Pattern) -> None:
        """The robot's geometry, the ``start`` event and the initial footstep plan."""
        self._write_pending()
        self._pattern = pattern
        self._t_latest_s = float(t_s)
        self.writer.robot(t_s, self._robot_entities(t_s))
        self.writer.event(t_s, "start", name)
        self.writer.footsteps(t_s, footstep_records(pattern.schedule.steps), pattern.solve_ms)

    # ------------------------------------------------------------------ EpisodeRecorder
    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """Log a ``command`` event."""
        self._write_pending()
        self.writer.event(t_s, "command", describe_command(command))

    def push(self, t_s: float, push: Push) -> None:
        """Log a ``push`` event."""
        self._write_pending()
        self.writer.event(t_s, "push", describe_push(push))

    def period(self, record: ControlPeriod) -> None:
        """Log a control period: state and joints, and regeneration, poses and markers.

        Periods are encoded :data:`BATCH_PERIODS` at a time (and before any event or
        the close), in order, so the file is the same as one written period by period:
        the encoding runs in one stretch instead of between the controller's stages,
        which keeps both in the processor's caches. What the period reads from the
        live simulation (its clock, the body poses of ``/tf``) is taken now.
        """
        # The period ends at the simulation's clock now (unless MuJoCo reset it).
        self._t_latest_s = max(self._t_latest_s, record.t_s, float(self._data.time))
        poses = None
        if (self._periods + len(self._pending)) % TF_EVERY == 0:
            d = self._data
            poses = (d.xpos[self.bodies], d.xquat[self.bodies])  # copies (indexed)
        self._pending.append((record, poses))
        if len(self._pending) >= BATCH_PERIODS:
            self._write_pending()

    def _write_pending(self) -> None:
        """Encode the periods held back, in order."""
        pending, self._pending = self._pending, []
        for record, poses in pending:
            self._write_period(record, poses)

    def _write_period(
        self, record: ControlPeriod, poses: tuple[np.ndarray, np.ndarray] | None
    ) -> None:
        w, t = self.writer, record.t_s
        w.state(state_message(record))
        if record.feet_touching and not self._feet_touching:
            w.event(t, "foot_contact", "the soles touch each other")
        self._feet_touching = record.feet_touching
        if record.touchdown is not None:
            w.event(t, "touchdown", record.touchdown.describe())
        w.joints(t, self.joint_names, record.q_rad, record.q_ref_rad, record.tau_nm)
        regeneration = record.regeneration
        if regeneration is not None:
            self._pattern = regeneration.pattern
            steps = footstep_records(regeneration.pattern.schedule.steps)
            w.footsteps(regeneration.t_s, steps, regeneration.total_ms)
            for clip in regeneration.clips:
                w.event(regeneration.t_s, "clip", describe_clip(clip))
            timing = step_timing_detail(regeneration)
            if timing is not None:
                w.event(regeneration.t_s, "step_timing", timing)
            w.event(
                regeneration.t_s,
                "regenerate",
                f"{len(steps)} steps in {regeneration.total_ms:.1f} ms",
            )
        if poses is not None:
            w.transforms_message(t, self._tf.fill(t, *poses))
        if self._periods % MARKERS_EVERY == 0:
            self._markers(record)
        if self._periods % ROBOT_EVERY == 0 and self._periods > 0:
            w.robot(t, self._robot_entities(t))
        self._periods += 1

    def end(self, end: EpisodeEnd) -> None:
        """Log the end: a ``fall`` or ``divergence`` event when so, then ``end``.

        Stamped at ``end.t_s``, or at the end of the last period logged when that is
        later (a clock reset before the episode was ended).
        """
        self._write_pending()
        t_s = max(float(end.t_s), self._t_latest_s)
        if end.reason in (EndReason.FALL, EndReason.DIVERGENCE):
            self.writer.event(t_s, end.reason.value, end.detail)
        detail = end.reason.value
        if end.reason is EndReason.ERROR:
            detail = f"error: {end.detail}"
        self.writer.event(t_s, "end", detail)

    # ------------------------------------------------------------------ helpers
    def _robot_entities(self, t: float) -> list[Any]:
        """The robot's entities, and the terrain's where it is not flat (on the same
        topic, re-sent with them so that a viewer that seeks finds it)."""
        entities = robot_entities(self.geoms, t)
        if self._terrain is not None:
            self._terrain.timestamp.CopyFrom(stamp(t))
            entities.append(self._terrain)
        return entities

    def _markers(self, record: ControlPeriod) -> None:
        assert self._pattern is not None
        upcoming = [
            {"side": p.step.side, "x": p.step.x_m, "y": p.step.y_m, "yaw": p.step.yaw_rad}
            for p in self._pattern.schedule.steps
            if p.t_touchdown_s > record.t_s
        ]
        entities = marker_entities(
            record.t_s,
            upcoming,
            record.zmp_planned_xy,
            record.zmp_measured_xy,
            record.p_world_com,
            measured_support_polygon(record, self.robot.sole_size_m),
            self.robot.sole_size_m,
        )
        self.writer.markers(record.t_s, entities)

    def close(self) -> None:
        """Write the periods held back, the summary and the footer; idempotent."""
        if not self.writer.closed:
            self._write_pending()
        self.writer.close()
