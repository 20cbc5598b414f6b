"""MCAP run logs: a writer the simulation loop feeds and a reader for ``walker report``.

Every message is JSON (message encoding ``json``, schema encoding ``jsonschema``), so a
log opens in Foxglove and reads back with the plain ``mcap`` package. The channels are:

=====================  =========================  =====================================
topic                  schema                     content
=====================  =========================  =====================================
``/walker/state``      ``walker.State``           CoM, ZMPs, support, contacts, feet
``/walker/footsteps``  ``walker.Footsteps``       the footstep plan and its solve time
``/walker/joints``     ``walker.Joints``          joint positions, references, torques
``/walker/events``     ``walker.Event``           start, replan, push, fall, end, ...
``/tf``                ``foxglove.FrameTransforms``  body poses for Foxglove's 3D panel
``/scene``             ``foxglove.SceneUpdate``   robot geometry, footsteps, ZMP, CoM
=====================  =========================  =====================================

The log's format, field by field, is documented in ``logs/README.md``.

Timestamps: a message at simulation time ``t`` (s) has ``log_time = publish_time =
round(t * 1e9)`` ns, so the log's clock is the simulation clock, starting at zero.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from walker.errors import LogError

TOPIC_STATE = "/walker/state"
TOPIC_FOOTSTEPS = "/walker/footsteps"
TOPIC_JOINTS = "/walker/joints"
TOPIC_EVENTS = "/walker/events"
TOPIC_TF = "/tf"
TOPIC_SCENE = "/scene"

METADATA_NAME = "walker"
"""Name of the MCAP metadata record that holds the run's string map."""

MCAP_MAGIC = b"\x89MCAP0\r\n"

Vector = Sequence[float] | np.ndarray
"""A vector given as a list, tuple or numpy array."""

# Chunks are written whole: a process killed with SIGKILL loses at most one unfinished
# chunk, so keep them small enough that this is a fraction of a second of state.
_CHUNK_SIZE_BYTES = 128 * 1024

# --------------------------------------------------------------------------------------
# JSON schemas
# --------------------------------------------------------------------------------------

_NUMBER: dict[str, Any] = {"type": "number"}


def _vector_schema(n: int, nullable: bool = False) -> dict[str, Any]:
    schema: dict[str, Any] = {
        "type": ["array", "null"] if nullable else "array",
        "items": _NUMBER,
        "minItems": n,
        "maxItems": n,
    }
    return schema


_FOOT_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {"pos": _vector_schema(3), "yaw": _NUMBER},
    "required": ["pos", "yaw"],
}

STATE_REQUIRED_FIELDS: tuple[str, ...] = (
    "t",
    "com",
    "com_planned",
    "zmp_reference",
    "zmp_planned",
    "zmp_measured",
    "zmp_ft",
    "support",
    "contact",
    "feet",
)
"""Fields every ``/walker/state`` record carries; any other field is allowed too."""

STATE_SCHEMA: dict[str, Any] = {
    "title": "walker.State",
    "description": "Walking state at one control step. Positions in m in the world frame.",
    "type": "object",
    "properties": {
        "t": {"type": "number", "description": "simulation time, s"},
        "com": {**_vector_schema(3), "description": "measured CoM, m, world"},
        "com_planned": {**_vector_schema(3), "description": "planned CoM, m, world"},
        "zmp_reference": {**_vector_schema(2), "description": "reference ZMP, m, world"},
        "zmp_planned": {**_vector_schema(2), "description": "ZMP of the CoM plan, m, world"},
        "zmp_measured": {
            **_vector_schema(2, nullable=True),
            "description": "ZMP (CoP) from the contact forces, m, world; null in flight",
        },
        "zmp_ft": {
            **_vector_schema(2, nullable=True),
            "description": "ZMP from the ankle force/torque sensors, m, world; null in flight",
        },
        "support": {"type": "string", "enum": ["left", "right", "double"]},
        "contact": {
            "type": "object",
            "properties": {"left": {"type": "boolean"}, "right": {"type": "boolean"}},
            "required": ["left", "right"],
        },
        "feet": {
            "type": "object",
            "description": "sole centres (m, world) and yaw (rad)",
            "properties": {"left": _FOOT_SCHEMA, "right": _FOOT_SCHEMA},
            "required": ["left", "right"],
        },
    },
    "required": list(STATE_REQUIRED_FIELDS),
    "additionalProperties": True,
}

