"""The contact hold: which early touchdowns it holds, the height it holds, its release."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.control.contact_hold import RELEASE_S, ContactHold, sagittal


@pytest.mark.parametrize(
    ("error", "yaw_deg", "expected"),
    [
        ((0.15, 0.01), 0.0, True),  # forward
        ((-0.15, 0.01), 0.0, True),  # backward
        ((0.01, -0.18), 0.0, False),  # towards the swing foot
        ((0.01, 0.12), 0.0, False),  # towards the support foot
        ((0.01, 0.15), 90.0, True),  # forward for a sole heading along +y
        ((0.15, 0.01), 90.0, False),  # sideways for that sole
        ((0.10, 0.08), 45.0, True),  # 6 deg off a 45 deg heading: along it
        ((0.10, -0.08), 45.0, False),  # 84 deg off it: across
    ],
)
def test_sagittal_is_along_the_support_soles_heading(error, yaw_deg, expected) -> None:
    assert sagittal(np.array(error), math.radians(yaw_deg)) is expected


def test_a_sagittal_touchdown_is_held_and_released_after_landing() -> None:
    hold = ContactHold()
    assert hold.side is None
    assert hold.height_m("right", 3.9, 0.03) == 0.03  # nothing held: the plan's height
    assert hold.touched_down("right", 0.018, np.array([0.16, 0.005]), 0.0)
    assert hold.side == "right"
    # Held: never below the height it touched at, the plan's height above it.
    assert hold.height_m("right", 3.91, 0.012) == 0.018
    assert hold.height_m("right", 3.92, 0.025) == 0.025
    assert hold.height_m("left", 3.92, 0.0) == 0.0  # the other foot is the plan's
    # Landed on a target at 0: the 18 mm excess decays as exp(-t / RELEASE_S) from then,
    # and a query of an earlier time (none should come) gets the whole excess.
    hold.landed(3.97, 0.0)
    assert hold.height_m("right", 3.96, 0.0) == pytest.approx(0.018)
    assert hold.height_m("right", 3.97, 0.0) == pytest.approx(0.018)
    t = 3.97 + RELEASE_S
    assert hold.height_m("right", t, 0.0) == pytest.approx(0.018 * math.exp(-1.0))
    assert hold.height_m("right", t, 0.002) == pytest.approx(0.002 + 0.018 * math.exp(-1.0))
    # A query is pure: asking far ahead first changes nothing for now.
    assert hold.height_m("right", 3.97 + 50 * RELEASE_S, 0.0) == pytest.approx(0.0, abs=1e-12)
    assert hold.height_m("right", t, 0.0) == pytest.approx(0.018 * math.exp(-1.0))
    # A second regeneration soon after does not restart the release...
    hold.landed(4.0, 0.0)
    assert hold.height_m("right", t, 0.0) == pytest.approx(0.018 * math.exp(-1.0))
    assert hold.side == "right"
    # ...and one long after forgets it.
    hold.landed(4.8, 0.0)
    assert hold.side is None
    assert hold.height_m("right", 4.8, 0.0) == 0.0


def test_a_sideways_touchdown_is_not_held() -> None:
    hold = ContactHold()
    assert not hold.touched_down("right", 0.02, np.array([0.002, -0.18]), 0.0)
    assert hold.side is None
    assert hold.height_m("right", 3.9, 0.005) == 0.005


def test_a_landing_above_the_held_height_leaves_no_excess() -> None:
    hold = ContactHold()
    hold.touched_down("left", 0.01, np.array([-0.2, 0.0]), 0.0)
    hold.landed(4.0, 0.03)  # its target 20 mm above the hold
    # No excess, not a negative one: the plan's heights at and after the landing.
    assert hold.height_m("left", 4.0, 0.03) == 0.03
    assert hold.height_m("left", 4.0, 0.0) == 0.0
    assert hold.height_m("left", 4.01, 0.005) == 0.005


def test_reset_forgets_the_hold() -> None:
    hold = ContactHold()
    hold.touched_down("left", 0.01, np.array([-0.2, 0.0]), 0.0)
    hold.reset()
    assert hold.side is None


def test_the_release_time_must_be_positive() -> None:
    from walker.errors import ConfigError

    with pytest.raises(ConfigError, match="release time"):
        ContactHold(release_s=0.0)
