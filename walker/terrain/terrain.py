"""The terrain of a scenario, and the terrain query: height and normal at a point.

:class:`Terrain` holds the features of ``[[terrain.feature]]`` in the order given,
checks that the surfaces do not overlap along x, and answers, at world ``(x, y)``,

.. math::

    z = h(x, y) = \\sum_i h_i(x, y), \\qquad
    n = \\frac{(-\\partial_x h, -\\partial_y h, 1)}{\\lVert(-\\partial_x h, -\\partial_y h,
    1)\\rVert},

the ground height above the floor (z = 0) and its unit upward normal. The features do
not overlap, so the sum is the one feature under the point. :meth:`Terrain.known`
is the planner's view: the features it is told of.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walker.terrain.features import FLOOR_MU, Feature, Friction, Rough, Slope, Stairs, Step
from walker.validation import require

Surface = Step | Stairs | Slope | Rough
"""A feature with a surface of its own."""


@dataclass(frozen=True)
class Terrain:
    """The ground: the flat floor plus non-overlapping features.

    Attributes:
        features: The features, in the scenario's order.

    Raises:
        FieldError: Two surfaces overlap along x (key ``feature[i].start_x_m``), or
            more than one ``friction`` entry (key ``feature[i].kind``).
    """

    features: tuple[Feature, ...] = ()

    def __post_init__(self) -> None:
        surfaces = sorted(
            (f.start_x_m, f.end_x_m, i)
            for i, f in enumerate(self.features)
            if not isinstance(f, Friction)
        )
        for (_, end, before), (start, _, i) in zip(surfaces, surfaces[1:], strict=False):
            require(
                start > end + 1e-9,
                f"feature[{i}].start_x_m",
                f"got {start:g} m; it overlaps feature[{before}], which ends at {end:g} m",
            )
        frictions = [i for i, f in enumerate(self.features) if isinstance(f, Friction)]
        if len(frictions) > 1:
            require(False, f"feature[{frictions[1]}].kind", "at most one 'friction' entry")

    @property
    def flat(self) -> bool:
        """No feature: the flat floor of every robot's own model."""
        return not self.features

    @property
    def surfaces(self) -> tuple[Surface, ...]:
        """The features with a surface of their own (all but ``friction``)."""
        return tuple(f for f in self.features if not isinstance(f, Friction))

    @property
    def floor_mu(self) -> float:
        """The floor's friction coefficient."""
        for f in self.features:
            if isinstance(f, Friction):
                return f.mu
        return FLOOR_MU

    def known(self) -> Terrain:
        """The planner's view: only the features it is told of."""
        return Terrain(tuple(f for f in self.features if f.known))

    def height_m(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Ground height above the floor at world ``(x, y)``, m (arrays broadcast)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        h = np.zeros(np.broadcast(x, y).shape)
        for f in self.surfaces:
            h = h + f.height_m(x, y)
        return h

    def normal(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Unit upward ground normal at ``(x, y)``, shape ``broadcast(x, y).shape + (3,)``."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        grad = np.zeros((*np.broadcast(x, y).shape, 2))
        for f in self.surfaces:
            grad = grad + f.gradient(x, y)
        n = np.concatenate([-grad, np.ones((*grad.shape[:-1], 1))], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def features_in(self, x_start_m: float, x_end_m: float) -> tuple[Surface, ...]:
        """The surfaces that reach into ``[x_start_m, x_end_m]`` along x."""
        return tuple(f for f in self.surfaces if f.start_x_m <= x_end_m and f.end_x_m >= x_start_m)