FOOTSTEPS_SCHEMA: dict[str, Any] = {
    "title": "walker.Footsteps",
    "description": "A footstep plan. Positions in m in the world frame, yaw in rad.",
    "type": "object",
    "properties": {
        "t": {"type": "number", "description": "simulation time of the plan, s"},
        "solve_ms": {"type": "number", "description": "planning wall time, ms"},
        "steps": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "side": {"type": "string", "enum": ["left", "right"]},
                    "x": _NUMBER,
                    "y": _NUMBER,
                    "yaw": _NUMBER,
                    "t_touchdown": {"type": "number", "description": "s"},
                },
                "required": ["side", "x", "y", "yaw", "t_touchdown"],
            },
        },
    },
    "required": ["t", "solve_ms", "steps"],
}

JOINTS_SCHEMA: dict[str, Any] = {
    "title": "walker.Joints",
    "description": "Joint positions (rad), IK references (rad) and actuator torques (N m).",
    "type": "object",
    "properties": {
        "t": _NUMBER,
        "names": {"type": "array", "items": {"type": "string"}},
        "q": {"type": "array", "items": _NUMBER},
        "q_ref": {"type": "array", "items": _NUMBER},
        "tau": {"type": "array", "items": _NUMBER},
    },
    "required": ["t", "names", "q", "q_ref", "tau"],
}

EVENT_SCHEMA: dict[str, Any] = {
    "title": "walker.Event",
    "description": "A discrete event of the run (start, replan, push, fall, end, ...).",
    "type": "object",
    "properties": {"t": _NUMBER, "kind": {"type": "string"}, "detail": {"type": "string"}},
    "required": ["t", "kind", "detail"],
}

_TIME_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}
_DURATION_SCHEMA: dict[str, Any] = {**_TIME_SCHEMA, "title": "duration"}


def _xyz_schema(title: str, keys: str = "xyz") -> dict[str, Any]:
    return {"type": "object", "title": title, "properties": {k: _NUMBER for k in keys}}


_POSE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "foxglove.Pose",
    "properties": {
        "position": _xyz_schema("foxglove.Vector3"),
        "orientation": _xyz_schema("foxglove.Quaternion", "xyzw"),
    },
}
_COLOR_SCHEMA = _xyz_schema("foxglove.Color", "rgba")
_PRIMITIVE_PROPERTIES: dict[str, Any] = {
    "pose": _POSE_SCHEMA,
    "size": _xyz_schema("foxglove.Vector3"),
    "color": _COLOR_SCHEMA,
}

FRAME_TRANSFORMS_SCHEMA: dict[str, Any] = {
    "title": "foxglove.FrameTransforms",
    "description": "An array of FrameTransform messages",
    "type": "object",
    "properties": {
        "transforms": {
            "type": "array",
            "items": {
                "title": "foxglove.FrameTransform",
                "type": "object",
                "properties": {
                    "timestamp": _TIME_SCHEMA,
                    "parent_frame_id": {"type": "string"},
                    "child_frame_id": {"type": "string"},
                    "translation": _xyz_schema("foxglove.Vector3"),
                    "rotation": _xyz_schema("foxglove.Quaternion", "xyzw"),
                },
            },
        }
    },
}

