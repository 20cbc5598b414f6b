"""Footsteps on known terrain: the sole-fit measure against analytic cases, and the fit
that moves a landing along its heading onto one surface (no MuJoCo)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from walker.planning.footsteps import ClippedStep, ClipReason, Footstep, StepLimits
from walker.planning.footsteps.terrain_fit import (
    FIT_SEARCH_M,
    FIT_TOLERANCE_M,
    fit_footstep,
    sole_misfit_m,
)
from walker.terrain import Slope, Stairs, Terrain

LIMITS = StepLimits()  # the HRP-2L's 0.24 x 0.14 m sole
STAIRS = Terrain((Stairs(0.575, 0.10, 0.25, 4, landing_m=0.5),))
SLOPE = Terrain((Slope(0.575, math.radians(10.0), 1.0, landing_m=0.5),))


def test_a_sole_on_one_tread_fits_and_one_across_a_riser_misfits_by_the_rise() -> None:
    on_tread = Footstep("left", 0.70, 0.08, 0.0)  # the first tread: 0.575 .. 0.825
    assert sole_misfit_m(STAIRS, on_tread, LIMITS) == pytest.approx(0.0, abs=1e-12)
    across = Footstep("left", 0.575, 0.08, 0.0)  # centred on the first riser
    assert sole_misfit_m(STAIRS, across, LIMITS) == pytest.approx(0.10, abs=1e-9)


def test_a_sole_on_the_incline_fits_its_plane_and_one_over_the_knee_does_not() -> None:
    on_incline = Footstep("left", 1.0, 0.08, 0.0)
    assert sole_misfit_m(SLOPE, on_incline, LIMITS) < 1e-9
    # Centred on the knee at the foot of the incline: the heel is on the floor, the toe
    # 0.12 m up the incline, and the centre's normal is the floor's.
    knee = Footstep("left", 0.575, 0.08, 0.0)
    expected = 0.12 * math.tan(math.radians(10.0))
    assert sole_misfit_m(SLOPE, knee, LIMITS) == pytest.approx(expected, rel=1e-6)


def test_a_fitting_landing_is_returned_as_it_was() -> None:
    support = Footstep("right", 0.45, -0.08, 0.0)
    clipped = ClippedStep(Footstep("left", 0.70, 0.08, 0.0), None)
    assert fit_footstep(STAIRS, support, clipped, LIMITS) is clipped


@given(x=st.floats(0.30, 3.5), y=st.floats(-0.05, 0.05), yaw=st.floats(-0.3, 0.3))
def test_a_fitted_landing_lies_on_one_surface_or_is_refused(x: float, y: float, yaw: float) -> None:
    """Wherever the planner puts a landing 0.2 m ahead of its support foot, the fit
    leaves it on one surface, within the reach, moved along its own heading by at most
    the search distance; or refuses it, unmoved, as ``terrain_unfit``."""
    support = Footstep("right", x - 0.2 * math.cos(yaw), y - 0.08, yaw)
    desired = Footstep("left", x, y + 0.08, yaw)
    fitted = fit_footstep(STAIRS, support, ClippedStep(desired, None), LIMITS)
    step = fitted.step
    moved = math.hypot(step.x_m - desired.x_m, step.y_m - desired.y_m)
    if fitted.clip is None:
        assert step == desired
        assert sole_misfit_m(STAIRS, step, LIMITS) <= FIT_TOLERANCE_M
        return
    reasons = fitted.clip.reasons
    if ClipReason.TERRAIN_UNFIT in reasons:
        assert step == desired
        return
    assert reasons == (ClipReason.TERRAIN,)
    assert sole_misfit_m(STAIRS, step, LIMITS) <= FIT_TOLERANCE_M
    assert moved <= FIT_SEARCH_M + 1e-9
    along = (step.x_m - desired.x_m) * math.sin(yaw) - (step.y_m - desired.y_m) * math.cos(yaw)
    assert along == pytest.approx(0.0, abs=1e-9)  # along the heading only
    assert step.yaw_rad == desired.yaw_rad


def test_treads_shorter_than_the_sole_refuse_the_landing() -> None:
    """0.2 m treads under a 0.24 m sole: no tread fits, and the floor behind and the
    landing ahead are beyond the search, so the landing is kept and marked."""
    narrow = Terrain((Stairs(0.575, 0.10, 0.20, 4, landing_m=0.5),))
    support = Footstep("right", 0.60, -0.08, 0.0)
    desired = Footstep("left", 0.80, 0.08, 0.0)
    fitted = fit_footstep(narrow, support, ClippedStep(desired, None), LIMITS)
    assert fitted.step == desired
    assert fitted.clip is not None and fitted.clip.reasons == (ClipReason.TERRAIN_UNFIT,)
    assert fitted.clip.applied.sx_m == pytest.approx(0.2)
