"""The soles can touch each other, and a run counts and logs every touch."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from walker.control.episode import Episode
from walker.control.simulation import WalkingSimulation
from walker.control.stabilizer import StabilizerGains
from walker.logs.episode_log import EpisodeLog
from walker.logs.reader import read_log
from walker.metrics import StateSeries, compute_metrics, foot_contact_onsets
from walker.model import RobotModel
from walker.planning.config import WalkConfig


def test_onsets_count_each_touch_once() -> None:
    assert foot_contact_onsets(np.array([], dtype=bool)) == 0
    assert foot_contact_onsets(np.array([0, 1, 1, 0, 0, 1, 0], dtype=bool)) == 2
    assert foot_contact_onsets(np.array([1, 1, 0], dtype=bool)) == 1


def test_a_touch_is_recorded_counted_and_logged(robot: RobotModel, tmp_path: Path) -> None:
    sim = WalkingSimulation(robot, WalkConfig(), StabilizerGains(enabled=False))
    log_path = tmp_path / "touch.mcap"
    log = EpisodeLog(log_path, robot, sim.data, scenario_text="")
    log.start(0.0, "touch", sim.planner.pattern)
    episode = Episode(sim, recorders=[log])
    records = [episode.step(None) for _ in range(3)]
    assert not any(r.feet_touching for r in records)
    # Swing the left sole under the right one (hip roll), as a clipping bug would.
    m, d = robot.model, sim.data
    d.qpos[m.jnt_qposadr[m.joint("left_hip_roll").id]] = math.radians(-13.0)
    mujoco.mj_forward(m, d)
    records.append(episode.step(None))
    records.append(episode.step(None))
    log.close()
    assert records[-2].feet_touching
    metrics = compute_metrics(StateSeries.from_records(records), robot.sole_size_m)
    assert metrics.foot_contacts == 1
    events = [e for e in read_log(log_path).events if e["kind"] == "foot_contact"]
    assert len(events) == 1
    from_log = compute_metrics(StateSeries.from_log(read_log(log_path).states), robot.sole_size_m)
    assert from_log.foot_contacts == 1