SCENE_UPDATE_SCHEMA: dict[str, Any] = {
    "title": "foxglove.SceneUpdate",
    "description": "An update to the entities displayed in a 3D scene",
    "type": "object",
    "properties": {
        "deletions": {
            "type": "array",
            "items": {
                "title": "foxglove.SceneEntityDeletion",
                "type": "object",
                "properties": {
                    "timestamp": _TIME_SCHEMA,
                    "type": {"type": "integer", "description": "0 MATCHING_ID, 1 ALL"},
                    "id": {"type": "string"},
                },
            },
        },
        "entities": {
            "type": "array",
            "items": {
                "title": "foxglove.SceneEntity",
                "type": "object",
                "properties": {
                    "timestamp": _TIME_SCHEMA,
                    "frame_id": {"type": "string"},
                    "id": {"type": "string"},
                    "lifetime": _DURATION_SCHEMA,
                    "frame_locked": {"type": "boolean"},
                    "cubes": {
                        "type": "array",
                        "items": {
                            "title": "foxglove.CubePrimitive",
                            "type": "object",
                            "properties": _PRIMITIVE_PROPERTIES,
                        },
                    },
                    "spheres": {
                        "type": "array",
                        "items": {
                            "title": "foxglove.SpherePrimitive",
                            "type": "object",
                            "properties": _PRIMITIVE_PROPERTIES,
                        },
                    },
                    "cylinders": {
                        "type": "array",
                        "items": {
                            "title": "foxglove.CylinderPrimitive",
                            "type": "object",
                            "properties": {
                                **_PRIMITIVE_PROPERTIES,
                                "bottom_scale": _NUMBER,
                                "top_scale": _NUMBER,
                            },
                        },
                    },
                },
            },
        },
    },
}

_CHANNELS: tuple[tuple[str, dict[str, Any]], ...] = (
    (TOPIC_STATE, STATE_SCHEMA),
    (TOPIC_FOOTSTEPS, FOOTSTEPS_SCHEMA),
    (TOPIC_JOINTS, JOINTS_SCHEMA),
    (TOPIC_EVENTS, EVENT_SCHEMA),
    (TOPIC_TF, FRAME_TRANSFORMS_SCHEMA),
    (TOPIC_SCENE, SCENE_UPDATE_SCHEMA),
)

# --------------------------------------------------------------------------------------
# JSON encoding helpers
# --------------------------------------------------------------------------------------


def _json_default(obj: Any) -> Any:
    """Let ``json`` encode numpy arrays and scalars."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot log a value of type {type(obj).__name__}")


def _finite_or_none(obj: Any) -> Any:
    """Replace NaN and infinities by ``None``: JSON has no token for them."""
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        return _finite_or_none(obj.tolist())
    if isinstance(obj, Mapping):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite_or_none(v) for v in obj]
    return obj


def _encode(obj: Any) -> bytes:
    try:
        text = json.dumps(obj, allow_nan=False, default=_json_default, separators=(",", ":"))
    except ValueError:  # a NaN or infinity somewhere: rare, so pay for the walk only then
        text = json.dumps(_finite_or_none(obj), default=_json_default, separators=(",", ":"))
    return text.encode()


def _time_ns(t: float) -> int:
    return max(0, round(float(t) * 1e9))


def _stamp(t: float) -> dict[str, int]:
    """Foxglove ``time``/``duration``: ``{"sec", "nsec"}`` from seconds."""
    sec, nsec = divmod(_time_ns(t), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _xyz(v: Vector) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _quat_xyzw(quat_wxyz: Vector) -> dict[str, float]:
    """Foxglove quaternion (``x, y, z, w`` keys) from a MuJoCo ``w, x, y, z`` one."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    return {"x": x, "y": y, "z": z, "w": w}


def _pose(pos: Vector, quat_wxyz: Vector) -> dict[str, Any]:
    return {"position": _xyz(pos), "orientation": _quat_xyzw(quat_wxyz)}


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


# --------------------------------------------------------------------------------------
# Scene builders
# --------------------------------------------------------------------------------------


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
                "timestamp": _stamp(0.0),
                "frame_id": frame_id,
                "id": f"robot/{frame_id}",
                "lifetime": _stamp(0.0),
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
            entity["spheres"].append({"pose": pose, "size": _xyz((d, d, d)), "color": color})
        elif kind in ("capsule", "cylinder"):
            radius, half_length = size[0], size[1]
            d = 2 * radius
            entity["cylinders"].append(
                {
                    "pose": pose,
                    "size": _xyz((d, d, 2 * half_length)),
                    "bottom_scale": 1.0,
                    "top_scale": 1.0,
                    "color": color,
                }
            )
            if kind == "capsule":
                for sign in (-1.0, 1.0):
                    cap_pos = pos + _rotate_wxyz(quat_wxyz, (0.0, 0.0, sign * half_length))
                    entity["spheres"].append(
                        {"pose": _pose(cap_pos, quat_wxyz), "size": _xyz((d, d, d)), "color": color}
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
    zmp_xy: Sequence[float] | None,
    com_xyz: Sequence[float] | None,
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
            "timestamp": _stamp(t),
            "frame_id": "world",
            "id": entity_id,
            "lifetime": _stamp(0.0),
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
                "size": _xyz((length_m, width_m, _FOOTSTEP_THICKNESS_M)),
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
                    "size": _xyz((d, d, d)),
                    "color": _color(rgba),
                }
            )
        entities.append(marker)
    return entities


