"""Foxglove messages: body poses, the robot's geometry, the walking markers, log lines.

They are the official Foxglove protobuf messages (``foxglove-schemas-protobuf``), built
here from walker's values; the writer serialises them. Times are simulation times in
seconds; quaternions are MuJoCo's ``w, x, y, z`` on the way in.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.duration_pb2 import Duration
from google.protobuf.timestamp_pb2 import Timestamp

from walker.model import RobotModel
from walker.robots.terrain_build import GEOM_PREFIX

Vector = Sequence[float] | np.ndarray
"""A vector given as a list, tuple or numpy array."""
VISUAL_GROUP = 2
"""The MJCF's ``visual`` default class (MuJoCo Menagerie convention)."""
WORLD_FRAME = "world"


def log_time_ns(t: float) -> int:
    """Simulation time ``t`` (s) as a log time, ns (never negative)."""
    return max(0, round(float(t) * 1e9))


def stamp(t: float) -> Timestamp:
    """A protobuf ``Timestamp`` of simulation time ``t`` (s)."""
    out = Timestamp()
    out.FromNanoseconds(log_time_ns(t))
    return out


def vector3(v: Vector) -> Vector3:
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def quaternion(quat_wxyz: Vector) -> Quaternion:
    """Foxglove quaternion (``x, y, z, w``) from a MuJoCo ``w, x, y, z`` one."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    return Quaternion(x=x, y=y, z=z, w=w)


def _pose(pos: Vector, quat_wxyz: Vector = (1.0, 0.0, 0.0, 0.0)) -> Pose:
    return Pose(position=vector3(pos), orientation=quaternion(quat_wxyz))


def _color(rgba: Vector) -> Color:
    return Color(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))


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


def frame_transforms(
    t: float, frames: Iterable[tuple[str, str, Vector, Vector]]
) -> FrameTransforms:
    """``foxglove.FrameTransforms`` of ``(parent, child, pos, quat_wxyz)`` frames at ``t``."""
    when = stamp(t)
    return FrameTransforms(
        transforms=[
            FrameTransform(
                timestamp=when,
                parent_frame_id=str(parent),
                child_frame_id=str(child),
                translation=vector3(pos),
                rotation=quaternion(quat_wxyz),
            )
            for parent, child, pos, quat_wxyz in frames
        ]
    )


class FrameTransformsBuffer:
    """One ``foxglove.FrameTransforms`` message for a fixed list of frames, refilled in
    place: the same message as :func:`frame_transforms` gives, without building a
    dozen sub-messages each time (the log sends ``/tf`` at 50 Hz).

    Args:
        parent: The parent frame of every transform.
        children: The child frame ids, in the order of the rows given to :meth:`fill`.
    """

    def __init__(self, parent: str, children: Sequence[str]) -> None:
        self.message = FrameTransforms(
            transforms=[
                FrameTransform(parent_frame_id=str(parent), child_frame_id=str(child))
                for child in children
            ]
        )
        self._transforms = list(self.message.transforms)

    def fill(self, t: float, positions: np.ndarray, quats_wxyz: np.ndarray) -> FrameTransforms:
        """The message at ``t`` with one pose per child: positions (N, 3), m, and
        MuJoCo quaternions (N, 4), ``w, x, y, z``."""
        ns = log_time_ns(t)
        for tf, (px, py, pz), (w, x, y, z) in zip(
            self._transforms, positions.tolist(), quats_wxyz.tolist(), strict=True
        ):
            tf.timestamp.FromNanoseconds(ns)
            tr, rot = tf.translation, tf.rotation
            tr.x, tr.y, tr.z = px, py, pz
            rot.x, rot.y, rot.z, rot.w = x, y, z, w
        return self.message


def scene_update(entities: Iterable[SceneEntity]) -> SceneUpdate:
    """A ``foxglove.SceneUpdate`` that adds (or replaces, by id) ``entities``."""
    return SceneUpdate(entities=list(entities))


def robot_entities(geoms: Iterable[Mapping[str, Any]], t: float = 0.0) -> list[SceneEntity]:
    """Scene entities that draw the robot, one per body, locked to the body's frame.

    Publish them with ``/tf`` transforms whose child frames are the body names; re-send
    them now and then, so that a viewer that seeks finds them (see ``EpisodeLog``).

    Args:
        geoms: Plain geom records, each with ``body_name`` (or ``frame_id``), ``type``
            (``"box"``, ``"sphere"``, ``"capsule"``, ``"cylinder"`` or ``"ellipsoid"``),
            ``size`` as MuJoCo gives it (half-sizes for a box or an ellipsoid; radius for
            a sphere; radius and half-length for a capsule or a cylinder), ``pos`` (m)
            and ``quat_wxyz`` in the body frame, and ``rgba`` (0-1). Other types (plane,
            ...) are skipped; :func:`robot_geoms` gives a mesh as its bounding box.
        t: Simulation time that stamps them, s.

    Returns:
        Entities with cubes, spheres and cylinders (a capsule is a cylinder with a
        sphere at each end), ids ``"robot/<body>"``, lifetime zero (they stay until
        replaced), ``frame_locked``.
    """
    by_body: dict[str, SceneEntity] = {}
    when = stamp(t)
    for geom in geoms:
        frame_id = str(geom.get("body_name", geom.get("frame_id", WORLD_FRAME)))
        kind = str(geom["type"])
        size = [float(s) for s in np.atleast_1d(geom["size"])]
        pos = np.asarray(geom.get("pos", (0.0, 0.0, 0.0)), dtype=float)
        quat_wxyz = np.asarray(geom.get("quat_wxyz", (1.0, 0.0, 0.0, 0.0)), dtype=float)
        color = _color(geom.get("rgba", (0.7, 0.7, 0.7, 1.0)))
        if frame_id not in by_body:
            by_body[frame_id] = SceneEntity(
                timestamp=when,
                frame_id=frame_id,
                id=f"robot/{frame_id}",
                lifetime=Duration(),
                frame_locked=True,
            )
        entity = by_body[frame_id]
        pose = _pose(pos, quat_wxyz)
        if kind == "box":
            full = vector3([2 * s for s in size[:3]])
            entity.cubes.append(CubePrimitive(pose=pose, size=full, color=color))
        elif kind == "ellipsoid":
            full = vector3([2 * s for s in size[:3]])
            entity.spheres.append(SpherePrimitive(pose=pose, size=full, color=color))
        elif kind == "sphere":
            d = 2 * size[0]
            entity.spheres.append(SpherePrimitive(pose=pose, size=vector3((d, d, d)), color=color))
        elif kind in ("capsule", "cylinder"):
            radius, half_length = size[0], size[1]
            d = 2 * radius
            entity.cylinders.append(
                CylinderPrimitive(
                    pose=pose,
                    size=vector3((d, d, 2 * half_length)),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=color,
                )
            )
            if kind == "capsule":
                for sign in (-1.0, 1.0):
                    cap_pos = pos + _rotate_wxyz(quat_wxyz, (0.0, 0.0, sign * half_length))
                    entity.spheres.append(
                        SpherePrimitive(
                            pose=_pose(cap_pos, quat_wxyz), size=vector3((d, d, d)), color=color
                        )
                    )
    return list(by_body.values())


FOOTSTEP_RGBA = {"left": (0.12, 0.47, 0.71, 0.45), "right": (1.0, 0.5, 0.05, 0.45)}
"""Upcoming footsteps: blue left, orange right (the report's colours)."""
ZMP_MEASURED_RGBA = (0.84, 0.15, 0.16, 1.0)
ZMP_PLANNED_RGBA = (0.12, 0.47, 0.71, 1.0)
COM_RGBA = (0.17, 0.63, 0.17, 1.0)
SUPPORT_RGBA = (0.3, 0.3, 0.3, 1.0)
_MARKER_DIAMETER_M = 0.03
_FOOTSTEP_THICKNESS_M = 0.002
_LINE_THICKNESS_M = 0.005
_GROUND_Z_M = 0.001
MARKER_IDS = ("footsteps", "zmp_planned", "zmp_measured", "com", "com_ground", "support")
"""Ids of the ``/markers`` entities, each replaced at every update."""


def marker_entities(
    t: float,
    footsteps: Iterable[Mapping[str, Any]],
    zmp_planned_xy: Vector | None,
    zmp_measured_xy: Vector | None,
    com_xyz: Vector | None,
    support_xy: Sequence[Vector] | np.ndarray,
    sole_size_m: Sequence[float],
) -> list[SceneEntity]:
    """The walking markers in ``world``, one entity per :data:`MARKER_IDS`.

    Args:
        t: Simulation time, s.
        footsteps: Upcoming steps with ``side``, ``x``, ``y`` (m, world) and ``yaw`` (rad).
        zmp_planned_xy: The planned ZMP on the ground (m, world), or ``None``.
        zmp_measured_xy: The measured ZMP (m, world), or ``None`` (in flight).
        com_xyz: The measured CoM (m, world), or ``None``.
        support_xy: The measured support polygon's corners (m, world), in order; fewer
            than three draws nothing.
        sole_size_m: Sole (length, width), m.

    Returns:
        ``footsteps`` (flat cubes of the sole size, blue left, orange right),
        ``zmp_planned`` (blue sphere on the ground), ``zmp_measured`` (red sphere),
        ``com`` (green sphere) and ``com_ground`` (its projection, a green disc),
        ``support`` (a grey line loop). An entity without a value is sent empty, so it
        replaces (hides) the previous one.
    """
    length_m, width_m = float(sole_size_m[0]), float(sole_size_m[1])
    when = stamp(t)

    def entity(entity_id: str) -> SceneEntity:
        return SceneEntity(
            timestamp=when,
            frame_id=WORLD_FRAME,
            id=entity_id,
            lifetime=Duration(),
            frame_locked=False,
        )

    steps = entity("footsteps")
    for step in footsteps:
        steps.cubes.append(
            CubePrimitive(
                pose=_pose(
                    (step["x"], step["y"], _FOOTSTEP_THICKNESS_M / 2),
                    _yaw_quat_wxyz(float(step["yaw"])),
                ),
                size=vector3((length_m, width_m, _FOOTSTEP_THICKNESS_M)),
                color=_color(FOOTSTEP_RGBA.get(str(step["side"]), (0.5, 0.5, 0.5, 0.5))),
            )
        )
    entities = [steps]
    d = _MARKER_DIAMETER_M
    ground = None if com_xyz is None else (com_xyz[0], com_xyz[1], _GROUND_Z_M)
    for entity_id, point, rgba, size in (
        ("zmp_planned", _on_ground(zmp_planned_xy), ZMP_PLANNED_RGBA, (d, d, d)),
        ("zmp_measured", _on_ground(zmp_measured_xy), ZMP_MEASURED_RGBA, (d, d, d)),
        ("com", com_xyz, COM_RGBA, (1.5 * d, 1.5 * d, 1.5 * d)),
        ("com_ground", ground, COM_RGBA, (d, d, 0.002)),
    ):
        marker = entity(entity_id)
        if point is not None:
            marker.spheres.append(
                SpherePrimitive(pose=_pose(point), size=vector3(size), color=_color(rgba))
            )
        entities.append(marker)
    support = entity("support")
    corners = np.asarray(support_xy, dtype=float).reshape(-1, 2)
    if len(corners) >= 3:
        support.lines.append(
            LinePrimitive(
                type=LinePrimitive.Type.LINE_LOOP,
                pose=_pose((0.0, 0.0, _GROUND_Z_M)),
                thickness=_LINE_THICKNESS_M,
                scale_invariant=False,
                points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in corners],
                color=_color(SUPPORT_RGBA),
            )
        )
    entities.append(support)
    return entities


