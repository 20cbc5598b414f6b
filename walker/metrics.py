"""Run metrics computed from ``/walker/state`` records.

``walker run`` computes them live from the records it logs and ``walker report``
recomputes them from the log, with the same functions, so both print the same numbers.
Everything here is numpy on plain records (see ``logs/README.md`` for the fields).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

_FEET = ("left", "right")
_MIN_PLANNED_DISTANCE_M = 0.1  # below this the ratio would blow up on a stand-still run


def state_array(states: Sequence[Mapping[str, Any]], key: str, dim: int) -> np.ndarray:
    """Stack one vector field of the state records.

    Args:
        states: ``/walker/state`` records.
        key: The field (``"com"``, ``"zmp_measured"``, ...).
        dim: Its length; only the first ``dim`` components are kept.

    Returns:
        Array of shape (N, dim), with NaN rows where the field is null or missing.
    """
    out = np.full((len(states), dim), np.nan)
    for i, state in enumerate(states):
        value = state.get(key)
        if value is not None:
            out[i] = np.asarray(value, dtype=float)[:dim]
    return out


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points by Andrew's monotone chain.

    Args:
        points_xy: Points, shape (N, 2).

    Returns:
        Hull vertices counter-clockwise, without collinear points, shape (K, 2); fewer
        than three rows when the points are degenerate.
    """
    # Plain Python floats: for the handful of points of two soles this is several times
    # faster than numpy's per-element overhead (the loop builds one hull per period).
    pts = sorted(set(map(tuple, np.asarray(points_xy, dtype=float).reshape(-1, 2).tolist())))
    if len(pts) < 3:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def half(sequence: list[tuple[float, float]]) -> list[tuple[float, float]]:
        chain: list[tuple[float, float]] = []
        for p in sequence:
            while len(chain) >= 2:
                (ox, oy), (ax, ay) = chain[-2], chain[-1]
                if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) > 0.0:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def sole_corners(
    pos_world_sole: Sequence[float], yaw: float, sole_size_m: Sequence[float]
) -> np.ndarray:
    """Corners of a sole rectangle on the ground.

    Args:
        pos_world_sole: Sole centre in the world; only x and y are used, m.
        yaw: Sole yaw about the world z axis, rad.
        sole_size_m: (length along the sole's x, width along its y), m.

    Returns:
        Corners counter-clockwise, shape (4, 2), m.
    """
    half_l, half_w = 0.5 * float(sole_size_m[0]), 0.5 * float(sole_size_m[1])
    local = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w], [half_l, -half_w]])
    c, s = math.cos(yaw), math.sin(yaw)
    R_world_sole = np.array([[c, -s], [s, c]])
    return local @ R_world_sole.T + np.asarray(pos_world_sole, dtype=float)[:2]


def support_polygon(
    feet: Mapping[str, Mapping[str, Any]],
    contact: Mapping[str, bool],
    sole_size_m: Sequence[float],
) -> np.ndarray:
    """Support polygon: convex hull of the soles in contact.

    Args:
        feet: ``{"left": {"pos": [x, y, z], "yaw": rad}, "right": {...}}``, world frame.
        contact: ``{"left": bool, "right": bool}``.
        sole_size_m: Sole (length, width), m.

    Returns:
        Vertices counter-clockwise, shape (K, 2), m; shape (0, 2) with no foot in contact.
    """
    corners = [
        sole_corners(feet[side]["pos"], float(feet[side]["yaw"]), sole_size_m)
        for side in _FEET
        if contact.get(side, False)
    ]
    if not corners:
        return np.zeros((0, 2))
    return convex_hull(np.vstack(corners))


