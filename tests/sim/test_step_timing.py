"""Step timing: a push that the step's reach cannot capture in the planned time is
survived by landing earlier, and the run says so (event, count)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.sim.push_setting import push_table_scenario
from walker.frontends.run import run_scenario
from walker.logs.reader import read_log

# The push table's setting: a 0.1 s backward push at mid single support of the fourth
# step of a 0.15 m walk. 56 N s is beyond what the in-step landing alone captures (the
# table's 52 N s) but within step timing's (56 N s).


@pytest.mark.parametrize("timing", [True, False])
def test_a_backward_push_beyond_the_reach_is_survived_only_by_landing_earlier(
    robot, tmp_path: Path, timing: bool
) -> None:
    scenario = push_table_scenario(
        "push_backward_timed",
        "A 56 N s backward push beyond the in-step reach.",
        (-560.0, 0.0, 0.0),
        {"step_timing": timing},
    )
    log_path = tmp_path / "timed.mcap"
    result = run_scenario(scenario, robot=robot, log_path=log_path)
    events = [e for e in read_log(log_path).events if e["kind"] == "step_timing"]
    if timing:
        assert not result.fell
        assert result.retimed_steps >= 1
        assert len(events) == result.retimed_steps
        # "<side> landed at T s instead of T0 s (D s early)", T0 - T = D > 0, after the push.
        words = events[0]["detail"].split()
        landed_s, planned_s = float(words[3]), float(words[7])
        assert 3.85 < landed_s < planned_s
        assert events[0]["t"] == pytest.approx(landed_s, abs=1e-3)
    else:
        assert result.fell
        assert result.retimed_steps == 0 and not events