# --------------------------------------------------------------------------------------
# Writer
# --------------------------------------------------------------------------------------


class McapLogWriter:
    """Writes one run's MCAP log.

    Use it as a context manager, or call :meth:`close` in a ``finally``: the file gets
    its summary and footer whatever ended the run. :meth:`close` is idempotent, and safe
    from a signal handler: if the signal lands in the middle of a write, the close is
    deferred to the end of that write. Writes after :meth:`close` are ignored, so that
    a handler may close the log while the control loop finishes its step.

    Args:
        path: The ``.mcap`` file to create (overwritten if it exists).
        metadata: The run's string map, stored as the metadata record ``"walker"``
            (``scenario``, ``version``, ``model_sha256``, ``sole_size_m``, ...). Values
            that are not strings are converted with ``str``.

    Raises:
        LogError: The directory does not exist, or the file cannot be created.
    """

    def __init__(self, path: str | os.PathLike[str], metadata: Mapping[str, str]) -> None:
        self.path = Path(path)
        directory = self.path.parent
        if not directory.is_dir():
            raise LogError(f"{self.path}: log directory {directory} does not exist")
        try:
            self._file: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise LogError(f"{self.path}: cannot write log ({exc.strerror})") from exc
        self._closed = False
        self._busy = False
        self._close_pending = False
        self._writer = Writer(
            self._file, chunk_size=_CHUNK_SIZE_BYTES, compression=CompressionType.ZSTD
        )
        self._writer.start(profile="", library="walker")
        self._channel_ids: dict[str, int] = {}
        for topic, schema in _CHANNELS:
            schema_id = self._writer.register_schema(
                name=schema["title"], encoding="jsonschema", data=json.dumps(schema).encode()
            )
            self._channel_ids[topic] = self._writer.register_channel(
                topic=topic, message_encoding="json", schema_id=schema_id
            )
        self._sequence = 0
        self._writer.add_metadata(METADATA_NAME, {str(k): str(v) for k, v in metadata.items()})

    def __enter__(self) -> McapLogWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def _write(self, topic: str, t: float, message: Any) -> None:
        if self._closed or self._close_pending:
            return
        data = _encode(message)
        time_ns = _time_ns(t)
        self._busy = True
        try:
            self._sequence += 1
            self._writer.add_message(
                channel_id=self._channel_ids[topic],
                log_time=time_ns,
                data=data,
                publish_time=time_ns,
                sequence=self._sequence,
            )
        finally:
            self._busy = False
            if self._close_pending:
                self.close()

    def state(self, rec: Mapping[str, Any]) -> None:
        """Log one ``/walker/state`` record.

        Args:
            rec: A record with at least the fields of :data:`STATE_REQUIRED_FIELDS`
                (see ``logs/README.md`` for their units and frames); extra fields are
                logged as they are.

        Raises:
            ValueError: A required field is missing.
        """
        missing = [k for k in STATE_REQUIRED_FIELDS if k not in rec]
        if missing:
            raise ValueError(f"state record lacks {', '.join(missing)}")
        self._write(TOPIC_STATE, float(rec["t"]), dict(rec))

    def footsteps(self, t: float, steps: Sequence[Mapping[str, Any]], solve_ms: float) -> None:
        """Log a footstep plan on ``/walker/footsteps``.

        Args:
            t: Simulation time of the plan, s.
            steps: Steps with ``side``, ``x``, ``y`` (m, world), ``yaw`` (rad) and
                ``t_touchdown`` (s).
            solve_ms: Wall time the planner took, ms.
        """
        message = {
            "t": float(t),
            "solve_ms": float(solve_ms),
            "steps": [
                {
                    "side": str(s["side"]),
                    "x": float(s["x"]),
                    "y": float(s["y"]),
                    "yaw": float(s["yaw"]),
                    "t_touchdown": float(s["t_touchdown"]),
                }
                for s in steps
            ],
        }
        self._write(TOPIC_FOOTSTEPS, t, message)

    def joints(
        self,
        t: float,
        names: Sequence[str],
        q: Sequence[float] | np.ndarray,
        q_ref: Sequence[float] | np.ndarray,
        tau: Sequence[float] | np.ndarray,
    ) -> None:
        """Log joint positions (rad), references (rad) and torques (N m) on ``/walker/joints``."""
        message = {
            "t": float(t),
            "names": [str(n) for n in names],
            "q": np.asarray(q, dtype=float).tolist(),
            "q_ref": np.asarray(q_ref, dtype=float).tolist(),
            "tau": np.asarray(tau, dtype=float).tolist(),
        }
        self._write(TOPIC_JOINTS, t, message)

    def event(self, t: float, kind: str, detail: str) -> None:
        """Log a discrete event (``"start"``, ``"fall"``, ``"end"``, ...) on ``/walker/events``."""
        self._write(TOPIC_EVENTS, t, {"t": float(t), "kind": str(kind), "detail": str(detail)})

    def transforms(
        self,
        t: float,
        frames: Iterable[tuple[str, str, Sequence[float], Sequence[float]]],
    ) -> None:
        """Log frame poses on ``/tf`` as ``foxglove.FrameTransforms``.

        Args:
            t: Simulation time, s.
            frames: ``(parent, child, pos_parent_child, quat_wxyz_parent_child)`` tuples:
                the child frame's position (m) and orientation in the parent frame.
                Quaternions are MuJoCo's ``w, x, y, z``; they are written as Foxglove's
                ``{x, y, z, w}``.
        """
        stamp = _stamp(t)
        message = {
            "transforms": [
                {
                    "timestamp": stamp,
                    "parent_frame_id": str(parent),
                    "child_frame_id": str(child),
                    "translation": _xyz(pos),
                    "rotation": _quat_xyzw(quat_wxyz),
                }
                for parent, child, pos, quat_wxyz in frames
            ]
        }
        self._write(TOPIC_TF, t, message)

    def scene(self, t: float, entities: Iterable[Mapping[str, Any]]) -> None:
        """Log a ``foxglove.SceneUpdate`` on ``/scene``.

        Args:
            t: Simulation time, s; it stamps the entities built without a time
                (:func:`robot_entities`).
            entities: Entities from :func:`robot_entities` and :func:`marker_entities`.
        """
        stamp = _stamp(t)
        stamped = []
        for entity in entities:
            copy = dict(entity)
            if copy.get("timestamp") in (None, {"sec": 0, "nsec": 0}):
                copy["timestamp"] = stamp
            stamped.append(copy)
        self._write(TOPIC_SCENE, t, {"deletions": [], "entities": stamped})

    def flush(self) -> None:
        """Push the finished chunks to the operating system."""
        if not self._closed:
            self._file.flush()

    def close(self) -> None:
        """Write the summary and footer and close the file. Idempotent."""
        if self._closed:
            return
        if self._busy:
            # A signal handler interrupted a write: finishing now would interleave
            # records, so let the write close the log when it returns.
            self._close_pending = True
            return
        self._closed = True
        try:
            self._writer.finish()
        finally:
            self._file.close()


