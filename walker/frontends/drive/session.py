"""The headless core of ``walker drive``: events in; control periods, a log and a record out.

:class:`DriveSession` owns one *take* at a time: a fresh
:class:`~walker.control.simulation.WalkingSimulation` and
:class:`~walker.control.episode.Episode`, built exactly as ``walker run`` builds them
from the same scenario (:func:`~walker.frontends.run.simulation_for`), an
:class:`~walker.logs.episode_log.EpisodeLog` and, with a record path, a
:class:`~walker.frontends.drive.recorder.DriveRecorder`. :meth:`DriveSession.advance`
is one control period: the period's events through
:class:`~walker.frontends.drive.controls.DriveControls`, then one
:meth:`Episode.step <walker.control.episode.Episode.step>` under the command, unless
paused. The viewer and the tests call the very same method; only the viewer paces it
to the wall clock.

A reset to standing ends the take (``reset``) and starts the next, whose files get a
``-2``, ``-3``, ... suffix (``drive.mcap``, ``drive-2.mcap``). A take whose episode
ended (a fall) is closed at once, so its files are complete while the robot lies
there. :meth:`DriveSession.close` ends the take in progress (``closed``, ``sigint``,
``sigterm``) and writes its files: whatever stops the drive, the log is readable and
the record holds every command and push up to that moment.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

from walker.control.episode import Episode, Push, mujoco_warning_messages
from walker.control.records import ControlPeriod, EndReason, EpisodeEnd
from walker.control.simulation import WalkingSimulation
from walker.frontends.drive.bindings import Action
from walker.frontends.drive.controls import ControlSettings, DriveControls
from walker.frontends.drive.events import DriveEvent, EventSource
from walker.frontends.drive.recorder import PUSH_STAMP_DIGITS, DriveOrigin, DriveRecorder
from walker.frontends.run import episode_for, simulation_for
from walker.logs.episode_log import EpisodeLog
from walker.logs.reader import read_log
from walker.metrics import StateSeries, compute_metrics
from walker.model import RobotModel
from walker.scenario import Scenario, with_overrides

_PUSH_ANGLE_RAD = {
    Action.PUSH_FORWARD: 0.0,
    Action.PUSH_LEFT: 0.5 * math.pi,
    Action.PUSH_RIGHT: -0.5 * math.pi,
}
"""Direction of each push from the pelvis heading."""

RECORD_METRICS = ("zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm")
"""The figures a record's ``[expect]`` comments give."""


def take_path(path: Path, take: int) -> Path:
    """The file of take ``take``: ``path`` itself for the first, ``stem-K.suffix`` after."""
    return path if take == 1 else path.with_name(f"{path.stem}-{take}{path.suffix}")


@dataclass(frozen=True)
class TakeSummary:
    """A finished take.

    Attributes:
        take: Its number, from 1.
        end: How it ended.
        periods: Control periods stepped.
        commands: Commands recorded (0 without a record).
        pushes: Pushes made.
        log: Its MCAP log.
        record: Its scenario file, or ``None``.
    """

    take: int
    end: EpisodeEnd
    periods: int
    commands: int
    pushes: int
    log: Path
    record: Path | None

    def line(self) -> str:
        """One line for the terminal."""
        record = f", record: {self.record}" if self.record is not None else ""
        return (
            f"take {self.take}: {self.end.reason.value} at {self.end.t_s:.2f} s "
            f"({self.periods} periods, pushes: {self.pushes}), log: {self.log}{record}"
        )


