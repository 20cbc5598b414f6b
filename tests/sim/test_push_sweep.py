"""The push sweep behind the README's push table: a small push is survived, a huge one is not."""

from __future__ import annotations

import pytest

from walker.frontends.push_sweep import survives

pytestmark = pytest.mark.sim


def test_small_push_is_survived_and_huge_push_topples(robot) -> None:
    assert survives(robot, "lateral_walking-y", True, 6.0)
    assert not survives(robot, "lateral_walking-y", True, 120.0)


@pytest.mark.parametrize("raised", [True, False])
@pytest.mark.parametrize(
    ("case", "impulse_ns", "hold"),
    [("lateral_walking-y", 52.0, True), ("forward_walking", 32.0, False)],
)
def test_a_push_raises_the_dcm_gain(
    robot, raised: bool, case: str, impulse_ns: float, hold: bool
) -> None:
    """The push table's walk: with k_xi rising from 1.2 within the ankles' reach to 2.0
    at twice it (the default) a 52 N s push towards the swing foot and a 32 N s one
    forward are survived; held at 1.2, the gain that tracks the plan best, both fall.
    Forward, that is without the contact hold: with it the robot stood 32 to 44 N s
    forward at 1.2 too (2026-12-17; the raised gain had been making up for the vault
    the hold removes), so the forward case runs with the hold off."""
    from walker.control.stabilizer import StabilizerGains

    gains = StabilizerGains(dcm_gain_pushed=2.0 if raised else 1.2, contact_hold=hold)
    assert survives(robot, case, True, impulse_ns, gains) is raised
