"""The closed loop's real-time factor, logged and unlogged, against physics alone."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from walker.control.episode import run_episode
from walker.control.records import ControlPeriod, EpisodeEnd
from walker.control.simulation import SETTLE_S
from walker.frontends.bench.settings import nan_median
from walker.frontends.run import episode_for, run_scenario, simulation_for
from walker.model import RobotModel
from walker.scenario import Scenario, command_at


@dataclass(frozen=True)
class ClosedLoopBench:
    """Real-time factors of the forward walk, all on the same simulated time.

    Attributes:
        closed_loop_rtf: ``run_scenario`` with logging, median over repeats.
        closed_loop_unlogged_rtf: The same loop without logging (the recording run).
        physics_only_rtf: ``mj_step`` alone with the recorded servo targets.
        sim_time_s: Simulated time of one run, s.
        fell: The logged run fell or did not complete.
    """

    closed_loop_rtf: float
    closed_loop_unlogged_rtf: float
    physics_only_rtf: float
    sim_time_s: float
    fell: bool


def _record_ctrl(robot: RobotModel, scenario: Scenario) -> tuple[np.ndarray, float]:
    """Run the loop unlogged and keep ``data.ctrl`` of every control period.

    Returns:
        ``(ctrl of shape (periods, nu), wall time of the loop in s)``.
    """
    sim = simulation_for(scenario, robot)
    episode = episode_for(scenario, sim)
    recorder = _CtrlRecorder(sim.data)
    episode.recorders.append(recorder)
    start = time.perf_counter()
    run_episode(episode, lambda t: command_at(scenario, t), scenario.duration_s)
    wall_s = time.perf_counter() - start
    return np.array(recorder.rows), wall_s


class _CtrlRecorder:
    """Keeps ``data.ctrl`` after every control period (an episode recorder)."""

    def __init__(self, data: mujoco.MjData) -> None:
        self.data = data
        self.rows: list[np.ndarray] = []

    def command(self, t_s: float, command: object) -> None:
        """Nothing to keep."""

    def push(self, t_s: float, push: object) -> None:
        """Nothing to keep."""

    def period(self, record: ControlPeriod) -> None:
        """Keep the servo targets of the period just stepped."""
        self.rows.append(self.data.ctrl.copy())

    def end(self, end: EpisodeEnd) -> None:
        """Nothing to keep."""


def _replay(robot: RobotModel, ctrl: np.ndarray, substeps: int) -> float:
    """Wall time of ``mj_step`` alone over the recorded servo targets, s.

    The state starts at ``home`` and settles as :meth:`WalkingSimulation.reset` does
    (untimed, as in the closed loop), then every period sets ``data.ctrl`` and steps.
    """
    model = robot.model
    data = mujoco.MjData(model)
    robot.reset_home(data)
    mujoco.mj_step(model, data, nstep=int(round(SETTLE_S / model.opt.timestep)))
    start = time.perf_counter()
    for row in ctrl:
        data.ctrl[:] = row
        mujoco.mj_step(model, data, nstep=substeps)
    return time.perf_counter() - start


def bench_closed_loop(
    robot: RobotModel, scenario: Scenario, repeats: int, log_dir: Path
) -> ClosedLoopBench:
    """The forward walk logged, unlogged, and as physics alone.

    Args:
        robot: The compiled model.
        scenario: The scenario (``forward.toml``).
        repeats: Runs of each kind (medians).
        log_dir: Where the logs go (a temporary directory).
    """
    dt_s = scenario.walk.dt_s
    substeps = int(round(dt_s / float(robot.model.opt.timestep)))
    logged, unlogged, physics = [], [], []
    sim_time_s = math.nan
    fell = False
    for i in range(repeats):
        result = run_scenario(scenario, robot=robot, log_path=log_dir / f"forward_{i}.mcap")
        # The last logged state starts the last period: add that period.
        sim_time_s = result.sim_time_s + dt_s
        fell = fell or result.end_reason != "completed"
        logged.append(sim_time_s / result.wall_time_s)
        ctrl, wall_s = _record_ctrl(robot, scenario)
        replay_sim_s = len(ctrl) * dt_s
        unlogged.append(replay_sim_s / wall_s)
        physics.append(replay_sim_s / _replay(robot, ctrl, substeps))
    return ClosedLoopBench(
        nan_median(logged), nan_median(unlogged), nan_median(physics), sim_time_s, fell
    )