# --------------------------------------------------------------------------------------
# Reader
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WalkerLog:
    """A run log read back by :func:`read_log`.

    Attributes:
        path: The file read.
        metadata: The ``"walker"`` metadata record (empty if absent).
        states: ``/walker/state`` records in the order written.
        footsteps: ``/walker/footsteps`` messages (``t``, ``solve_ms``, ``steps``).
        joints: ``/walker/joints`` messages (``t``, ``names``, ``q``, ``q_ref``, ``tau``).
        events: ``/walker/events`` messages (``t``, ``kind``, ``detail``).
        truncated: Whether the file lacked its summary (the writer never closed it) and
            was read up to the point where it breaks off.
    """

    path: Path
    metadata: dict[str, str]
    states: list[dict[str, Any]] = field(default_factory=list)
    footsteps: list[dict[str, Any]] = field(default_factory=list)
    joints: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    truncated: bool = False

    @property
    def sole_size_m(self) -> tuple[float, float]:
        """Sole (length, width) in m, from the metadata key ``sole_size_m``.

        Raises:
            LogError: The key is missing or is not a JSON array of two numbers.
        """
        text = self.metadata.get("sole_size_m")
        if text is None:
            raise LogError(f"{self.path}: metadata lacks sole_size_m")
        try:
            length_m, width_m = (float(v) for v in json.loads(text))
        except (ValueError, TypeError) as exc:
            raise LogError(f"{self.path}: bad metadata sole_size_m {text!r}") from exc
        return length_m, width_m