class DriveSession:
    """A live drive's loop, without a window.

    Args:
        scenario: What sets the walk and the stabilizer (its commands and pushes are
            not used; the drive makes its own).
        robot: The compiled model.
        origin: The scenario's settings as the record writes them.
        log_path: The first take's MCAP log.
        record_path: The first take's scenario file, or ``None``.
        settings: Key increments, stick rates, push size.
        stabilizer: ``False`` forces the stabilizer off.

    Raises:
        ModelError: The model's timestep does not divide the control period.
        LogError: The log cannot be created.
    """

    def __init__(
        self,
        scenario: Scenario,
        robot: RobotModel,
        origin: DriveOrigin,
        log_path: Path,
        record_path: Path | None = None,
        settings: ControlSettings | None = None,
        stabilizer: bool | None = None,
    ) -> None:
        # The drive's scenario has no timeline of its own: the stick replaces it.
        self.scenario = with_overrides(scenario, commands=(), pushes=())
        self.robot = robot
        self.origin = origin
        self.log_path = log_path
        self.record_path = record_path
        self.settings = settings or ControlSettings()
        self.stabilizer = stabilizer
        self.pelvis = robot.model.body(robot.pelvis_body).name
        self.take = 0
        self.takes: list[TakeSummary] = []
        self.paused = False
        self.quit_requested = False
        """Set by the quit key: the viewer's loop ends the drive as a closed window."""
        self.show_help = True
        self.last_record: ControlPeriod | None = None
        self.closed = False
        # MuJoCo's warnings end an episode as a divergence (as in run_episode), for the
        # whole drive: the handler is process-wide, restored by close().
        self._exit = ExitStack()
        self._warning_messages = self._exit.enter_context(mujoco_warning_messages())
        self._start_take()

    # ------------------------------------------------------------------ takes
    def _start_take(self) -> None:
        self.take += 1
        self.sim: WalkingSimulation = simulation_for(self.scenario, self.robot, self.stabilizer)
        self.episode: Episode = episode_for(self.scenario, self.sim)
        self.episode.warning_messages = self._warning_messages
        self.controls = DriveControls(self.sim.limits, self.sim.control_dt_s, self.settings)
        self.period = 0
        self.last_record = None
        self._pending_pushes: list[Action] = []
        self._take_closed = False
        dt = self.sim.control_dt_s
        self.recorder = DriveRecorder(self.origin, self.sim.data, dt)
        self.current_log = take_path(self.log_path, self.take)
        self.current_record = (
            take_path(self.record_path, self.take) if self.record_path is not None else None
        )
        metadata = {"scenario_path": self.origin.source or "", "seed": str(self.scenario.seed)}
        metadata["drive_take"] = str(self.take)
        if self.current_record is not None:
            metadata["drive_record"] = str(self.current_record)
        self.log = EpisodeLog(
            self.current_log, self.robot, self.sim.data, self.recorder.text(), metadata
        )
        self.episode.recorders.extend([self.log, self.recorder])
        self.log.start(0.0, self.origin.name, self.sim.planner.pattern)

    def _close_take(self, reason: EndReason, detail: str = "") -> None:
        """End the take (unless its episode ended already) and write its files."""
        if self._take_closed:
            return
        self._take_closed = True
        end = self.episode.end or self.episode.finish(reason, detail)
        self.log.close()
        record = None
        if self.current_record is not None:
            record = self.recorder.write(self.current_record, self._metrics())
        self.takes.append(
            TakeSummary(
                self.take, end, self.recorder.periods, len(self.recorder.commands),
                len(self.recorder.pushes), self.current_log, record,
            )
        )  # fmt: skip

    def _metrics(self) -> dict[str, float] | None:
        """The figures of the take's record comments, from its log (as walker report)."""
        try:
            log = read_log(self.current_log)
            if not log.states:
                return None
            metrics = compute_metrics(StateSeries.from_log(log.states), log.sole_size_m)
        except Exception:  # the record matters more than its comments
            return None
        return {name: float(getattr(metrics, name)) for name in RECORD_METRICS}

    @property
    def ended(self) -> EpisodeEnd | None:
        """How the take's episode ended (a fall), or ``None`` while it runs."""
        return self.episode.end

    # ------------------------------------------------------------------ the loop
    def advance(self, events: list[DriveEvent]) -> ControlPeriod | None:
        """Apply the events, then step one control period (unless paused or ended).

        Returns:
            The period's record, or ``None`` when nothing was stepped.
        """
        for event in events:
            action = self.controls.handle(event)
            if action is Action.PAUSE:
                self.paused = not self.paused
            elif action is Action.HELP:
                self.show_help = not self.show_help
            elif action is Action.RESET:
                self.reset()
            elif action is Action.QUIT:
                self.quit_requested = True
            elif action in _PUSH_ANGLE_RAD:
                self._pending_pushes.append(action)
        if self.paused or self.episode.end is not None:
            if self.episode.end is not None:
                self._close_take(self.episode.end.reason)
            return None
        self.controls.tick()
        t_s = self.sim.time_s
        for action in self._pending_pushes:
            self.episode.add_push(self._push(action, t_s))
        self._pending_pushes = []
        record = self.episode.step(self.controls.command())
        self.period += 1
        if record is not None:
            self.last_record = record
        if self.episode.end is not None:
            self._close_take(self.episode.end.reason)
        return record

    def _push(self, action: Action, t_s: float) -> Push:
        """A push of the set impulse, along the pelvis heading turned by the action's angle."""
        w, x, y, z = self.sim.data.xquat[self.robot.pelvis_body]
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        angle = yaw + _PUSH_ANGLE_RAD[action]
        force = self.settings.push_force_n
        return Push(
            body=self.pelvis,
            force_n=(
                round(force * math.cos(angle), 3) + 0.0,
                round(force * math.sin(angle), 3) + 0.0,
                0.0,
            ),
            t_s=round(t_s, PUSH_STAMP_DIGITS) + 0.0,
            duration_s=self.settings.push_duration_s,
        )

    def reset(self) -> None:
        """Reset to standing: the take ends (``reset``), and the next one starts."""
        self._close_take(EndReason.RESET)
        self.paused = False
        self._start_take()

    def close(self, reason: EndReason = EndReason.CLOSED, detail: str = "") -> list[TakeSummary]:
        """End the drive: the take in progress ends with ``reason`` and its files are
        written. Idempotent.

        Returns:
            Every take's summary.
        """
        if not self.closed:
            self.closed = True
            try:
                self._close_take(reason, detail)
            finally:
                self._exit.close()
        return self.takes


def run_drive(
    session: DriveSession,
    source: EventSource,
    ticks: int,
    interrupted: Callable[[], EndReason | None] = lambda: None,
) -> list[TakeSummary]:
    """Drive a session from a source for a number of loop ticks, unpaced.

    Args:
        session: The session.
        source: Polled once a tick, with the tick's index.
        ticks: Loop iterations, one control period each (a paused or fallen take steps
            nothing in its ticks).
        interrupted: Polled before every tick; a reason (SIGINT, SIGTERM) ends it.

    Returns:
        The takes, after :meth:`DriveSession.close`.
    """
    try:
        for tick in range(ticks):
            reason = interrupted()
            if reason is not None:
                return session.close(reason)
            session.advance(source.poll(tick))
            if session.quit_requested:
                break
    except BaseException as exc:
        session.close(EndReason.ERROR, " ".join(str(exc).split()) or type(exc).__name__)
        raise
    return session.close()
