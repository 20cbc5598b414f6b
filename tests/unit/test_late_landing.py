"""When the weight waits for a foot still in the air at its touchdown
(:func:`walker.control.simulation.late_landing`)."""

from __future__ import annotations

import numpy as np
import pytest

from walker.control.simulation import LATE_HEIGHT_M, late_landing
from walker.control.touchdown import TOUCHDOWN_FORCE_N

# The right foot lands at y = -0.08, the left supports at y = +0.08 (the push table's
# fourth step): "away" from the right foot is +y.
LANDING = np.array([0.60, -0.08])
SUPPORT = np.array([0.45, 0.08])
REACH = 0.025


def late(z: float, force: float, dcm: tuple[float, float]) -> float | None:
    return late_landing(z, 0.0, force, np.array(dcm), LANDING, SUPPORT, REACH)


def test_a_hanging_foot_with_the_body_moving_away_waits() -> None:
    # 24 mm up, no load, the DCM 161 mm towards the support foot's side (28 N s).
    assert late(0.024, 0.0, (-0.005, 0.161)) == pytest.approx(0.024)


def test_the_height_is_taken_above_the_landing() -> None:
    # On a tread 0.1 m up a sole at 0.124 m is 24 mm above its landing.
    height = late_landing(0.124, 0.1, 0.0, np.array([0.0, 0.1]), LANDING, SUPPORT, REACH)
    assert height == pytest.approx(0.024)


@pytest.mark.parametrize(
    "z, force",
    [
        (LATE_HEIGHT_M - 1e-4, 0.0),  # about at its landing: it lands
        (0.024, TOUCHDOWN_FORCE_N),  # loaded: it has landed
    ],
)
def test_a_foot_down_or_loaded_lands_as_planned(z: float, force: float) -> None:
    assert late(z, force, (0.0, 0.161)) is None


@pytest.mark.parametrize(
    "dcm",
    [
        (0.0, -0.161),  # the body falls towards the late foot: it is about to land
        (0.0, 0.0),
        (0.3, 0.0),  # forward, towards the landing 0.15 m ahead of the support foot
    ],
)
def test_no_wait_unless_the_body_moves_away_from_the_late_foot(
    dcm: tuple[float, float],
) -> None:
    assert late(0.024, 0.0, dcm) is None


def test_the_error_is_resolved_along_the_line_from_the_landing_to_the_support_foot() -> None:
    # The landing is 0.15 m ahead of the support foot: a backward error points away from
    # it too (0.3 m back resolves to 0.205 m away), a forward one towards it.
    assert late(0.024, 0.0, (-0.3, 0.0)) == pytest.approx(0.024)
    assert late(0.024, 0.0, (0.3, 0.0)) is None


def test_the_least_error_away_is_the_ankles_reach() -> None:
    # The error is resolved along the line from the landing to the support foot.
    towards = (SUPPORT - LANDING) / np.linalg.norm(SUPPORT - LANDING)
    assert late(0.024, 0.0, tuple(0.99 * REACH * towards)) is None
    assert late(0.024, 0.0, tuple(1.01 * REACH * towards)) == pytest.approx(0.024)