def _on_ground(xy: Vector | None) -> tuple[float, float, float] | None:
    return None if xy is None else (float(xy[0]), float(xy[1]), _GROUND_Z_M)


LOG_LEVEL_BY_KIND = {
    "touchdown": Log.Level.WARNING,
    "fall": Log.Level.ERROR,
    "divergence": Log.Level.ERROR,
    "push": Log.Level.WARNING,
    "clip": Log.Level.WARNING,
    "step_timing": Log.Level.WARNING,
}
"""The ``foxglove.Log`` level of an event kind; INFO for the others (an ``end`` whose
detail starts with ``error`` is ERROR)."""


def log_message(t: float, kind: str, detail: str) -> Log:
    """A ``foxglove.Log`` line for an event: ``name`` is the kind, ``message`` the detail."""
    level = LOG_LEVEL_BY_KIND.get(kind, Log.Level.INFO)
    if kind == "end" and detail.startswith("error"):
        level = Log.Level.ERROR
    return Log(
        timestamp=stamp(t),
        level=level,
        message=f"{kind}: {detail}" if detail else kind,
        name=f"walker.{kind}",
    )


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
    import mujoco

    m = robot.model
    bodies = set(robot_bodies(robot))
    geoms = [
        g
        for g in range(m.ngeom)
        if int(m.geom_bodyid[g]) in bodies and m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE
    ]
    visual = [g for g in geoms if int(m.geom_group[g]) == VISUAL_GROUP]
    return [_geom_record(m, g) for g in visual or geoms]


