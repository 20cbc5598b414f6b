"""Terrain: slopes, stairs, steps, rough patches and low friction (``[terrain]``).

:mod:`walker.terrain.features` holds one frozen record per kind of feature (pure
numpy), :mod:`walker.terrain.terrain` the terrain and its query (height and normal at
a point), and :mod:`walker.robots.terrain_build` lays it into a MuJoCo spec.
"""

from walker.terrain.features import (
    FEATURES,
    Feature,
    Friction,
    Kind,
    Rough,
    Slope,
    Stairs,
    Step,
)
from walker.terrain.terrain import Terrain

__all__ = [
    "FEATURES",
    "Feature",
    "Friction",
    "Kind",
    "Rough",
    "Slope",
    "Stairs",
    "Step",
    "Terrain",
]
