"""The contact hold: a forward push whose hurried swing strikes the floor early is
survived by stopping the swing there, and the run says so (event, count)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.sim.push_setting import run_pushed
from walker.frontends.run import run_scenario
from walker.scenario import load_scenario

pytestmark = pytest.mark.sim

# The push table's setting: 42 N s forward (the table's forward figure was 40 N s
# without the hold: 42 and 44 fell).


@pytest.mark.parametrize("hold", [True, False])
def test_a_forward_push_is_survived_by_holding_the_early_swing(
    robot, tmp_path: Path, hold: bool
) -> None:
    """Held where it touched, the early swing carries the robot; driven on down, it
    vaults the body over the leg and the robot falls."""
    result, log, details = run_pushed(
        robot, tmp_path / "held.mcap", (420.0, 0.0, 0.0), {"contact_hold": hold}, "touchdown"
    )
    held = [d for d in details if "descent held at" in d]
    assert result.fell is not hold
    # The vault: in the 0.3 s after the early touchdown the CoM rises 63 mm when the
    # swing is driven on down into the floor, 28 mm (the impact's) when it is held.
    z_before = max(s["com"][2] for s in log.states if 3.7 <= s["t"] < 3.75)
    z_after = max(s["com"][2] for s in log.states if 3.85 <= s["t"] < 4.15)
    assert (z_after - z_before < 0.04) if hold else (z_after - z_before > 0.05)
    if hold:
        assert result.held_touchdowns >= 1 and len(held) == result.held_touchdowns
        # "right early by 80 ms (planned 4.100 s), descent held at 18 mm": the first is
        # the pushed step's (the right foot), a few centimetres up.
        words = held[0].split()
        assert words[0] == "right" and words[1] == "early"
        assert 5 <= float(words[-2]) <= 40
    else:
        assert result.held_touchdowns == 0 and not held


def test_a_sideways_push_is_not_held(robot, tmp_path: Path) -> None:
    """``push_swing_side`` (36 N s towards the swing foot) lands its moved swing early
    too, but the push is sideways: that early touchdown is left alone."""
    scenario = load_scenario(Path(__file__).parents[2] / "scenarios" / "push_swing_side.toml")
    result = run_scenario(scenario, robot=robot, log_path=tmp_path / "side.mcap")
    assert not result.fell
    # Its moved swing lands early (retimed) and touches down early: not held.
    assert result.retimed_steps >= 1 and result.touchdowns_early >= 1
    assert result.held_touchdowns == 0
