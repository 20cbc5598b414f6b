"""The late touchdown's wait: a push towards the support foot rolls the robot over that
sole's outer edge and lifts the swing foot off the floor at its touchdown; the weight
waits on the support foot until the late foot comes down, and the run says so."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.sim.push_setting import run_pushed
from walker.frontends.run import run_scenario

pytestmark = pytest.mark.sim

# The push table's setting, 28 N s towards the support (left) foot: the table's figure
# was 26 N s without the wait. The right foot's planned touchdown is at 4.10 s.
TOUCHDOWN_S = 4.10


@pytest.mark.parametrize("wait_s", [0.3, 0.0])
def test_a_push_towards_the_support_foot_waits_for_the_lifted_swing(
    robot, tmp_path: Path, wait_s: float
) -> None:
    """With the wait the robot stands; without it the plan moves the weight onto the
    hanging foot and lifts the support foot, and the robot falls."""
    result, log, timings = run_pushed(
        robot, tmp_path / "late.mcap", (0.0, 280.0, 0.0),
        {"late_touchdown_wait_s": wait_s}, "step_timing",
    )  # fmt: skip
    waits = [d for d in timings if "waits" in d]
    assert result.fell is (wait_s == 0.0)
    after = [s for s in log.states if TOUCHDOWN_S - 1e-9 <= s["t"] < TOUCHDOWN_S + 0.5]
    # The first period the plan stands on the right foot alone (the left lifts off).
    on_right = next(s for s in after if s["support"] == "right")
    right_loaded = any(s["contact"]["right"] for s in after)
    if wait_s:
        assert result.waited_touchdowns == len(waits) >= 1
        # "right still 23 mm above its landing at 4.100 s: the weight waits 0.30 s".
        words = waits[0].split()
        assert words[0] == "right" and 15 <= float(words[2]) <= 40
        assert float(words[-2]) == pytest.approx(wait_s)
        # The double support lasts the wait, and the right foot comes down within
        # 0.5 s of its touchdown (it loads at 4.47 s, the left still loaded).
        assert on_right["t"] == pytest.approx(TOUCHDOWN_S + wait_s, abs=0.006)
        assert right_loaded
    else:
        assert result.waited_touchdowns == 0 and not waits
        # The walk's 0.1 s double support, and the right foot hangs on: the robot
        # rolls on over the left sole's edge as the left swing lifts.
        assert on_right["t"] == pytest.approx(TOUCHDOWN_S + 0.1, abs=0.006)
        assert not right_loaded


def test_on_known_stairs_a_foot_on_its_tread_is_not_late(
    robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The plan's soles are on the floor and the loop lifts them onto the known terrain:
    the height a touchdown is judged by is above the tread, not the floor (taken above
    the floor, every sole on a tread read 0.1-0.4 m "late")."""
    import walker.control.simulation as simulation
    from walker.scenario import load_scenario

    heights: list[float] = []
    judged = simulation.late_landing

    def spy(sole_z_m: float, landing_z_m: float, *rest: object) -> float | None:
        heights.append(sole_z_m - landing_z_m)
        return judged(sole_z_m, landing_z_m, *rest)  # type: ignore[arg-type]

    monkeypatch.setattr(simulation, "late_landing", spy)
    scenario = load_scenario(Path(__file__).parents[2] / "scenarios/terrain/stairs_known.toml")
    result = run_scenario(scenario, robot=robot, log_path=tmp_path / "stairs.mcap")
    assert not result.fell and result.waited_touchdowns == 0
    assert len(heights) >= 8  # every touchdown of the walk up and down
    assert max(abs(h) for h in heights) < 0.005