def _geom_record(m: Any, g: int) -> dict[str, Any]:
    """One geom as a record; a mesh (a URDF robot's links) as its bounding box."""
    import mujoco

    kind = mujoco.mjtGeom(int(m.geom_type[g])).name.removeprefix("mjGEOM_").lower()
    size, pos = m.geom_size[g].tolist(), m.geom_pos[g].tolist()
    if kind == "mesh":
        center, half = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        kind, size = "box", half.tolist()
        pos = (m.geom_pos[g] + R.reshape(3, 3) @ center).tolist()
    return {
        "body_name": m.body(int(m.geom_bodyid[g])).name,
        "type": kind,
        "size": size,
        "pos": pos,
        "quat_wxyz": m.geom_quat[g].tolist(),
        "rgba": m.geom_rgba[g].tolist(),
    }


TERRAIN_ENTITY_ID = "terrain"


def terrain_entity(robot: RobotModel, t: float = 0.0) -> SceneEntity | None:
    """The terrain's surfaces as one world-frame entity (id ``"terrain"``), or ``None``
    on the flat floor.

    Boxes (steps, treads, landings, inclines) are cubes at their MuJoCo poses; a height
    field is a triangle list, two triangles a grid cell, as MuJoCo joins its nodes.
    """
    import mujoco

    m = robot.model
    geoms = [g for g in range(m.ngeom) if (m.geom(g).name or "").startswith(GEOM_PREFIX)]
    if not geoms:
        return None
    entity = SceneEntity(
        timestamp=stamp(t), frame_id=WORLD_FRAME, id=TERRAIN_ENTITY_ID, lifetime=Duration()
    )
    for g in geoms:
        color = _color(m.geom_rgba[g])
        pos, quat = m.geom_pos[g], m.geom_quat[g]
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            size = vector3(2.0 * m.geom_size[g])
            entity.cubes.append(CubePrimitive(pose=_pose(pos, quat), size=size, color=color))
        elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_HFIELD:
            entity.triangles.append(_hfield_triangles(m, int(m.geom_dataid[g]), pos, color))
    return entity