def signed_distance_inside(point_xy: Sequence[float], polygon: np.ndarray) -> float:
    """Signed distance from a point to the boundary of a convex polygon.

    Args:
        point_xy: The point, m.
        polygon: Convex polygon, counter-clockwise, shape (K, 2), m.

    Returns:
        The distance to the nearest edge, positive inside and negative outside, m. NaN
        for an empty polygon; a polygon of one or two points has no inside.
    """
    poly = np.asarray(polygon, dtype=float).reshape(-1, 2)
    p = np.asarray(point_xy, dtype=float)[:2]
    if len(poly) == 0:
        return math.nan
    if len(poly) == 1:
        return -float(np.linalg.norm(p - poly[0]))
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    ap = p - a
    length_sq = np.einsum("ij,ij->i", ab, ab)
    s = np.clip(np.einsum("ij,ij->i", ap, ab) / np.where(length_sq > 0, length_sq, 1.0), 0, 1)
    distance = float(np.min(np.linalg.norm(ap - s[:, None] * ab, axis=1)))
    # Inside a counter-clockwise convex polygon the point is left of every edge.
    cross = ab[:, 0] * ap[:, 1] - ab[:, 1] * ap[:, 0]
    inside = len(poly) >= 3 and bool(np.all(cross >= 0.0))
    return distance if inside else -distance


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run. NaN where the run gives nothing to measure.

    Attributes:
        zmp_error_rms_mm: RMS of |measured ZMP - planned ZMP|, mm.
        zmp_error_max_mm: Max of |measured ZMP - planned ZMP|, mm.
        zmp_margin_min_mm: Min signed distance of the measured ZMP inside the measured
            support polygon, mm (negative: it left the polygon).
        ft_zmp_rms_mm: RMS of |F/T ZMP - measured ZMP| where both exist, mm.
        distance_m: Horizontal distance from the first to the last measured CoM, m.
        distance_planned_m: The same for the planned CoM, m.
        distance_error_ratio: |distance_m - distance_planned_m| / max(distance_planned_m,
            0.1 m).
        sim_time_s: Time of the last state, s.
        samples: Number of states.
        contact_samples: Number of states with a measured ZMP (a foot on the ground).
    """

    zmp_error_rms_mm: float
    zmp_error_max_mm: float
    zmp_margin_min_mm: float
    ft_zmp_rms_mm: float
    distance_m: float
    distance_planned_m: float
    distance_error_ratio: float
    sim_time_s: float
    samples: int
    contact_samples: int

    def as_dict(self) -> dict[str, float | int | None]:
        """The fields as plain Python numbers, with NaN as ``None`` so it dumps as JSON."""
        return {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in asdict(self).items()
        }


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2))) if values.size else math.nan


def _max(values: np.ndarray) -> float:
    return float(np.max(values)) if values.size else math.nan


def _xy_distance(xy: np.ndarray) -> float:
    if len(xy) == 0:
        return math.nan
    return float(np.linalg.norm(xy[-1] - xy[0]))


def compute_metrics(
    states: Sequence[Mapping[str, Any]], sole_size_m: Sequence[float]
) -> RunMetrics:
    """Compute the run metrics from the state records.

    The ZMP metrics use the samples whose ``zmp_measured`` is not null:

    .. math::

        e_k = \\lVert z^{meas}_k - z^{plan}_k \\rVert, \\quad
        \\mathrm{rms} = \\sqrt{\\tfrac{1}{K} \\textstyle\\sum_k e_k^2}

    Args:
        states: ``/walker/state`` records in time order.
        sole_size_m: Sole (length, width), m.

    Returns:
        The metrics; fields without data are NaN. Never raises on empty input.
    """
    n = len(states)
    zmp_measured = state_array(states, "zmp_measured", 2)
    zmp_planned = state_array(states, "zmp_planned", 2)
    zmp_ft = state_array(states, "zmp_ft", 2)
    has_zmp = ~np.isnan(zmp_measured).any(axis=1)

    error_m = np.linalg.norm(zmp_measured - zmp_planned, axis=1)[has_zmp]
    error_m = error_m[~np.isnan(error_m)]

    both = has_zmp & ~np.isnan(zmp_ft).any(axis=1)
    ft_error_m = np.linalg.norm(zmp_ft[both] - zmp_measured[both], axis=1)

    margins_m = []
    for i in np.flatnonzero(has_zmp):
        state = states[int(i)]
        feet, contact = state.get("feet"), state.get("contact")
        if not feet or not contact:
            continue
        polygon = support_polygon(feet, contact, sole_size_m)
        margin = signed_distance_inside(zmp_measured[i], polygon)
        if not math.isnan(margin):
            margins_m.append(margin)

    com = state_array(states, "com", 2)
    com_planned = state_array(states, "com_planned", 2)
    distance_m = _xy_distance(com)
    distance_planned_m = _xy_distance(com_planned)
    ratio = abs(distance_m - distance_planned_m) / max(distance_planned_m, _MIN_PLANNED_DISTANCE_M)

    return RunMetrics(
        zmp_error_rms_mm=1e3 * _rms(error_m),
        zmp_error_max_mm=1e3 * _max(error_m),
        zmp_margin_min_mm=1e3 * float(np.min(margins_m)) if margins_m else math.nan,
        ft_zmp_rms_mm=1e3 * _rms(ft_error_m),
        distance_m=distance_m,
        distance_planned_m=distance_planned_m,
        distance_error_ratio=float(ratio),
        sim_time_s=float(states[-1].get("t", math.nan)) if n else math.nan,
        samples=n,
        contact_samples=int(np.count_nonzero(has_zmp)),
    )
