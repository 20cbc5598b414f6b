"""Ground that is not flat: the terrain features a scenario's ``[terrain]`` table lays.

Every feature lies across the walking direction, at a distance ``start_x_m`` along the
world x axis, centred on y = 0 over ``width_m``; the robot starts on the flat floor at
x = 0. Each one knows its own ground height :math:`z = h(x, y)` (metres above the
floor, zero outside it) and its slope :math:`\\nabla h`, so the same record builds the
MuJoCo geometry (:mod:`walker.robots.terrain_build`), draws the log's scene and answers the
planner's terrain query (:class:`~walker.terrain.terrain.Terrain`).

The features (pure numpy; no MuJoCo here):

* :class:`Step`: a platform ``rise_m`` high and ``length_m`` long: up, then down;
* :class:`Stairs`: ``count`` risers of ``rise_m`` up (treads ``run_m`` deep), a landing
  on top of the last, and as many risers down (unless ``down`` is false: the feature
  then ends with the landing);
* :class:`Slope`: an incline of ``angle_rad`` over ``length_m``, a landing, and the
  same incline down (unless ``down`` is false);
* :class:`Rough`: a height field of ``length_m`` x ``width_m``, seeded, whose surface
  lies ``amplitude_m`` above and below its mean level ``amplitude_m`` (so between the
  floor and twice the amplitude), eased in from the floor over ``ramp_m``;
* :class:`Friction`: the floor's friction coefficient (a friction region needs a
  surface of its own: give ``mu_ground`` to any other feature instead).

``known`` says whether the planner is told of a feature. A rough patch and the
floor's friction are never planned for, so they must be unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from walker.validation import check_range, require

Kind = Literal["step", "stairs", "slope", "rough", "friction"]

START_X_MIN_M = 0.3
"""The robot stands on the flat floor around x = 0: a feature starts this far out, m."""
WIDTH_MAX_M = 20.0
HFIELD_NODES_MAX = 250_000
"""The most grid nodes of a rough patch (500 x 500): MuJoCo's height field of a larger
grid takes minutes to build and collide."""
"""Widest (and longest) feature, m."""
SLOPE_ANGLE_MAX_DEG = 20.0
"""Steepest slope a scenario may give, deg."""
FLOOR_MU = 1.0
"""The flat floor's sliding friction coefficient (the sole's, which sets the contact)."""


def _check_common(start_x_m: float, width_m: float, mu_ground: float | None) -> None:
    check_range("start_x_m", start_x_m, START_X_MIN_M, 100.0, unit="m")
    check_range("width_m", width_m, 0.5, WIDTH_MAX_M, unit="m")
    if mu_ground is not None:
        check_range("mu_ground", mu_ground, 0.05, 2.0)


def _inside_y(y: np.ndarray, width_m: float) -> np.ndarray:
    return np.abs(y) <= 0.5 * width_m


@dataclass(frozen=True)
class Step:
    """A single step: a platform ``rise_m`` high from ``start_x_m``, ``length_m`` long.

    Attributes:
        start_x_m: Where the riser stands, along x, m.
        rise_m: Height of the platform, m.
        length_m: Length of the platform along x, m (the robot steps down at its end).
        width_m: Width along y, centred on y = 0, m.
        known: The planner is told of it.
        mu_ground: The platform's friction coefficient; ``None``: the floor's.
    """

    start_x_m: float
    rise_m: float
    length_m: float = 3.0
    width_m: float = 2.0
    known: bool = False
    mu_ground: float | None = None
    kind: Literal["step"] = field(default="step", init=False)

    def __post_init__(self) -> None:
        _check_common(self.start_x_m, self.width_m, self.mu_ground)
        check_range("rise_m", self.rise_m, 0.0, 0.3, low_open=True, unit="m")
        check_range("length_m", self.length_m, 0.3, WIDTH_MAX_M, unit="m")

    @property
    def end_x_m(self) -> float:
        """Where the feature ends along x, m."""
        return self.start_x_m + self.length_m

    def boxes(self) -> list[tuple[float, float, float]]:
        """The solid boxes ``(x_start_m, x_end_m, top_z_m)`` that make it."""
        return [(self.start_x_m, self.end_x_m, self.rise_m)]

    def height_m(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height above the floor at ``(x, y)`` (arrays of one shape), m."""
        return _boxes_height(self.boxes(), self.width_m, x, y)

    def gradient(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:math:`\\nabla h`, shape ``x.shape + (2,)``: zero on treads and the floor."""
        return np.zeros((*np.shape(x), 2))


@dataclass(frozen=True)
class Stairs:
    """``count`` risers up, a landing, and ``count`` risers down (``down``).

    Attributes:
        start_x_m: Where the first riser stands, m.
        rise_m: Height of each riser, m.
        run_m: Depth of each tread along x, m.
        count: Risers up (and down): ``count - 1`` treads between the floor and the
            landing.
        landing_m: Length of the top landing, m.
        down: Go down as many after the landing; else the feature ends with the
            landing, a drop to the floor.
        width_m: Width along y, m.
        known: The planner is told of it.
        mu_ground: The treads' friction coefficient; ``None``: the floor's.
    """

    start_x_m: float
    rise_m: float
    run_m: float
    count: int
    landing_m: float = 0.5
    down: bool = True
    width_m: float = 2.0
    known: bool = False
    mu_ground: float | None = None
    kind: Literal["stairs"] = field(default="stairs", init=False)

    def __post_init__(self) -> None:
        _check_common(self.start_x_m, self.width_m, self.mu_ground)
        check_range("rise_m", self.rise_m, 0.0, 0.25, low_open=True, unit="m")
        check_range("run_m", self.run_m, 0.1, 2.0, unit="m")
        require(
            isinstance(self.count, int) and 1 <= self.count <= 50,
            "count",
            f"got {self.count!r}; allowed an integer in [1, 50]",
        )
        check_range("landing_m", self.landing_m, 0.1, WIDTH_MAX_M, unit="m")

    @property
    def end_x_m(self) -> float:
        """Where the feature ends along x, m."""
        n_down = self.count - 1 if self.down else 0
        return self.start_x_m + (self.count + n_down - 1) * self.run_m + self.landing_m

    def boxes(self) -> list[tuple[float, float, float]]:
        """The solid boxes ``(x_start_m, x_end_m, top_z_m)``, side by side: the
        ``count - 1`` treads up, the landing (the ``count``-th riser's top), and the
        ``count - 1`` treads down; the last riser down drops to the floor."""
        x, out = self.start_x_m, []
        for i in range(1, self.count):
            out.append((x, x + self.run_m, i * self.rise_m))
            x += self.run_m
        out.append((x, x + self.landing_m, self.count * self.rise_m))
        x += self.landing_m
        if self.down:
            for i in range(self.count - 1, 0, -1):
                out.append((x, x + self.run_m, i * self.rise_m))
                x += self.run_m
        return out

    def height_m(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height above the floor at ``(x, y)``, m."""
        return _boxes_height(self.boxes(), self.width_m, x, y)

    def gradient(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:math:`\\nabla h`: zero on the treads (the risers are vertical)."""
        return np.zeros((*np.shape(x), 2))


@dataclass(frozen=True)
class Slope:
    """An incline up, a landing, and the same incline down (``down``).

    The incline rises at ``angle_rad`` over ``length_m`` along x, to the height
    :math:`H = L \\tan\\theta`.

    Attributes:
        start_x_m: Where the incline leaves the floor, m.
        angle_rad: Its angle, rad (the file gives ``angle_deg``).
        length_m: Its horizontal length, m.
        landing_m: Length of the top landing, m.
        down: Go down the same incline after the landing; else the landing ends with a
            drop to the floor.
        width_m: Width along y, m.
        known: The planner is told of it.
        mu_ground: Its friction coefficient; ``None``: the floor's.
    """

    start_x_m: float
    angle_rad: float
    length_m: float
    landing_m: float = 0.5
    down: bool = True
    width_m: float = 2.0
    known: bool = False
    mu_ground: float | None = None
    kind: Literal["slope"] = field(default="slope", init=False)

    def __post_init__(self) -> None:
        _check_common(self.start_x_m, self.width_m, self.mu_ground)
        check_range(
            "angle_rad", self.angle_rad, 0.0, math.radians(SLOPE_ANGLE_MAX_DEG), low_open=True
        )
        check_range("length_m", self.length_m, 0.2, WIDTH_MAX_M, unit="m")
        check_range("landing_m", self.landing_m, 0.1, WIDTH_MAX_M, unit="m")

    @property
    def height_top_m(self) -> float:
        """Height of the landing, :math:`L \\tan\\theta`, m."""
        return self.length_m * math.tan(self.angle_rad)

    @property
    def end_x_m(self) -> float:
        """Where the feature ends along x, m."""
        return self.start_x_m + (2 if self.down else 1) * self.length_m + self.landing_m

    def _profile(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Height and dh/dx along x (inside the width)."""
        x0 = self.start_x_m
        x1 = x0 + self.length_m
        x2 = x1 + self.landing_m
        x3 = x2 + self.length_m if self.down else x2
        t = math.tan(self.angle_rad)
        h = np.zeros_like(x)
        dh = np.zeros_like(x)
        up = (x >= x0) & (x < x1)
        h = np.where(up, (x - x0) * t, h)
        dh = np.where(up, t, dh)
        h = np.where((x >= x1) & (x <= x2), self.height_top_m, h)
        if self.down:
            down = (x > x2) & (x <= x3)
            h = np.where(down, (x3 - x) * t, h)
            dh = np.where(down, -t, dh)
        return h, dh

    def height_m(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height above the floor at ``(x, y)``, m."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        h, _ = self._profile(x)
        return np.where(_inside_y(y, self.width_m), h, 0.0)

    def gradient(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:math:`\\nabla h = (\\pm\\tan\\theta, 0)` on the inclines, zero elsewhere."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        _, dh = self._profile(x)
        dh = np.where(_inside_y(y, self.width_m), dh, 0.0)
        return np.stack([dh, np.zeros_like(dh)], axis=-1)


@dataclass(frozen=True)
class Rough:
    """A rough patch: a seeded height field, never known to the planner.

    The elevation at the grid nodes (spacing ``cell_m``) is
    :math:`h = w(x, y)\\,A\\,(1 + n)`, with :math:`n` uniform in [-1, 1] from
    ``numpy.random.default_rng(seed)`` and :math:`w` rising linearly from 0 at the
    patch's border to 1 at ``ramp_m`` inside it; MuJoCo's height field joins the
    nodes with triangles, and :meth:`height_m` interpolates them the same way.

    Attributes:
        start_x_m: Where the patch starts, m.
        length_m: Its length along x, m.
        amplitude_m: A: the surface lies within A of its mean level A, m.
        width_m: Its width along y, m.
        cell_m: Grid spacing, m.
        ramp_m: Width of the border over which it eases in from the floor, m.
        seed: Seed of its elevations.
        known: Must be false (the planner cannot plan on a rough patch).
        mu_ground: Its friction coefficient; ``None``: the floor's.
    """

    start_x_m: float
    length_m: float
    amplitude_m: float
    width_m: float = 1.0
    cell_m: float = 0.04
    ramp_m: float = 0.08
    seed: int = 0
    known: bool = False
    mu_ground: float | None = None
    kind: Literal["rough"] = field(default="rough", init=False)

    def __post_init__(self) -> None:
        _check_common(self.start_x_m, self.width_m, self.mu_ground)
        check_range("length_m", self.length_m, 0.2, WIDTH_MAX_M, unit="m")
        check_range("amplitude_m", self.amplitude_m, 0.0, 0.05, low_open=True, unit="m")
        check_range("cell_m", self.cell_m, 0.01, 0.5, unit="m")
        rows, cols = self.shape
        require(
            rows * cols <= HFIELD_NODES_MAX,
            "cell_m",
            f"{rows} x {cols} grid nodes at {self.cell_m:g} m; at most {HFIELD_NODES_MAX} "
            "(a coarser cell_m, or a smaller patch)",
        )
        check_range("ramp_m", self.ramp_m, 0.0, 0.5 * min(self.length_m, self.width_m), unit="m")
        require(self.seed >= 0, "seed", f"got {self.seed}; allowed an integer >= 0")
        require(not self.known, "known", "a rough patch cannot be known to the planner")

    @property
    def end_x_m(self) -> float:
        """Where the feature ends along x, m."""
        return self.start_x_m + self.length_m

    @property
    def shape(self) -> tuple[int, int]:
        """Grid nodes ``(rows along y, columns along x)``."""
        return (
            max(2, round(self.width_m / self.cell_m) + 1),
            max(2, round(self.length_m / self.cell_m) + 1),
        )

    def elevation_m(self) -> np.ndarray:
        """Heights at the grid nodes, shape :attr:`shape`; row 0 at y = -width/2,
        column 0 at x = start_x_m (MuJoCo's ``hfield`` order), m."""
        rows, cols = self.shape
        rng = np.random.default_rng(self.seed)
        noise = rng.uniform(-1.0, 1.0, size=(rows, cols))
        gx = np.linspace(0.0, self.length_m, cols)
        gy = np.linspace(0.0, self.width_m, rows)
        if self.ramp_m > 0.0:
            wx = np.clip(np.minimum(gx, self.length_m - gx) / self.ramp_m, 0.0, 1.0)
            wy = np.clip(np.minimum(gy, self.width_m - gy) / self.ramp_m, 0.0, 1.0)
        else:
            wx, wy = np.ones(cols), np.ones(rows)
        return np.outer(wy, wx) * self.amplitude_m * (1.0 + noise)

    def elevation_sampled_m(self, spacing_max_m: float) -> np.ndarray:
        """The same surface at the nodes of a finer grid: each cell split into n x n,
        with n the least that brings the spacing to ``spacing_max_m`` or under.

        Each cell's diagonal runs through nodes of the finer grid, so its triangles
        lie within the coarse ones and join the nodes into the same surface.

        Returns:
            Heights, shape ``((rows - 1) n + 1, (columns - 1) n + 1)`` in
            :meth:`elevation_m`'s order, m.
        """
        rows, cols = self.shape
        n = max(1, math.ceil(max(self.length_m / (cols - 1), self.width_m / (rows - 1))
                             / spacing_max_m - 1e-9))  # fmt: skip
        if n == 1:
            return self.elevation_m()
        x = self.start_x_m + np.linspace(0.0, self.length_m, (cols - 1) * n + 1)
        y = -0.5 * self.width_m + np.linspace(0.0, self.width_m, (rows - 1) * n + 1)
        return self.height_m(*np.meshgrid(x, y))

    def _triangles(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Height and gradient on MuJoCo's triangulation of the grid.

        Cell (i, j) with corners z00 (i, j), z10 (i, j + 1) along x, z01 (i + 1, j)
        along y and z11 splits along the diagonal from (0, 0) to (1, 1): with the cell
        coordinates (u, v) in [0, 1]², :math:`z = z_{00} + u (z_{10} - z_{00}) +
        v (z_{11} - z_{10})` where u >= v, and :math:`z_{00} + u (z_{11} - z_{01}) +
        v (z_{01} - z_{00})` where u < v.
        """
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        z = self.elevation_m()
        rows, cols = z.shape
        dx = self.length_m / (cols - 1)
        dy = self.width_m / (rows - 1)
        fx = np.clip((x - self.start_x_m) / dx, 0.0, cols - 1 - 1e-12)
        fy = np.clip((y + 0.5 * self.width_m) / dy, 0.0, rows - 1 - 1e-12)
        j, i = np.floor(fx).astype(int), np.floor(fy).astype(int)
        u, v = fx - j, fy - i
        z00, z10 = z[i, j], z[i, j + 1]
        z01, z11 = z[i + 1, j], z[i + 1, j + 1]
        lower = u >= v
        h = np.where(lower, z00 + u * (z10 - z00) + v * (z11 - z10),
                     z00 + u * (z11 - z01) + v * (z01 - z00))  # fmt: skip
        gx = np.where(lower, z10 - z00, z11 - z01) / dx
        gy = np.where(lower, z11 - z10, z01 - z00) / dy
        inside = (x >= self.start_x_m) & (x <= self.end_x_m) & _inside_y(y, self.width_m)
        h = np.where(inside, h, 0.0)
        grad = np.stack([np.where(inside, gx, 0.0), np.where(inside, gy, 0.0)], axis=-1)
        return h, grad

    def height_m(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height above the floor at ``(x, y)``, m."""
        return self._triangles(x, y)[0]

    def gradient(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:math:`\\nabla h` of the triangle under ``(x, y)``, shape ``x.shape + (2,)``."""
        return self._triangles(x, y)[1]


@dataclass(frozen=True)
class Friction:
    """The floor's friction coefficient (it changes the whole floor).

    Attributes:
        mu: The sliding friction coefficient between the soles and the floor.
        known: Must be false: the planner does not adapt to friction.
    """

    mu: float
    known: bool = False
    kind: Literal["friction"] = field(default="friction", init=False)

    def __post_init__(self) -> None:
        check_range("mu", self.mu, 0.05, 2.0)
        require(not self.known, "known", "the planner does not adapt to friction")


Feature = Step | Stairs | Slope | Rough | Friction
"""One ``[[terrain.feature]]`` entry."""
FEATURES: dict[str, type] = {
    "step": Step,
    "stairs": Stairs,
    "slope": Slope,
    "rough": Rough,
    "friction": Friction,
}
"""The feature classes by their ``kind``."""


def _boxes_height(
    boxes: list[tuple[float, float, float]], width_m: float, x: np.ndarray, y: np.ndarray
) -> np.ndarray:
    """Height of side-by-side boxes ``(x_start, x_end, top)`` at ``(x, y)``: a point on
    a shared edge takes the higher top."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    h = np.zeros(np.broadcast(x, y).shape)
    for x0, x1, top in boxes:
        h = np.where((x >= x0) & (x <= x1), np.maximum(h, top), h)
    return np.where(_inside_y(y, width_m), h, 0.0)
