"""``walker run``: one scenario through the closed loop, logged to MCAP and scored.

:func:`run_scenario` builds a :class:`~walker.control.simulation.WalkingSimulation`
from a :class:`~walker.scenario.Scenario`, steps it through an
:class:`~walker.control.episode.Episode` with the scenario's joystick timeline and
pushes, logs it with an :class:`~walker.logs.episode_log.EpisodeLog`, and returns a
:class:`RunResult`: the run metrics (the same :func:`~walker.metrics.compute_metrics`
that ``walker report`` runs on the log) checked against the scenario's expectations.

How a run ends is an :class:`~walker.control.records.EndReason`, logged as the detail
of the last ``end`` event (``completed``, ``fall``, ``divergence``, ``sigint``,
``sigterm``, or ``error: <message>`` when an exception escaped the loop, which is
re-raised after the log was closed). Whatever ends the run, the log is closed, so it
always has its summary and footer.
"""

from __future__ import annotations

import os
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from walker.control.episode import Episode, Push, run_episode
from walker.control.records import ControlPeriod, EndReason, EpisodeEnd
from walker.control.simulation import WalkingSimulation
from walker.errors import ConfigError, FieldError, ModelError, ScenarioError
from walker.frontends.outputs import check_output_path, default_log_path
from walker.frontends.results import json_number, median
from walker.frontends.signals import interruption
from walker.frontends.video import VideoRecorder
from walker.logs.episode_log import EpisodeLog
from walker.metrics import StateSeries, compute_metrics
from walker.model import RobotModel
from walker.planning.footsteps import WalkParameters
from walker.robots import DEFAULT_ROBOT
from walker.scenario import Scenario, command_at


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


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run; :meth:`as_dict` is what ``walker run --json`` prints.

    Attributes:
        scenario: The scenario's name.
        passed: All expectations met, no fall, and the run completed.
        fell: The robot fell (a ``fall`` event was logged).
        end_reason: How the run ended, an :class:`~walker.control.records.EndReason` value.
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
        ik_extra_iterations: IK iterations beyond the loop's one a period, taken where
            the error after it exceeded 5 mm (near a stretched leg), over the run.
        ik_failed_solves: IK QP solves the solver gave up on (each iteration kept the
            last solution), over the run.
        foot_contacts: Times the soles touched each other (a ``foot_contact`` event).
        retimed_steps: Steps that push recovery landed earlier than planned (a
            ``step_timing`` event each).
        held_touchdowns: Early touchdowns of a moved swing whose descent was held
            (:mod:`walker.control.contact_hold`; their ``touchdown`` events say so).
        waited_touchdowns: Steps whose foot was still in the air at its touchdown with
            the body moving away from it: the plan restarted from the measured state and
            waited (``[stabilizer] late_touchdown_wait_s``; a ``step_timing`` event each).
        regeneration_ms_median: Median wall time of a pattern regeneration, ms.
        log: The MCAP log written.
        expectations: The checked ``[expect]`` entries.
        stabilizer: Whether the stabilizer ran.
        warnings: MuJoCo warnings raised, by name.
        touchdowns_early: Touchdowns before the plan (a ``touchdown`` event each).
        touchdowns_late: Touchdowns after the plan (a ``touchdown`` event each).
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
    touchdowns_early: int = 0
    touchdowns_late: int = 0
    ik_extra_iterations: int = 0
    foot_contacts: int = 0
    retimed_steps: int = 0
    held_touchdowns: int = 0
    ik_failed_solves: int = 0
    waited_touchdowns: int = 0
    robot: str = ""
    stabilizer_kind: str = ""

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values; NaN becomes ``None``."""
        out = {k: json_number(v) for k, v in asdict(self).items() if k != "expectations"}
        out["expectations"] = [
            {k: json_number(v) for k, v in asdict(e).items()} for e in self.expectations
        ]
        return out


class _Tally:
    """An :class:`~walker.control.episode.EpisodeRecorder` keeping what the result needs."""

    def __init__(self) -> None:
        self.records: list[ControlPeriod] = []
        self.regeneration_ms: list[float] = []
        self.steps = 0
        self.max_step_offset_m = 0.0
        self.ik_error_max_m = 0.0
        self.retimed_steps = 0
        self.held_touchdowns = 0
        self.waited_touchdowns = 0

    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """Nothing to keep."""

    def push(self, t_s: float, push: Push) -> None:
        """Nothing to keep."""

    def period(self, record: ControlPeriod) -> None:
        """Keep the record and the regeneration figures."""
        self.records.append(record)
        self.ik_error_max_m = max(self.ik_error_max_m, record.ik_error_m)
        if record.touchdown is not None and record.touchdown.held_m is not None:
            self.held_touchdowns += 1
        regeneration = record.regeneration
        if regeneration is not None:
            self.regeneration_ms.append(regeneration.total_ms)
            if regeneration.landed is not None:
                self.steps += 1
            if regeneration.planned_touchdown_s is not None:
                self.retimed_steps += 1
            if regeneration.late_height_m is not None:
                self.waited_touchdowns += 1
            offset = float(np.linalg.norm(regeneration.step_offset_xy))
            self.max_step_offset_m = max(self.max_step_offset_m, offset)

    def end(self, end: EpisodeEnd) -> None:
        """Nothing to keep."""


class _ProgressBar:
    """A tqdm bar over simulated time, as an episode recorder (updated at 10 Hz)."""

    UPDATE_EVERY = 20

    def __init__(self, scenario: Scenario) -> None:
        from tqdm import tqdm

        self.bar = tqdm(
            total=scenario.duration_s, unit="s", desc=scenario.name, leave=False,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s "
            "[{elapsed}<{remaining}]",
        )  # fmt: skip
        self.periods = 0

    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """Nothing to show."""

    def push(self, t_s: float, push: Push) -> None:
        """Nothing to show."""

    def period(self, record: ControlPeriod) -> None:
        """Advance the bar."""
        if self.periods % self.UPDATE_EVERY == 0:
            self.bar.update(min(record.t_s, self.bar.total) - self.bar.n)
        self.periods += 1

    def end(self, end: EpisodeEnd) -> None:
        """Nothing to show."""

    def close(self) -> None:
        """Remove the bar."""
        self.bar.close()


def simulation_for(
    scenario: Scenario, robot: RobotModel, stabilizer: bool | None = None
) -> WalkingSimulation:
    """The simulation of a scenario: its walk and stabilizer on the model.

    Args:
        scenario: The scenario.
        robot: The compiled model.
        stabilizer: ``False`` forces the stabilizer off; ``None`` or ``True`` keeps the
            scenario's setting.

    Raises:
        ModelError: The model's timestep does not divide the control period.
    """
    gains = scenario.stabilizer
    if stabilizer is False:
        gains = replace(gains, enabled=False)
    try:
        return WalkingSimulation(robot, scenario.walk, gains)
    except ConfigError as exc:
        raise ModelError(f"{robot.path}: {exc}") from exc


def episode_for(scenario: Scenario, sim: WalkingSimulation) -> Episode:
    """The scenario's episode on a simulation (its pushes resolved to bodies).

    Raises:
        ScenarioError: A push names a body the model lacks.
    """
    try:
        return Episode(sim, scenario.pushes)
    except FieldError as exc:
        raise ScenarioError(scenario.path, exc.key, exc.message) from exc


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
    robot = robot.with_terrain(scenario.terrain)
    # The default log names the robot unless it is the reference one, so that walking a
    # scenario on another robot does not overwrite its log.
    name = scenario.name if robot.name == DEFAULT_ROBOT else f"{scenario.name}-{robot.name}"
    path = Path(log_path) if log_path is not None else default_log_path(name)
    check_output_path(path, "log")
    video = Path(video_path) if video_path is not None else None
    if video is not None:
        check_output_path(video, "video")
    sim = simulation_for(scenario, robot, stabilizer)
    episode = episode_for(scenario, sim)
    tally = _Tally()
    # The renderer first: without GL the run fails before any log is written.
    recorder = VideoRecorder(video, robot, sim.data) if video is not None else None
    try:
        log = EpisodeLog(
            path, robot, sim.data, scenario.text,
            {"scenario_path": str(scenario.path), "seed": str(scenario.seed)},
        )  # fmt: skip
    except BaseException:
        if recorder is not None:
            recorder.close()
        raise
    bar = _ProgressBar(scenario) if progress else None
    episode.recorders.extend(r for r in (tally, log, recorder, bar) if r is not None)
    wall_start = time.perf_counter()
    try:
        log.start(0.0, scenario.name, sim.planner.pattern)
        with interruption() as interrupted:
            try:
                end = run_episode(
                    episode, lambda t: command_at(scenario, t), scenario.duration_s, interrupted
                )
            except BaseException as exc:
                exc.add_note(f"log: {path} (closed; its last event is end, error: ...)")
                raise
    finally:
        wall_time_s = time.perf_counter() - wall_start
        if bar is not None:
            bar.close()
        try:
            if recorder is not None:
                recorder.close()
        finally:
            log.close()
    return _result(scenario, robot, sim, tally, end, path, wall_time_s)


def _result(
    scenario: Scenario,
    robot: RobotModel,
    sim: WalkingSimulation,
    tally: _Tally,
    end: EpisodeEnd,
    path: Path,
    wall_time_s: float,
) -> RunResult:
    measured = compute_metrics(StateSeries.from_records(tally.records), robot.sole_size_m)
    # NaN stays NaN here (an expectation on a NaN metric fails); only JSON needs None.
    metrics: dict[str, Any] = {**asdict(measured), "fell": end.fell}
    metrics["end_reason"] = end.reason.value
    checked = []
    for expectation in scenario.expect:
        value, ok = expectation.check(metrics)
        checked.append(ExpectationResult(expectation.key, value, expectation.limit, ok))
    passed = all(e.passed for e in checked) and end.reason is EndReason.COMPLETED

    return RunResult(
        scenario=scenario.name,
        passed=passed,
        fell=end.fell,
        end_reason=end.reason.value,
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
        max_step_offset_m=max(tally.max_step_offset_m, sim.push_recovery.max_offset_m),
        ik_error_max_mm=1e3 * tally.ik_error_max_m,
        regeneration_ms_median=median(tally.regeneration_ms),
        log=str(path),
        expectations=tuple(checked),
        stabilizer=sim.closed_loop,
        warnings=sim.warnings(),
        touchdowns_early=measured.touchdowns_early,
        touchdowns_late=measured.touchdowns_late,
        ik_extra_iterations=sim.ik.extra_iterations,
        ik_failed_solves=sim.ik.failed_solves,
        foot_contacts=measured.foot_contacts,
        retimed_steps=tally.retimed_steps,
        held_touchdowns=tally.held_touchdowns,
        waited_touchdowns=tally.waited_touchdowns,
        robot=robot.name,
        stabilizer_kind=sim.gains.kind if sim.closed_loop else "none",
    )