def _hfield_triangles(m: Any, h: int, pos: Vector, color: Color) -> TriangleListPrimitive:
    """A height field's surface: node (i, j) at x = -sx + 2 sx j / (ncol - 1), y = -sy +
    2 sy i / (nrow - 1), z = sz data[i, j]; cells split along their (0, 0)-(1, 1)
    diagonal."""
    rows, cols = int(m.hfield_nrow[h]), int(m.hfield_ncol[h])
    sx, sy, sz, _ = (float(v) for v in m.hfield_size[h])
    start = int(m.hfield_adr[h])
    z = np.asarray(m.hfield_data[start : start + rows * cols]).reshape(rows, cols) * sz
    xs = np.linspace(-sx, sx, cols)
    ys = np.linspace(-sy, sy, rows)
    points = [
        Point3(x=float(xs[j]), y=float(ys[i]), z=float(z[i, j]))
        for i in range(rows)
        for j in range(cols)
    ]
    indices: list[int] = []
    for i in range(rows - 1):
        for j in range(cols - 1):
            a, b = i * cols + j, i * cols + j + 1
            c, d = (i + 1) * cols + j, (i + 1) * cols + j + 1
            indices += [a, b, d, a, d, c]
    return TriangleListPrimitive(pose=_pose(pos), points=points, color=color, indices=indices)
