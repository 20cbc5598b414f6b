"""Sole rectangles in plan view and the signed distance between two of them.

A sole is a rectangle of length :math:`L` (along its heading) and width :math:`W`,
centred at :math:`c` and rotated by the yaw :math:`\\psi` about +z. Its axes are
:math:`e_1 = (\\cos\\psi, \\sin\\psi)` and :math:`e_2 = (-\\sin\\psi, \\cos\\psi)`.

The signed separation of two rectangles :math:`A, B` is

- when they are apart, the Euclidean distance between them (positive);
- when they touch, zero;
- when they overlap, minus the penetration depth: the length of the shortest
  translation that separates them.

Both follow from the separating axis theorem. Along a unit axis :math:`u` a rectangle
projects onto an interval of centre :math:`c \\cdot u` and radius
:math:`r(u) = \\tfrac{L}{2} |e_1 \\cdot u| + \\tfrac{W}{2} |e_2 \\cdot u|`, and

.. math::

    g(u) = |(c_B - c_A) \\cdot u| - r_A(u) - r_B(u)

is the gap between the two intervals. For convex polygons in the plane it is enough
to test the edge normals of both (the four axes :math:`e_{1,2}` of A and B):
if :math:`\\max_u g(u) \\le 0` the rectangles overlap and :math:`\\max_u g(u)` is minus
the penetration depth (the Minkowski difference has its edges along those normals).
If :math:`\\max_u g(u) > 0` they are apart, and the exact distance is the smallest
distance from a corner of one to the other rectangle (the closest pair of two disjoint
convex polygons always involves a vertex), which is at least :math:`\\max_u g(u)`.

Everything is plain floats: one call costs a few microseconds, so it can run per step
or per control period.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class SoleRectangle(NamedTuple):
    """A sole rectangle in plan view, world frame.

    Attributes:
        x_m: Centre along world x.
        y_m: Centre along world y.
        yaw_rad: Heading of the length axis about world z.
        length_m: Size along the heading.
        width_m: Size across the heading.
    """

    x_m: float
    y_m: float
    yaw_rad: float
    length_m: float
    width_m: float

    def corners(self) -> np.ndarray:
        """Corners in the world frame, counter-clockwise from front-left, shape (4, 2)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        hl, hw = 0.5 * self.length_m, 0.5 * self.width_m
        local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        R_world_sole = np.array([[c, -s], [s, c]])
        return np.array([self.x_m, self.y_m]) + local @ R_world_sole.T


def _corners(r: SoleRectangle) -> list[tuple[float, float]]:
    c, s = math.cos(r.yaw_rad), math.sin(r.yaw_rad)
    hl, hw = 0.5 * r.length_m, 0.5 * r.width_m
    return [
        (r.x_m + c * u - s * v, r.y_m + s * u + c * v)
        for u, v in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))
    ]


def _point_to_rectangle_m(px: float, py: float, r: SoleRectangle) -> float:
    """Distance from a point to a rectangle (0 inside): clamp in the sole frame."""
    c, s = math.cos(r.yaw_rad), math.sin(r.yaw_rad)
    dx, dy = px - r.x_m, py - r.y_m
    u, v = c * dx + s * dy, -s * dx + c * dy
    du = max(abs(u) - 0.5 * r.length_m, 0.0)
    dv = max(abs(v) - 0.5 * r.width_m, 0.0)
    return math.hypot(du, dv)


def axis_gap_m(a: SoleRectangle, b: SoleRectangle) -> float:
    """Largest gap between the projections of ``a`` and ``b`` over the four SAT axes.

    Positive: a separating axis exists (a lower bound of the distance). Zero or
    negative: the rectangles touch or overlap, and the value is minus the penetration
    depth.
    """
    dx, dy = b.x_m - a.x_m, b.y_m - a.y_m
    ca, sa = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    cb, sb = math.cos(b.yaw_rad), math.sin(b.yaw_rad)
    ha_l, ha_w = 0.5 * a.length_m, 0.5 * a.width_m
    hb_l, hb_w = 0.5 * b.length_m, 0.5 * b.width_m
    # Cosine and sine of the yaw of b relative to a: the cross projections of the axes.
    cr = ca * cb + sa * sb
    sr = ca * sb - sa * cb
    acr, asr = abs(cr), abs(sr)
    gaps = (
        # a's axes e1 = (ca, sa), e2 = (-sa, ca)
        abs(ca * dx + sa * dy) - ha_l - (hb_l * acr + hb_w * asr),
        abs(-sa * dx + ca * dy) - ha_w - (hb_l * asr + hb_w * acr),
        # b's axes
        abs(cb * dx + sb * dy) - hb_l - (ha_l * acr + ha_w * asr),
        abs(-sb * dx + cb * dy) - hb_w - (ha_l * asr + ha_w * acr),
    )
    return max(gaps)


def signed_separation_m(a: SoleRectangle, b: SoleRectangle) -> float:
    """Signed distance between two rectangles in plan view.

    Args:
        a: One rectangle.
        b: The other.

    Returns:
        The distance between them when apart (> 0), 0 when touching, and minus the
        penetration depth when they overlap (< 0), in metres. Symmetric in a and b.
    """
    gap = axis_gap_m(a, b)
    if gap <= 0.0:
        return gap
    distance = min(_point_to_rectangle_m(px, py, b) for px, py in _corners(a))
    return min(distance, *(_point_to_rectangle_m(px, py, a) for px, py in _corners(b)))
