"""Logs of ``walker run`` and of the gym env, read as Foxglove reads them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader

from walker.logs.foxglove_check import check_log
from walker.logs.reader import read_log
from walker.logs.schemas import (
    TOPIC_JOINTS,
    TOPIC_LOG,
    TOPIC_MARKERS,
    TOPIC_ROBOT,
    TOPIC_STATE,
    TOPIC_TF,
)

pytestmark = pytest.mark.sim

SCENARIO = """name = "push3"
description = "Three seconds of walking with a push: the log checks."
duration_s = 2.5

[walk]
first_swing = "left"

[[command]]
t_s = 0.0
sx_m = 0.15

[[push]]
body = "pelvis"
force_n = [20.0, 0.0, 0.0]
t_s = 1.2
duration_s = 0.1

[expect]
no_fall = true
"""


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("run")
    scenario = directory / "push3.toml"
    scenario.write_text(SCENARIO, encoding="utf-8")
    log = directory / "push3.mcap"
    proc = subprocess.run(
        [sys.executable, "-m", "walker.cli", "run", str(scenario), "--log", str(log)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr + proc.stdout
    return log


def _frames(result) -> set[str]:  # type: ignore[no-untyped-def]
    return {tf.child_frame_id for m in result.messages[TOPIC_TF] for tf in m.transforms}


def _assert_foxglove_log(path: Path) -> None:
    result = check_log(path)
    assert result.problems == []
    # the robot is drawn from the start and again every second, on frames /tf moves
    robot = result.messages[TOPIC_ROBOT]
    assert robot and robot[0].entities
    frames = _frames(result)
    assert all(e.frame_id in frames and e.frame_locked for m in robot for e in m.entities)
    assert result.messages[TOPIC_MARKERS]
    assert result.counts[TOPIC_STATE] == result.counts[TOPIC_JOINTS]
    # the log's clock never runs backwards, across channels either
    with open(path, "rb") as stream:
        times = [m.log_time for _, _, m in make_reader(stream).iter_messages(log_time_order=False)]
    assert times == sorted(times)
    log = read_log(path)
    assert log.events[-1]["kind"] == "end"
    assert log.events[-1]["t"] >= log.states[-1]["t"]
    assert [line.message.split(":")[0] for line in result.messages[TOPIC_LOG]] == [
        e["kind"] for e in log.events
    ]


def test_run_log_opens_in_foxglove(run_log: Path) -> None:
    _assert_foxglove_log(run_log)
    result = check_log(run_log)
    seconds = {m.entities[0].timestamp.seconds for m in result.messages[TOPIC_ROBOT]}
    assert seconds == {0, 1, 2}
    kinds = [line.name for line in result.messages[TOPIC_LOG]]
    assert "walker.push" in kinds


def test_run_log_reads_back(run_log: Path) -> None:
    log = read_log(run_log)
    assert not log.truncated
    assert len(log.states) == len(log.joints) == 500
    assert len(log.joints[0]["q"]) == len(log.joints[0]["names"]) == 12
    assert {"dcm_error", "pelvis", "zmp_command", "has_zmp_measured"} <= set(log.states[0])
    assert log.metadata["wall_clock_start_unix_ns"].isdigit()


def test_report_of_the_run_passes_again(run_log: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "walker.cli", "report", str(run_log), "--plot",
         str(run_log.with_suffix(""))],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0] == str(run_log)
    assert proc.stdout.splitlines()[1].startswith("push3: PASSED")
    assert f"plot: {run_log.with_suffix('.png')}" in proc.stdout
    assert run_log.with_suffix(".png").is_file()


def test_report_into_a_closed_pipe_ends_quietly(run_log: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "walker.cli", "report", str(run_log)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the report is printed
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0
    assert stderr == ""


def test_env_log_opens_in_foxglove(tmp_path: Path) -> None:
    from walker.frontends.env import HRP2LWalkEnv

    env = HRP2LWalkEnv(log_path=tmp_path, target_velocity=(0.1, 0.0, 0.0))
    env.reset(seed=0)
    for _ in range(12):
        env.step([0.5, 0.0, 0.0])
    env.reset(seed=1)  # ends episode 0 after MujocoEnv zeroed the clock
    env.step([0.0, 0.0, 0.0])
    env.close()
    for name in ("episode_0000.mcap", "episode_0001.mcap"):
        _assert_foxglove_log(tmp_path / name)
    first = read_log(tmp_path / "episode_0000.mcap")
    assert first.events[-1] == {"t": pytest.approx(1.2), "kind": "end", "detail": "reset"}
