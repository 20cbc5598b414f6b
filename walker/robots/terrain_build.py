"""Lay a :class:`~walker.terrain.Terrain` into a MuJoCo spec.

Every surface is static geometry of the world body, named ``terrain/<i>/<part>`` after
its ``[[terrain.feature]]`` index:

* a step, a stair's treads and landings: boxes from the floor up to their tops, side
  by side;
* a slope: a box 0.1 m thick tilted by the angle for each incline, whose top face runs
  from the floor (or the landing) to the landing (or the floor), and a box for the
  landing;
* a rough patch: an ``hfield`` asset (``terrain/<i>``) and its geom, its nodes at most
  :data:`HFIELD_SPACING_MAX_M` apart.

The soles' contact parameters decide every contact (the sole geoms carry priority 1).
A feature with its own ``mu_ground``, and the floor under a ``friction`` entry, get
priority 2 with the sole's contact parameters and that friction, so that only the
coefficient changes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from walker.terrain.features import Friction, Rough, Slope
from walker.terrain.terrain import Terrain

TERRAIN_RGBA = (0.55, 0.5, 0.45, 1.0)
"""Colour of the terrain's surfaces."""
SLOPE_THICKNESS_M = 0.1
"""Thickness of an incline's box, m."""
HFIELD_BASE_M = 0.02
"""Depth of a height field's solid base below its lowest point, m."""
HFIELD_SPACING_MAX_M = 0.08
"""Widest spacing of a height field's nodes, m. MuJoCo collides a geom with a height
field one triangular prism at a time, and each prism gives the sole one contact or a
few: a sole over one or two wide cells stands on one or two points, and its CoP jumps
from corner to corner (measured: on a 0.4 m cell, one or two contacts). Wider rough
cells are sampled this finely, on the same surface
(:meth:`~walker.terrain.features.Rough.elevation_sampled_m`). Not finer: MuJoCo keeps
at most 50 contacts a geom pair and drops the prisms it meets after those, and a
0.24 m x 0.14 m sole flat on a surface sampled every 4 cm reached 50 in two thirds of
the control periods of a walk (every 8 cm: a median of 25, never 50)."""


GEOM_PREFIX = "terrain/"
"""Name prefix of every terrain geom (the log's scene finds them by it)."""


def geom_prefix(index: int) -> str:
    """Name prefix of the geoms of ``[[terrain.feature]]`` entry ``index``."""
    return f"{GEOM_PREFIX}{index}"


def _contact(contact: Mapping[str, Any], mu: float | None) -> dict[str, Any]:
    """Geom attributes: none (the sole's win) or the sole's with friction ``mu``."""
    if mu is None:
        return {}
    friction = list(contact["friction"])
    friction[0] = mu
    return {**contact, "friction": friction, "priority": int(contact["priority"]) + 1}


def _quat_pitch(angle_rad: float) -> list[float]:
    """Quaternion (w, x, y, z) of a rotation by ``angle_rad`` about the world y axis."""
    return [math.cos(0.5 * angle_rad), 0.0, math.sin(0.5 * angle_rad), 0.0]


def add_terrain(
    spec: mujoco.MjSpec, terrain: Terrain, contact: Mapping[str, Any], floor_geom: str
) -> None:
    """Add the terrain's geometry to ``spec`` (in place).

    Args:
        spec: The robot's spec, with its floor.
        terrain: The terrain; a flat one adds nothing.
        contact: The sole's contact attributes (``friction``, ``solref``, ``solimp``,
            ``condim``, ``priority``).
        floor_geom: The floor geom's name.
    """
    if terrain.flat:
        return
    if terrain.floor_mu != 1.0:
        floor = spec.geom(floor_geom)
        for key, value in _contact(contact, terrain.floor_mu).items():
            setattr(floor, key, value)
    world = spec.worldbody
    box = mujoco.mjtGeom.mjGEOM_BOX
    for index, feature in enumerate(terrain.features):
        prefix = geom_prefix(index)
        if isinstance(feature, Rough):
            _add_rough(spec, prefix, feature, _contact(contact, feature.mu_ground))
            continue
        if isinstance(feature, Friction):
            continue  # the floor, above
        attributes = {"rgba": list(TERRAIN_RGBA), **_contact(contact, feature.mu_ground)}
        half_width = 0.5 * feature.width_m
        if isinstance(feature, Slope):
            _add_slope(world, prefix, feature, attributes)
            continue
        for part, (x0, x1, top) in enumerate(feature.boxes()):
            world.add_geom(
                name=f"{prefix}/{part}",
                type=box,
                size=[0.5 * (x1 - x0), half_width, 0.5 * top],
                pos=[0.5 * (x0 + x1), 0.0, 0.5 * top],
                **attributes,
            )


def _add_slope(world: Any, prefix: str, slope: Slope, attributes: dict[str, Any]) -> None:
    """The inclines as tilted boxes, the landing as a box."""
    theta, t = slope.angle_rad, SLOPE_THICKNESS_M
    half_width = 0.5 * slope.width_m
    length = slope.length_m / math.cos(theta)  # along the incline
    x0 = slope.start_x_m
    x1 = x0 + slope.length_m
    x2 = x1 + slope.landing_m
    top = slope.height_top_m
    inclines = [("up", x0, 0.0, -theta)]
    if slope.down:
        inclines.append(("down", x2, top, theta))
    for name, x_start, z_start, pitch in inclines:
        # The top face's midpoint, then half the thickness down along its normal.
        rise = top if pitch < 0 else -top
        mid = np.array([x_start + 0.5 * slope.length_m, 0.0, z_start + 0.5 * rise])
        normal = np.array([-math.sin(-pitch), 0.0, math.cos(pitch)])
        world.add_geom(
            name=f"{prefix}/{name}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * length, half_width, 0.5 * t],
            pos=(mid - 0.5 * t * normal).tolist(),
            quat=_quat_pitch(pitch),
            **attributes,
        )
    world.add_geom(
        name=f"{prefix}/landing",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5 * slope.landing_m, half_width, 0.5 * top],
        pos=[0.5 * (x1 + x2), 0.0, 0.5 * top],
        **attributes,
    )


def _add_rough(spec: mujoco.MjSpec, prefix: str, rough: Rough, attributes: dict[str, Any]) -> None:
    """The height field asset and its geom.

    MuJoCo scales a height field's data to [0, 1] between its lowest and highest node,
    so the geom stands at the lowest height and the field spans the rest (a patch
    without a ramp starts above the floor).
    """
    z = rough.elevation_sampled_m(HFIELD_SPACING_MAX_M)
    low, top = float(z.min()), float(z.max())
    span = top - low if top > low else 1.0  # a level field: any scale
    rows, cols = z.shape
    field = spec.add_hfield(
        name=prefix,
        size=[0.5 * rough.length_m, 0.5 * rough.width_m, span, HFIELD_BASE_M],
        nrow=rows,
        ncol=cols,
        userdata=((z - low) / span).ravel().tolist(),
    )
    spec.worldbody.add_geom(
        name=f"{prefix}/hfield",
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=field.name,
        pos=[rough.start_x_m + 0.5 * rough.length_m, 0.0, low],
        rgba=list(TERRAIN_RGBA),
        **attributes,
    )
