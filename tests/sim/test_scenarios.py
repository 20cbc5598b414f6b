"""CI simulation checks: every short scenario runs closed loop and meets its [expect] table,
and the closed loop beats the open loop where the stabilizer matters.

Each scenario is a pass/fail regression test of physical outcomes (no fall, measured ZMP
against the plan, F/T against contact ZMP, distance walked); ``stroll`` (60 s) is left to
``walker run``, the soak test and its baseline (soak marker). The runs come from the
per-process cache of :func:`baselines.run`, shared with ``test_baselines.py``, so that
each scenario is simulated once per stabilizer setting.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from baselines import SHORT, run

from walker.frontends.run import run_scenario
from walker.logs.reader import read_log
from walker.scenario import load_scenario

pytestmark = pytest.mark.sim

# Closed-loop RMS ZMP error over open-loop, at most (measured: forward 0.41, stroll 0.29,
# sidestep 0.57, joystick 0.61, push_lateral 0.62, backward 0.63, turn 0.65,
# push_forward 0.68; push_standing 0.81 is checked on its margin instead).
RMS_RATIO_MAX = {
    "forward": 0.5,
    "backward": 0.8,
    "joystick": 0.8,
    "push_forward": 0.8,
    "push_lateral": 0.8,
    "sidestep": 0.8,
    "stop_and_go": 0.8,
    "turn": 0.8,
    "turn_in_place": 0.8,
}
# Pushes: the peak ZMP error too (measured 0.60 both).
MAX_RATIO_MAX = {"push_forward": 0.8, "push_lateral": 0.8}


@pytest.mark.parametrize("name", SHORT)
def test_scenario_meets_its_expectations(name: str, robot) -> None:
    result, _ = run(name, True, robot)
    failed = [e for e in result.expectations if not e.passed]
    assert not result.fell, f"{name}: fell ({result.end_reason})"
    assert result.end_reason == "completed"
    summary = "; ".join(f"{e.name}={e.value} (limit {e.limit})" for e in failed)
    assert not failed, f"{name}: {summary}"
    assert result.passed


@pytest.mark.parametrize("name", sorted(RMS_RATIO_MAX))
def test_closed_loop_beats_open_loop_by_a_margin(name: str, robot) -> None:
    """The stabilizer must cut the measured ZMP error well below the open loop's."""
    closed, _ = run(name, True, robot)
    opened, _ = run(name, False, robot)
    assert not closed.fell
    ratio = closed.zmp_error_rms_mm / opened.zmp_error_rms_mm
    assert ratio <= RMS_RATIO_MAX[name], (
        f"{name}: RMS ZMP error closed {closed.zmp_error_rms_mm:.2f} mm / open "
        f"{opened.zmp_error_rms_mm:.2f} mm = {ratio:.2f} > {RMS_RATIO_MAX[name]}"
    )
    if name in MAX_RATIO_MAX:
        peak = closed.zmp_error_max_mm / opened.zmp_error_max_mm
        assert peak <= MAX_RATIO_MAX[name], f"{name}: peak ZMP error ratio {peak:.2f}"


def test_closed_loop_keeps_a_standing_push_further_inside_the_sole(robot) -> None:
    """push_standing: the stabilizer keeps twice the open loop's least margin (34 vs 17 mm)."""
    closed, _ = run("push_standing", True, robot)
    opened, _ = run("push_standing", False, robot)
    assert closed.zmp_margin_min_mm >= 1.5 * opened.zmp_margin_min_mm + 5.0


# Standing, a 300 N, 0.2 s (60 N s) sideways push on the upper body tips the robot over
# its sole edge: the pelvis passes 40 deg of tilt (about 0.5 s after the push) while it
# is still well above the fall height, so only the tilt check ends the run in time.
TIP_OVER = """\
name = "tip_over"
description = "Stand, then a sideways shove on the upper body that tips the robot over."
duration_s = 4.0

[[push]]
body = "upper_body_dummy"
force_n = [0.0, 300.0, 0.0]
t_s = 1.0
duration_s = 0.2
"""


def test_a_tip_over_is_caught_by_the_tilt_check(robot, tmp_path: Path) -> None:
    path = tmp_path / "tip_over.toml"
    path.write_text(TIP_OVER)
    scenario = load_scenario(path, robot.body_names)
    result = run_scenario(scenario, robot=robot, log_path=tmp_path / "tip_over.mcap")
    assert result.fell and result.end_reason == "fall"
    assert not result.passed
    falls = [e for e in read_log(result.log).events if e["kind"] == "fall"]
    assert len(falls) == 1 and "tilt" in falls[0]["detail"], falls
    assert 1.2 < falls[0]["t"] < 2.5, falls  # soon after the push, not at the end


def test_the_stabilizer_survives_a_push_the_open_loop_does_not(robot) -> None:
    """push_swing_side: 36 N s towards the swing foot; the open loop falls (from 30 N s)."""
    closed, _ = run("push_swing_side", True, robot)
    opened, _ = run("push_swing_side", False, robot)
    assert opened.fell, "the open loop survived: the push no longer tests the stabilizer"
    assert not closed.fell and closed.passed


class _Landings:
    """Episode recorder: where each step was planned just before it landed, and where it
    landed (the regeneration at its touchdown, on time or, retimed, earlier)."""

    def __init__(self) -> None:
        self.next: tuple[float, float, float] | None = None  # (touchdown, x, y) planned
        self.moves: list[tuple[float, float, float, float]] = []  # (t, planned td, dx, dy)

    def command(self, t_s: float, command: object) -> None: ...

    def push(self, t_s: float, push: object) -> None: ...

    def end(self, end: object) -> None: ...

    def period(self, record) -> None:
        regeneration = record.regeneration
        if regeneration is None:
            return
        landed, t = regeneration.landed, regeneration.t_s
        if landed is not None and self.next is not None and t <= self.next[0] + 1e-6:
            t_td, x, y = self.next
            self.moves.append((t, t_td, landed.x_m - x, landed.y_m - y))
        for step in regeneration.pattern.schedule.steps[:1]:
            self.next = (step.t_touchdown_s, step.step.x_m, step.step.y_m)


def test_push_recovery_moves_the_landing_towards_the_push(robot) -> None:
    """The swing foot in the air during a -y push lands further to -y than planned."""
    from walker.control.episode import run_episode
    from walker.frontends.run import episode_for, simulation_for
    from walker.scenario import command_at

    scenario = load_scenario(Path(__file__).parents[2] / "scenarios" / "push_swing_side.toml")
    sim = simulation_for(scenario, robot)
    episode = episode_for(scenario, sim)
    landings = _Landings()
    episode.recorders.append(landings)
    end = run_episode(episode, lambda t: command_at(scenario, t), 5.0)
    assert not end.fell
    # The step in the air at 3.75 s was to land at 4.1 s; step timing may land it sooner.
    moved = [(t, dx, dy) for t, t_td, dx, dy in landings.moves if abs(t_td - 4.1) < 1e-6]
    assert moved, landings.moves
    t, dx, dy = moved[0]
    assert 3.75 < t <= 4.1 + 1e-6
    assert dy < -0.03, f"landing moved by ({dx:.3f}, {dy:.3f}) m; expected well towards -y"
