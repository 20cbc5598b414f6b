"""Support polygons, signed distances and run metrics on synthetic states (no MuJoCo)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.metrics import RunMetrics, StateSeries, log_support_polygon, state_array
from walker.metrics import compute_metrics as _compute_metrics
from walker.planning.geometry import convex_hull, signed_distance_inside


def compute_metrics(states: list, sole_size_m: tuple) -> RunMetrics:
    """compute_metrics over log-layout state records."""
    return _compute_metrics(StateSeries.from_log(states), sole_size_m)


SOLE_SIZE_M = (0.24, 0.14)
TOLERANCE_M = 1e-12
TOLERANCE_MM = 1e-9


def feet(y_left_m: float = 0.1, y_right_m: float = -0.1, yaw_left: float = 0.0) -> dict:
    return {
        "left": {"pos": [0.0, y_left_m, 0.0], "yaw": yaw_left},
        "right": {"pos": [0.0, y_right_m, 0.0], "yaw": 0.0},
    }


def signed_area(polygon: np.ndarray) -> float:
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def test_hull_of_two_aligned_feet_is_a_rectangle() -> None:
    polygon = log_support_polygon(feet(), {"left": True, "right": True}, SOLE_SIZE_M)
    assert polygon.shape == (4, 2)
    assert signed_area(polygon) > 0  # counter-clockwise
    expected = {(0.12, 0.17), (-0.12, 0.17), (-0.12, -0.17), (0.12, -0.17)}
    assert {tuple(np.round(p, 12)) for p in polygon} == expected
    assert signed_area(polygon) == pytest.approx(0.24 * 0.34, abs=TOLERANCE_M)


def test_single_support_polygon_is_the_sole() -> None:
    polygon = log_support_polygon(feet(), {"left": False, "right": True}, SOLE_SIZE_M)
    assert signed_area(polygon) == pytest.approx(0.24 * 0.14)
    assert np.allclose(polygon.mean(axis=0), [0.0, -0.1])


def test_rotated_sole_polygon() -> None:
    polygon = log_support_polygon(feet(yaw_left=math.pi / 2), {"left": True}, SOLE_SIZE_M)
    extent = polygon.max(axis=0) - polygon.min(axis=0)
    assert extent == pytest.approx([0.14, 0.24])


def test_no_contact_gives_empty_polygon() -> None:
    polygon = log_support_polygon(feet(), {"left": False, "right": False}, SOLE_SIZE_M)
    assert polygon.shape == (0, 2)
    assert math.isnan(signed_distance_inside([0.0, 0.0], polygon))


def test_hull_drops_interior_and_collinear_points() -> None:
    points = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2], [1, 1], [0, 1]], dtype=float)
    hull = convex_hull(points)
    assert len(hull) == 4
    assert signed_area(hull) == pytest.approx(4.0)


def test_signed_distance_analytic() -> None:
    sole = log_support_polygon(feet(), {"right": True}, SOLE_SIZE_M)
    centre = [0.0, -0.1]
    assert signed_distance_inside(centre, sole) == pytest.approx(0.070, abs=TOLERANCE_M)
    outside_side = [0.0, -0.1 - 0.07 - 0.010]
    assert signed_distance_inside(outside_side, sole) == pytest.approx(-0.010, abs=TOLERANCE_M)
    outside_toe = [0.12 + 0.010, -0.1]
    assert signed_distance_inside(outside_toe, sole) == pytest.approx(-0.010, abs=TOLERANCE_M)
    outside_corner = [0.12 + 0.003, -0.1 + 0.07 + 0.004]
    assert signed_distance_inside(outside_corner, sole) == pytest.approx(-0.005, abs=TOLERANCE_M)
    near_toe = [0.12 - 0.02, -0.1]
    assert signed_distance_inside(near_toe, sole) == pytest.approx(0.020, abs=TOLERANCE_M)


def state(t: float, zmp_offset_m: tuple[float, float] | None, x_m: float = 0.0) -> dict:
    zmp_planned = [x_m, 0.0]
    zmp_measured = None if zmp_offset_m is None else [x_m + zmp_offset_m[0], zmp_offset_m[1]]
    return {
        "t": t,
        "com": [x_m, 0.0, 0.8],
        "com_planned": [1.1 * x_m, 0.0, 0.8],
        "zmp_reference": zmp_planned,
        "zmp_planned": zmp_planned,
        "zmp_measured": zmp_measured,
        "zmp_ft": None if zmp_measured is None else [zmp_measured[0], zmp_measured[1] + 0.002],
        "support": "double",
        "contact": {"left": True, "right": True},
        "feet": {
            "left": {"pos": [x_m, 0.1, 0.0], "yaw": 0.0},
            "right": {"pos": [x_m, -0.1, 0.0], "yaw": 0.0},
        },
    }


def test_constant_offset_gives_that_rms_and_max() -> None:
    offset_m = (0.003, 0.004)  # 5 mm
    states = [state(0.01 * i, offset_m, x_m=0.002 * i) for i in range(200)]
    states[50]["zmp_measured"] = None  # flight samples are skipped
    states[50]["zmp_ft"] = None
    metrics = compute_metrics(states, SOLE_SIZE_M)
    assert metrics.zmp_error_rms_mm == pytest.approx(5.0, abs=TOLERANCE_MM)
    assert metrics.zmp_error_max_mm == pytest.approx(5.0, abs=TOLERANCE_MM)
    assert metrics.ft_zmp_rms_mm == pytest.approx(2.0, abs=TOLERANCE_MM)
    # The ZMP is 3 mm ahead of the centre of a 0.24 x 0.34 m double-support rectangle.
    assert metrics.zmp_margin_min_mm == pytest.approx(120.0 - 3.0, abs=TOLERANCE_MM)
    assert metrics.distance_m == pytest.approx(0.398)
    assert metrics.distance_planned_m == pytest.approx(1.1 * 0.398)
    assert metrics.distance_error_ratio == pytest.approx(0.1 / 1.1)
    assert metrics.sim_time_s == pytest.approx(1.99)
    assert metrics.samples == 200
    assert metrics.contact_samples == 199


def test_zmp_outside_gives_negative_margin() -> None:
    states = [state(0.0, (0.13, 0.0))]
    assert compute_metrics(states, SOLE_SIZE_M).zmp_margin_min_mm == pytest.approx(-10.0)


def test_short_planned_distance_uses_floor() -> None:
    states = [state(0.0, (0.0, 0.0)), state(1.0, (0.0, 0.0), x_m=0.01)]
    metrics = compute_metrics(states, SOLE_SIZE_M)
    assert metrics.distance_error_ratio == pytest.approx(abs(0.01 - 0.011) / 0.1)


def test_empty_input_gives_nan() -> None:
    metrics = compute_metrics([], SOLE_SIZE_M)
    assert isinstance(metrics, RunMetrics)
    assert metrics.samples == 0 and metrics.contact_samples == 0
    for name in ("zmp_error_rms_mm", "zmp_margin_min_mm", "distance_m", "sim_time_s"):
        assert math.isnan(getattr(metrics, name))
    as_dict = metrics.as_dict()
    assert as_dict["zmp_error_rms_mm"] is None and as_dict["samples"] == 0


def test_all_flight_gives_nan_zmp_metrics() -> None:
    metrics = compute_metrics([state(0.0, None), state(0.1, None)], SOLE_SIZE_M)
    assert math.isnan(metrics.zmp_error_rms_mm) and math.isnan(metrics.ft_zmp_rms_mm)
    assert math.isnan(metrics.zmp_margin_min_mm)
    assert metrics.distance_m == 0.0


def test_state_array_fills_nan_for_null() -> None:
    arr = state_array([state(0.0, None), state(0.1, (0.0, 0.0), x_m=0.5)], "zmp_measured", 2)
    assert np.isnan(arr[0]).all() and arr[1] == pytest.approx([0.5, 0.0])
