"""Foxglove scene records: the robot's geometry, the footstep, ZMP and CoM markers.

Plain dicts in the shape of Foxglove's ``SceneUpdate`` entities, and the small value
helpers (time stamps, vectors, quaternions, colours) that the writer shares.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import mujoco
import numpy as np

from walker.model import RobotModel

Vector = Sequence[float] | np.ndarray
"""A vector given as a list, tuple or numpy array."""
VISUAL_GROUP = 2
"""The MJCF's ``visual`` default class (MuJoCo Menagerie convention)."""


def log_time_ns(t: float) -> int:
    return max(0, round(float(t) * 1e9))


def foxglove_time(t: float) -> dict[str, int]:
    """Foxglove ``time``/``duration``: ``{"sec", "nsec"}`` from seconds."""
    sec, nsec = divmod(log_time_ns(t), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def foxglove_vector3(v: Vector) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def foxglove_quaternion(quat_wxyz: Vector) -> dict[str, float]:
    """Foxglove quaternion (``x, y, z, w`` keys) from a MuJoCo ``w, x, y, z`` one."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    return {"x": x, "y": y, "z": z, "w": w}


def _pose(pos: Vector, quat_wxyz: Vector) -> dict[str, Any]:
    return {"position": foxglove_vector3(pos), "orientation": foxglove_quaternion(quat_wxyz)}


def _color(rgba: Vector) -> dict[str, float]:
    return {"r": float(rgba[0]), "g": float(rgba[1]), "b": float(rgba[2]), "a": float(rgba[3])}


def _rotate_wxyz(quat_wxyz: Vector, v: Vector) -> np.ndarray:
    """Rotate ``v`` by the unit quaternion ``q``: :math:`v' = v + 2 w (u \\times v) +
    2 u \\times (u \\times v)`, with :math:`q = (w, u)`."""
    w = float(quat_wxyz[0])
    u = np.asarray(quat_wxyz[1:], dtype=float)
    v_arr = np.asarray(v, dtype=float)
    uv = np.cross(u, v_arr)
    return v_arr + 2.0 * w * uv + 2.0 * np.cross(u, uv)


def _yaw_quat_wxyz(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))


def robot_entities(geoms: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Foxglove scene entities that draw the robot, one per body, locked to its frame.

    Publish them once (their lifetime is zero, so they stay) together with ``/tf``
    transforms whose child frames are the body names.

    Args:
        geoms: Plain geom records, each with ``body_name`` (or ``frame_id``), ``type``
            (``"box"``, ``"sphere"``, ``"capsule"``, ``"cylinder"`` or ``"ellipsoid"``),
            ``size`` as MuJoCo gives it (half-sizes for a box or an ellipsoid; radius for
            a sphere; radius and half-length for a capsule or a cylinder), ``pos`` (m)
            and ``quat_wxyz`` in the body frame, and ``rgba`` (0-1). Other types (plane,
            mesh, ...) are skipped.

    Returns:
        Scene entities with ``cubes``, ``spheres`` and ``cylinders``; a capsule is a
        cylinder with a sphere at each end. Entity ids are ``"robot/<body>"``.
    """
    by_body: dict[str, dict[str, Any]] = {}
    for geom in geoms:
        frame_id = str(geom.get("body_name", geom.get("frame_id", "world")))
        kind = str(geom["type"])
        size = [float(s) for s in np.atleast_1d(geom["size"])]
        pos = np.asarray(geom.get("pos", (0.0, 0.0, 0.0)), dtype=float)
        quat_wxyz = np.asarray(geom.get("quat_wxyz", (1.0, 0.0, 0.0, 0.0)), dtype=float)
        color = _color(geom.get("rgba", (0.7, 0.7, 0.7, 1.0)))
        entity = by_body.setdefault(
            frame_id,
            {
                "timestamp": foxglove_time(0.0),
                "frame_id": frame_id,
                "id": f"robot/{frame_id}",
                "lifetime": foxglove_time(0.0),
                "frame_locked": True,
                "metadata": [],
                "cubes": [],
                "spheres": [],
                "cylinders": [],
            },
        )
        pose = _pose(pos, quat_wxyz)
        if kind in ("box", "ellipsoid"):
            full = {"x": 2 * size[0], "y": 2 * size[1], "z": 2 * size[2]}
            target = entity["cubes"] if kind == "box" else entity["spheres"]
            target.append({"pose": pose, "size": full, "color": color})
        elif kind == "sphere":
            d = 2 * size[0]
            entity["spheres"].append(
                {"pose": pose, "size": foxglove_vector3((d, d, d)), "color": color}
            )
        elif kind in ("capsule", "cylinder"):
            radius, half_length = size[0], size[1]
            d = 2 * radius
            entity["cylinders"].append(
                {
                    "pose": pose,
                    "size": foxglove_vector3((d, d, 2 * half_length)),
                    "bottom_scale": 1.0,
                    "top_scale": 1.0,
                    "color": color,
                }
            )
            if kind == "capsule":
                for sign in (-1.0, 1.0):
                    cap_pos = pos + _rotate_wxyz(quat_wxyz, (0.0, 0.0, sign * half_length))
                    entity["spheres"].append(
                        {
                            "pose": _pose(cap_pos, quat_wxyz),
                            "size": foxglove_vector3((d, d, d)),
                            "color": color,
                        }
                    )
    return list(by_body.values())


_FOOTSTEP_RGBA = {"left": (0.2, 0.5, 1.0, 0.5), "right": (1.0, 0.4, 0.2, 0.5)}
_ZMP_RGBA = (1.0, 0.1, 0.1, 1.0)
_COM_RGBA = (0.1, 0.8, 0.1, 1.0)
_MARKER_DIAMETER_M = 0.03
_FOOTSTEP_THICKNESS_M = 0.002


def marker_entities(
    t: float,
    footsteps: Iterable[Mapping[str, Any]],
    zmp_xy: Vector | None,
    com_xyz: Vector | None,
    sole_size_m: Sequence[float],
) -> list[dict[str, Any]]:
    """Foxglove scene entities for the footstep plan, the ZMP and the CoM, in ``world``.

    Args:
        t: Simulation time, s.
        footsteps: Steps with ``side``, ``x``, ``y`` (m, world) and ``yaw`` (rad).
        zmp_xy: ZMP on the ground (m, world), or ``None`` to leave it out.
        com_xyz: CoM (m, world), or ``None`` to leave it out.
        sole_size_m: Sole (length, width), m.

    Returns:
        Entities ``"footsteps"`` (flat cubes of the sole size, blue left, orange right),
        ``"zmp"`` (a red sphere on the ground) and ``"com"`` (a green sphere), each
        replacing the previous one of the same id.
    """
    length_m, width_m = float(sole_size_m[0]), float(sole_size_m[1])

    def entity(entity_id: str) -> dict[str, Any]:
        return {
            "timestamp": foxglove_time(t),
            "frame_id": "world",
            "id": entity_id,
            "lifetime": foxglove_time(0.0),
            "frame_locked": False,
            "metadata": [],
            "cubes": [],
            "spheres": [],
            "cylinders": [],
        }

    steps = entity("footsteps")
    for step in footsteps:
        steps["cubes"].append(
            {
                "pose": _pose(
                    (step["x"], step["y"], _FOOTSTEP_THICKNESS_M / 2),
                    _yaw_quat_wxyz(float(step["yaw"])),
                ),
                "size": foxglove_vector3((length_m, width_m, _FOOTSTEP_THICKNESS_M)),
                "color": _color(_FOOTSTEP_RGBA.get(str(step["side"]), (0.5, 0.5, 0.5, 0.5))),
            }
        )
    entities = [steps]
    d = _MARKER_DIAMETER_M
    for entity_id, point, rgba in (
        ("zmp", None if zmp_xy is None else (zmp_xy[0], zmp_xy[1], 0.0), _ZMP_RGBA),
        ("com", com_xyz, _COM_RGBA),
    ):
        marker = entity(entity_id)
        if point is not None:
            marker["spheres"].append(
                {
                    "pose": _pose(point, (1.0, 0.0, 0.0, 0.0)),
                    "size": foxglove_vector3((d, d, d)),
                    "color": _color(rgba),
                }
            )
        entities.append(marker)
    return entities


def robot_bodies(robot: RobotModel) -> list[int]:
    """Ids of the bodies in the robot's kinematic tree (the pelvis and below)."""
    m = robot.model
    root = int(m.body_rootid[robot.pelvis_body])
    return [b for b in range(1, m.nbody) if int(m.body_rootid[b]) == root]


def robot_geoms(robot: RobotModel) -> list[dict[str, Any]]:
    """The robot's visual geoms as :func:`robot_entities` records.

    Geoms of the ``visual`` group (2) when the model has any, else every geom of the
    robot; planes (the floor) are never included.
    """
    m = robot.model
    bodies = set(robot_bodies(robot))
    geoms = [
        g
        for g in range(m.ngeom)
        if int(m.geom_bodyid[g]) in bodies and m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE
    ]
    visual = [g for g in geoms if int(m.geom_group[g]) == VISUAL_GROUP]
    return [
        {
            "body_name": m.body(int(m.geom_bodyid[g])).name,
            "type": mujoco.mjtGeom(int(m.geom_type[g])).name.removeprefix("mjGEOM_").lower(),
            "size": m.geom_size[g].tolist(),
            "pos": m.geom_pos[g].tolist(),
            "quat_wxyz": m.geom_quat[g].tolist(),
            "rgba": m.geom_rgba[g].tolist(),
        }
        for g in visual or geoms
    ]