_READ_TOPICS = (TOPIC_STATE, TOPIC_FOOTSTEPS, TOPIC_JOINTS, TOPIC_EVENTS)


class _Collected:
    """What a pass over the file found."""

    def __init__(self) -> None:
        self.metadata: dict[str, str] = {}
        self.by_topic: dict[str, list[dict[str, Any]]] = {t: [] for t in _READ_TOPICS}
        self.topics: set[str] = set()

    def add(self, topic: str, data: bytes) -> None:
        if topic in self.by_topic:
            self.by_topic[topic].append(json.loads(data))


def _read_indexed(path: Path) -> _Collected | None:
    """Read through the summary; ``None`` when the file has none (or a broken one)."""
    collected = _Collected()
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            return None
        collected.topics = {c.topic for c in summary.channels.values()}
        for _, channel, message in reader.iter_messages(
            topics=list(_READ_TOPICS), log_time_order=False
        ):
            collected.add(channel.topic, message.data)
        for record in reader.iter_metadata():
            if record.name == METADATA_NAME:
                collected.metadata = dict(record.metadata)
    return collected


def _read_streaming(path: Path) -> _Collected:
    """Read record by record from the start, keeping everything before a break."""
    collected = _Collected()
    channels: dict[int, str] = {}
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream).records:
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                    collected.topics.add(record.topic)
                elif isinstance(record, Message):
                    collected.add(channels.get(record.channel_id, ""), record.data)
                elif isinstance(record, Metadata) and record.name == METADATA_NAME:
                    collected.metadata = dict(record.metadata)
        except Exception:  # any parse error marks where the file breaks off
            pass
    return collected


def read_log(path: str | os.PathLike[str]) -> WalkerLog:
    """Read a whole run log.

    A log whose writer never closed it (the process was killed) has no summary; it is
    then read from the start up to the point where it breaks off.

    Args:
        path: The ``.mcap`` file.

    Returns:
        The log's metadata and its state, footstep, joint and event messages.

    Raises:
        LogError: The file is missing or a directory, is not MCAP, lacks the
            ``/walker/state`` channel, or holds no state message that can be read.
    """
    path = Path(path)
    if path.is_dir():
        raise LogError(f"{path}: is a directory; expected an MCAP log file")
    if not path.is_file():
        raise LogError(f"{path}: no such log file")
    try:
        with open(path, "rb") as stream:
            magic = stream.read(len(MCAP_MAGIC))
    except OSError as exc:
        raise LogError(f"{path}: cannot read log ({exc.strerror})") from exc
    if magic != MCAP_MAGIC:
        raise LogError(f"{path}: not an MCAP file")
    truncated = False
    try:
        collected = _read_indexed(path)
    except Exception:  # a damaged summary: fall back to streaming
        collected = None
    if collected is None:
        truncated = True
        collected = _read_streaming(path)
    if truncated and not collected.topics:
        raise LogError(f"{path}: damaged MCAP file (no channel could be read)")
    if TOPIC_STATE not in collected.topics:
        raise LogError(f"{path}: not a walker log (no {TOPIC_STATE} channel)")
    if not collected.by_topic[TOPIC_STATE]:
        raise LogError(f"{path}: no readable {TOPIC_STATE} message")
    return WalkerLog(
        path=path,
        metadata=collected.metadata,
        states=collected.by_topic[TOPIC_STATE],
        footsteps=collected.by_topic[TOPIC_FOOTSTEPS],
        joints=collected.by_topic[TOPIC_JOINTS],
        events=collected.by_topic[TOPIC_EVENTS],
        truncated=truncated,
    )
