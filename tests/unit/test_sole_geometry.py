"""Signed separation of two sole rectangles: analytic cases and properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from walker.planning.sole_geometry import SoleRectangle, signed_separation_m

DISTANCE_TOLERANCE_M = 1e-12
SOLE_L, SOLE_W = 0.24, 0.14


def sole(x: float, y: float, yaw_deg: float = 0.0, length=SOLE_L, width=SOLE_W):
    return SoleRectangle(x, y, math.radians(yaw_deg), length, width)


@pytest.mark.parametrize(
    ("b", "expected_m"),
    [
        (sole(0.30, 0.0), 0.06),  # in line, 6 cm between heel and toe
        (sole(0.0, 0.16), 0.02),  # side by side at the stance width
        (sole(0.34, 0.24), math.hypot(0.10, 0.10)),  # corner to corner: not the SAT gap
        (sole(0.24, 0.0), 0.0),  # touching end to end
        (sole(0.10, 0.14), 0.0),  # touching side to side, shifted
        (sole(0.0, 0.10), -0.04),  # overlapping by 4 cm across
        (sole(0.20, 0.10), -0.04),  # 4 cm along, 4 cm across: depth is the smaller
        (sole(0.0, 0.0), -0.14),  # coincident: move one by its width
    ],
)
def test_axis_aligned_soles(b: SoleRectangle, expected_m: float) -> None:
    a = sole(0.0, 0.0)
    assert signed_separation_m(a, b) == pytest.approx(expected_m, abs=DISTANCE_TOLERANCE_M)
    assert signed_separation_m(b, a) == pytest.approx(expected_m, abs=DISTANCE_TOLERANCE_M)


def test_square_rotated_45_deg() -> None:
    """A unit square rotated 45 deg at (d, 0) beside an axis-aligned unit square."""
    a = SoleRectangle(0.0, 0.0, 0.0, 1.0, 1.0)
    half_diagonal = math.sqrt(0.5)
    # Apart: the rotated square's left vertex is d - sqrt(2)/2 from the centre line.
    b = SoleRectangle(2.0, 0.0, math.pi / 4, 1.0, 1.0)
    assert signed_separation_m(a, b) == pytest.approx(2.0 - half_diagonal - 0.5, abs=1e-12)
    # Touching at the vertex.
    b = SoleRectangle(0.5 + half_diagonal, 0.0, math.pi / 4, 1.0, 1.0)
    assert signed_separation_m(a, b) == pytest.approx(0.0, abs=1e-12)
    # Overlapping: the vertex pokes 0.5 + sqrt(2)/2 - 1 into a; along the 45 deg axes
    # the overlap is larger (0.5), so the depth is the vertex's.
    b = SoleRectangle(1.0, 0.0, math.pi / 4, 1.0, 1.0)
    assert signed_separation_m(a, b) == pytest.approx(-(0.5 + half_diagonal - 1.0), abs=1e-12)
    # Diagonally apart, vertex of a to edge of b: distance along the 45 deg direction.
    b = SoleRectangle(2.0, 2.0, math.pi / 4, 1.0, 1.0)
    expected = 2.0 * math.sqrt(2.0) - half_diagonal - 0.5
    assert signed_separation_m(a, b) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize(
    ("x", "yaw_rad", "expected_m"),
    [
        (0.0, 0.0, -0.55),  # centred: 0.5 + 0.05 to get out either way
        (0.3, 0.0, -0.25),  # off-centre: out through the nearer side
        (-0.2, 0.0, -0.35),
        # Rotated by 0.3 rad its half-extent along x is 0.05 (cos 0.3 + sin 0.3).
        (0.3, 0.3, -(0.5 + 0.05 * (math.cos(0.3) + math.sin(0.3)) - 0.3)),
    ],
)
def test_nested_rectangle_depth_is_the_shortest_way_out(
    x: float, yaw_rad: float, expected_m: float
) -> None:
    big = SoleRectangle(0.0, 0.0, 0.0, 1.0, 1.0)
    small = SoleRectangle(x, 0.0, yaw_rad, 0.1, 0.1)
    assert signed_separation_m(big, small) == pytest.approx(expected_m, abs=1e-12)
    assert signed_separation_m(small, big) == pytest.approx(expected_m, abs=1e-12)


def _boundary(r: SoleRectangle, n: int) -> np.ndarray:
    corners = r.corners()
    t = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
    return np.concatenate(
        [c0 + t * (c1 - c0) for c0, c1 in zip(corners, np.roll(corners, -1, 0), strict=True)]
    )


poses = st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-math.pi, math.pi))
sizes = st.tuples(st.floats(0.05, 0.4), st.floats(0.05, 0.4))


@settings(max_examples=200, deadline=None)
@given(pose_a=poses, size_a=sizes, pose_b=poses, size_b=sizes, shift=poses)
def test_separation_is_symmetric_rigid_and_matches_sampled_boundaries(
    pose_a, size_a, pose_b, size_b, shift
) -> None:
    a = SoleRectangle(*pose_a, *size_a)
    b = SoleRectangle(*pose_b, *size_b)
    d = signed_separation_m(a, b)
    assert signed_separation_m(b, a) == pytest.approx(d, abs=1e-12)
    # The same rigid motion of both leaves it unchanged.
    dx, dy, dyaw = shift
    c, s = math.cos(dyaw), math.sin(dyaw)

    def moved(r: SoleRectangle) -> SoleRectangle:
        return r._replace(
            x_m=c * r.x_m - s * r.y_m + dx, y_m=s * r.x_m + c * r.y_m + dy, yaw_rad=r.yaw_rad + dyaw
        )

    assert signed_separation_m(moved(a), moved(b)) == pytest.approx(d, abs=1e-9)
    if d > 0:
        # Apart: the distance between densely sampled boundaries, from above.
        pa, pb = _boundary(a, 100), _boundary(b, 100)
        sampled = float(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)))
        assert d <= sampled + 1e-12
        assert sampled - d <= 4e-3  # spacing of the samples: at most 0.4 m / 100
    else:
        # Overlapping: the depth is the smallest overlap of the projections over all
        # directions (convex sets), here over a dense fan of directions.
        # The fan's spacing (pi / 4000 rad) times the radii (< 0.6 m) bounds the error.
        sampled = _min_projection_overlap(a, b)
        assert -d <= sampled + 1e-12
        assert sampled - (-d) <= 1e-3


def _min_projection_overlap(a: SoleRectangle, b: SoleRectangle) -> float:
    phi = np.linspace(0.0, math.pi, 4001)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)

    def radius(r: SoleRectangle) -> np.ndarray:
        e1 = np.array([math.cos(r.yaw_rad), math.sin(r.yaw_rad)])
        e2 = np.array([-e1[1], e1[0]])
        return 0.5 * r.length_m * np.abs(u @ e1) + 0.5 * r.width_m * np.abs(u @ e2)

    centres = np.array([b.x_m - a.x_m, b.y_m - a.y_m])
    return float(np.min(radius(a) + radius(b) - np.abs(u @ centres)))
