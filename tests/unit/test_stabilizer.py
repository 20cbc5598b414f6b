"""Stabilizer: polygon projection, DCM error, capture-point step offset, gains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.control.stabilizer import Stabilizer, StabilizerGains
from walker.errors import ConfigError
from walker.planning.geometry import project_into_polygon, signed_distance_inside

OMEGA = math.sqrt(9.81 / 0.8)
POSITION_TOLERANCE_M = 1e-12
MARGIN_M = 0.02
HALF_M = 0.1
SQUARE = np.array([[-HALF_M, -HALF_M], [HALF_M, -HALF_M], [HALF_M, HALF_M], [-HALF_M, HALF_M]])
# project_into_polygon shrinks by moving each vertex MARGIN_M towards the centroid (its
# documented approximation): a square's corners move along the diagonals, so its edges
# move in by MARGIN_M / sqrt(2).
SHRUNK_HALF_M = HALF_M - MARGIN_M / math.sqrt(2.0)
SHRUNK_SQUARE = SQUARE * (SHRUNK_HALF_M / HALF_M)


@pytest.mark.parametrize("point", [(0.0, 0.0), (0.05, -0.03), (-0.08, 0.08)])
def test_points_inside_the_shrunk_polygon_are_kept(point: tuple[float, float]) -> None:
    out = project_into_polygon(np.array(point), SQUARE, MARGIN_M)
    assert out == pytest.approx(point, abs=POSITION_TOLERANCE_M)


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((0.3, 0.0), (SHRUNK_HALF_M, 0.0)),  # beyond an edge: straight in
        ((0.095, 0.02), (SHRUNK_HALF_M, 0.02)),  # inside, but within the margin
        ((-0.05, -0.4), (-0.05, -SHRUNK_HALF_M)),
        ((0.5, 0.5), (SHRUNK_HALF_M, SHRUNK_HALF_M)),  # beyond a corner: to the corner
    ],
)
def test_points_outside_go_to_the_nearest_point_of_the_shrunk_boundary(
    point: tuple[float, float], expected: tuple[float, float]
) -> None:
    out = project_into_polygon(np.array(point), SQUARE, MARGIN_M)
    assert out == pytest.approx(expected, abs=POSITION_TOLERANCE_M)
    assert abs(signed_distance_inside(out.tolist(), SHRUNK_SQUARE)) < POSITION_TOLERANCE_M
    # The result is inside the original polygon, at least margin / sqrt(2) from its edges.
    assert signed_distance_inside(out.tolist(), SQUARE) >= MARGIN_M / math.sqrt(2.0) - 1e-12


def test_projection_onto_a_rotated_sole() -> None:
    yaw = math.radians(30.0)
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[0.12, 0.07], [-0.12, 0.07], [-0.12, -0.07], [0.12, -0.07]])  # CCW
    polygon = local @ np.array([[c, -s], [s, c]]).T
    far = 1.0 * np.array([c, s])  # far ahead along the sole's x
    out = project_into_polygon(far, polygon, MARGIN_M)
    assert signed_distance_inside(out.tolist(), polygon) > 0.0
    # Along the sole's axis: forward of the centre, on it laterally.
    assert float(np.dot(out, [c, s])) > 0.1
    assert abs(float(np.dot(out, [-s, c]))) < POSITION_TOLERANCE_M


def test_degenerate_polygon_returns_the_point() -> None:
    out = project_into_polygon(np.array([1.0, 2.0]), np.zeros((0, 2)), MARGIN_M)
    assert out == pytest.approx([1.0, 2.0])


def test_dcm_error_is_position_plus_velocity_over_omega() -> None:
    stabilizer = Stabilizer(StabilizerGains(), OMEGA)
    com_meas = np.array([0.02, -0.01, 0.8])
    vel_meas = np.array([0.3, 0.1, 0.0])
    com_ref = np.array([0.01, 0.0, 0.8])
    vel_ref = np.array([0.2, -0.05, 0.0])
    expected = np.array([0.01 + 0.1 / OMEGA, -0.01 + 0.15 / OMEGA])
    error = stabilizer.dcm_error(com_meas, vel_meas, com_ref, vel_ref)
    assert error == pytest.approx(expected, abs=POSITION_TOLERANCE_M)


def test_step_offset_is_zero_within_the_ankle_reach() -> None:
    gains = StabilizerGains()
    stabilizer = Stabilizer(gains, OMEGA)
    within = np.array([0.6, 0.8]) * gains.ankle_reach_m
    assert np.all(stabilizer.step_offset(within, 0.5) == 0.0)
    disabled = Stabilizer(StabilizerGains(step_adjustment=False), OMEGA)
    assert np.all(disabled.step_offset(np.array([0.1, 0.0]), 0.5) == 0.0)


def test_step_offset_grows_as_exp_omega_t_beyond_the_reach() -> None:
    gains = StabilizerGains(max_step_offset_m=10.0)
    stabilizer = Stabilizer(gains, OMEGA)
    direction = np.array([0.6, -0.8])
    error = direction * (gains.ankle_reach_m + 0.01)
    for t_s in (0.0, 0.2, 0.5):
        offset = stabilizer.step_offset(error, t_s)
        expected = direction * 0.01 * math.exp(OMEGA * t_s)
        assert offset == pytest.approx(expected, abs=POSITION_TOLERANCE_M)
    ratio = np.linalg.norm(stabilizer.step_offset(error, 0.6)) / np.linalg.norm(
        stabilizer.step_offset(error, 0.1)
    )
    assert ratio == pytest.approx(math.exp(OMEGA * 0.5), rel=1e-12)


def test_step_offset_is_capped() -> None:
    gains = StabilizerGains(max_step_offset_m=0.15)
    offset = Stabilizer(gains, OMEGA).step_offset(np.array([0.0, 0.2]), 0.7)
    assert offset == pytest.approx([0.0, 0.15], abs=POSITION_TOLERANCE_M)


@pytest.mark.parametrize("dcm_gain", [1.0, 0.5, 0.0, -2.0])
def test_gains_reject_dcm_gain_at_most_one(dcm_gain: float) -> None:
    with pytest.raises(ConfigError, match="dcm_gain"):
        StabilizerGains(dcm_gain=dcm_gain)


def test_zmp_command_is_dcm_feedback_when_inside() -> None:
    gains = StabilizerGains(dcm_gain=2.5, ankle_damping=False)
    stabilizer = Stabilizer(gains, OMEGA)
    error = np.array([0.01, -0.004])
    out = stabilizer.update(0.005, np.array([0.0, 0.02]), error, SQUARE, feet={}, zmp_measured=None)
    assert out.zmp_command == pytest.approx([0.025, 0.01], abs=POSITION_TOLERANCE_M)
    assert out.dcm_error == pytest.approx(error)
