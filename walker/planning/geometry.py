"""Plan-view geometry of the soles: rectangles, the support polygon, projections.

Pure numpy and plain floats. The support polygon is the convex hull of the soles in
contact; the ZMP must stay inside it, and the stabilizer clamps its ZMP command into it.
The helpers run once per control period on at most eight vertices, where numpy's
per-call overhead dominates, so the small loops are written in plain Python floats.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

SolePlacement = tuple[float, float, float]
"""A sole in plan view: centre x, y (m, world) and yaw (rad)."""


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points by Andrew's monotone chain.

    Args:
        points_xy: Points, shape (N, 2).

    Returns:
        Hull vertices counter-clockwise, without collinear points, shape (K, 2); fewer
        than three rows when the points are degenerate.
    """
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
    pos_world_sole: Sequence[float], yaw_rad: float, sole_size_m: Sequence[float]
) -> np.ndarray:
    """Corners of a sole rectangle on the ground.

    Args:
        pos_world_sole: Sole centre in the world; only x and y are used, m.
        yaw_rad: Sole yaw about the world z axis.
        sole_size_m: (length along the sole's x, width along its y), m.

    Returns:
        Corners counter-clockwise, shape (4, 2), m.
    """
    half_l, half_w = 0.5 * float(sole_size_m[0]), 0.5 * float(sole_size_m[1])
    local = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w], [half_l, -half_w]])
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    R_world_sole = np.array([[c, -s], [s, c]])
    return local @ R_world_sole.T + np.asarray(pos_world_sole, dtype=float)[:2]


def support_polygon(soles: Iterable[SolePlacement], sole_size_m: Sequence[float]) -> np.ndarray:
    """Support polygon: the convex hull of the given soles (those in contact).

    Args:
        soles: The soles in contact, each ``(x_m, y_m, yaw_rad)`` in the world.
        sole_size_m: Sole (length, width), m.

    Returns:
        Vertices counter-clockwise, shape (K, 2), m; shape (0, 2) with no sole.
    """
    corners = [sole_corners((x, y), yaw, sole_size_m) for x, y, yaw in soles]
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


Edges = list[tuple[float, float]]
"""A polygon's vertices or edge vectors as plain-float pairs."""


def shrunk_polygon(polygon: np.ndarray, margin_m: float) -> tuple[Edges, Edges]:
    """A convex polygon shrunk by a margin: each vertex moved ``margin_m`` towards the
    centroid (at most 90 % of the way), and the edge vectors of the result.

    Args:
        polygon: Convex polygon, counter-clockwise, shape (K, 2) with K >= 3, m.
        margin_m: The margin, m.

    Returns:
        ``(vertices, edges)`` as plain-float pairs; edge i runs from vertex i to i + 1.
    """
    verts = polygon.tolist()
    cx = sum(v[0] for v in verts) / len(verts)
    cy = sum(v[1] for v in verts) / len(verts)
    poly = []
    for vx, vy in verts:
        dx, dy = cx - vx, cy - vy
        n = math.hypot(dx, dy)
        f = min(margin_m / n, 0.9) if n > 0 else 0.0
        poly.append((vx + f * dx, vy + f * dy))
    edges = [
        (poly[(i + 1) % len(poly)][0] - vx, poly[(i + 1) % len(poly)][1] - vy)
        for i, (vx, vy) in enumerate(poly)
    ]
    return poly, edges


def project_into_shrunk(point: np.ndarray, poly: Edges, edges: Edges) -> np.ndarray:
    """The point itself if it lies inside :func:`shrunk_polygon`'s result, else the
    nearest point of its boundary."""
    px, py = float(point[0]), float(point[1])
    if all(
        ex * (py - vy) - ey * (px - vx) >= 0.0
        for (vx, vy), (ex, ey) in zip(poly, edges, strict=True)
    ):
        return np.array([px, py])
    best, best_d = (px, py), math.inf
    for (vx, vy), (ex, ey) in zip(poly, edges, strict=True):
        t = ((px - vx) * ex + (py - vy) * ey) / max(ex * ex + ey * ey, 1e-12)
        t = min(max(t, 0.0), 1.0)
        qx, qy = vx + t * ex, vy + t * ey
        dist = math.hypot(px - qx, py - qy)
        if dist < best_d:
            best, best_d = (qx, qy), dist
    return np.array(best)


def project_into_polygon(point: np.ndarray, polygon: np.ndarray, margin_m: float) -> np.ndarray:
    """Clamp a point into a convex polygon shrunk by a margin.

    Args:
        point: The point, shape (2,), m.
        polygon: Convex polygon, counter-clockwise, shape (K, 2), m.
        margin_m: How far inside the point must stay.

    Returns:
        The point itself if it lies ``margin_m`` inside, else the nearest point of the
        shrunk polygon (approximately: every vertex is moved ``margin_m`` towards the
        centroid, :func:`shrunk_polygon`). A polygon of fewer than three vertices leaves
        the point as it is.
    """
    if len(polygon) < 3:
        return np.asarray(point, dtype=float)
    return project_into_shrunk(point, *shrunk_polygon(polygon, margin_m))
