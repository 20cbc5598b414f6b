"""The MCAP writer the control loop feeds.

Timestamps: a message at simulation time ``t`` (s) has ``log_time = publish_time =
round(t * 1e9)`` ns, so the log's clock is the simulation clock, starting at zero. The
log time never runs backwards: a message stamped before the latest one written (on any
channel) is written at the latest time instead.

walker's records are JSON; the Foxglove channels (``/tf``, ``/robot``, ``/markers``,
``/log``) are protobuf, with the ``FileDescriptorSet`` of the official Foxglove message
as the schema (``mcap-protobuf-support``'s ``register_schema``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np
import orjson
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.message import Message as ProtobufMessage
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from walker.errors import LogError
from walker.logs.scene import (
    frame_transforms,
    log_message,
    log_time_ns,
    scene_update,
)
from walker.logs.schemas import (
    JSON_CHANNELS,
    OPTIONAL_VECTOR_FIELDS,
    STATE_FIELDS,
    STATE_REQUIRED_FIELDS,
    TOPIC_EVENTS,
    TOPIC_FOOTSTEPS,
    TOPIC_JOINTS,
    TOPIC_LOG,
    TOPIC_MARKERS,
    TOPIC_ROBOT,
    TOPIC_STATE,
    TOPIC_TF,
    joints_schema,
)

PROTOBUF_CHANNELS: tuple[tuple[str, type[ProtobufMessage]], ...] = (
    (TOPIC_TF, FrameTransforms),
    (TOPIC_ROBOT, SceneUpdate),
    (TOPIC_MARKERS, SceneUpdate),
    (TOPIC_LOG, Log),
)
"""The Foxglove channels and their official protobuf message classes."""

METADATA_NAME = "walker"
"""Name of the MCAP metadata record that holds the run's string map."""

# Chunks are written whole: a process killed with SIGKILL loses at most one unfinished
# chunk, so keep them small enough that this is a fraction of a second of state.
_CHUNK_SIZE_BYTES = 128 * 1024


_STATE_REQUIRED = frozenset(STATE_REQUIRED_FIELDS)

# JSON encoding helpers


def _json_default(obj: Any) -> Any:
    """Let ``json`` encode numpy arrays and scalars."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot log a value of type {type(obj).__name__}")


def _encode(obj: Any) -> bytes:
    """Compact UTF-8 JSON; NaN and infinities become ``null`` (orjson's rule, and
    :func:`_finite_or_none`'s); numpy arrays and scalars through :func:`_json_default`
    (a float32 is widened to the same float64 that ``json`` wrote). Floats are written
    shortest round-trip, so they read back to the same bits as before."""
    return orjson.dumps(obj, default=_json_default)


class McapLogWriter:
    """Writes one run's MCAP log.

    Use it as a context manager, or call :meth:`close` in a ``finally``: the file gets
    its summary and footer whatever ended the run. :meth:`close` is idempotent, and
    writes after it are ignored. Signals never close the log themselves: the run's
    handler sets a flag, the loop stops at the next control period, and the ``finally``
    closes the log between two writes.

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
        self._writer = Writer(
            self._file, chunk_size=_CHUNK_SIZE_BYTES, compression=CompressionType.ZSTD
        )
        self._writer.start(profile="", library="walker")
        self._channel_ids: dict[str, int] = {}
        for topic, schema in JSON_CHANNELS:
            self._register_json(topic, schema)
        schema_ids: dict[type[ProtobufMessage], int] = {}
        for topic, message_class in PROTOBUF_CHANNELS:
            if message_class not in schema_ids:
                schema_ids[message_class] = register_schema(self._writer, message_class)
            schema_id = schema_ids[message_class]
            self._channel_ids[topic] = self._writer.register_channel(
                topic=topic, message_encoding="protobuf", schema_id=schema_id
            )
        self._joint_names: tuple[str, ...] | None = None
        self._joint_names_given: tuple[str, ...] | None = None
        self._sequence = 0
        self._last_time_ns = 0
        self._writer.add_metadata(METADATA_NAME, {str(k): str(v) for k, v in metadata.items()})

    def _register_json(self, topic: str, schema: Mapping[str, Any]) -> None:
        schema_id = self._writer.register_schema(
            name=schema["title"], encoding="jsonschema", data=json.dumps(schema).encode()
        )
        self._channel_ids[topic] = self._writer.register_channel(
            topic=topic, message_encoding="json", schema_id=schema_id
        )

    def __enter__(self) -> McapLogWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def _write(self, topic: str, t: float, message: Any) -> None:
        if self._closed:
            return
        if isinstance(message, ProtobufMessage):
            data = message.SerializeToString()
        else:
            data = _encode(message)
        # The log's clock never runs backwards, whichever channel: a late stamp is
        # written at the latest time already written.
        time_ns = max(log_time_ns(t), self._last_time_ns)
        self._last_time_ns = time_ns
        self._sequence += 1
        self._writer.add_message(
            channel_id=self._channel_ids[topic],
            log_time=time_ns,
            data=data,
            publish_time=time_ns,
            sequence=self._sequence,
        )

    def state(self, rec: Mapping[str, Any]) -> None:
        """Log one ``/walker/state`` record.

        Args:
            rec: A record with at least the fields of :data:`STATE_REQUIRED_FIELDS`
                and only fields of :data:`STATE_FIELDS` (see ``logs/README.md`` for
                their units and frames). ``zmp_measured`` and ``zmp_ft`` may be
                ``None`` or absent: they are then left out and ``has_zmp_measured`` /
                ``has_zmp_ft`` are false.

        Raises:
            ValueError: A required field is missing, or a field is not in the schema.
        """
        keys = rec.keys()
        if not (keys >= _STATE_REQUIRED and keys <= STATE_FIELDS):  # one test when valid
            missing = [k for k in STATE_REQUIRED_FIELDS if k not in rec]
            if missing:
                raise ValueError(f"state record lacks {', '.join(missing)}")
            unknown = sorted(set(rec) - STATE_FIELDS)
            raise ValueError(f"state record has fields the schema lacks: {', '.join(unknown)}")
        message = dict(rec)
        for key, flag in OPTIONAL_VECTOR_FIELDS:
            present = message.get(key) is not None
            if not present:
                message.pop(key, None)
            message[flag] = present
        self._write(TOPIC_STATE, float(rec["t"]), message)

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
        """Log joint positions (rad), references (rad) and torques (N m) on ``/walker/joints``.

        Each of ``q``, ``q_ref`` and ``tau`` is written as an object keyed by joint
        name. The channel is registered at the first call, with a schema that names
        these joints; later calls must give the same names.

        Raises:
            ValueError: The names differ from the first call's, or a length differs.
        """
        given = names
        if names is self._joint_names_given and self._joint_names is not None:
            names = self._joint_names  # the same tuple as before: checked then
        else:
            names = tuple(str(n) for n in names)
        if self._joint_names is None:
            if not self._closed:
                self._register_json(TOPIC_JOINTS, joints_schema(names))
            self._joint_names = names
        elif names != self._joint_names:
            raise ValueError(f"joint names changed from {self._joint_names} to {names}")
        if isinstance(given, tuple):
            self._joint_names_given = given
        n = len(names)
        message: dict[str, Any] = {"t": float(t), "names": list(names)}
        for key, column in (("q", q), ("q_ref", q_ref), ("tau", tau)):
            array = np.asarray(column, dtype=float).tolist()
            if len(array) != n:
                raise ValueError(f"{key} has {len(array)} values for {n} joints")
            message[key] = dict(zip(names, array, strict=True))
        self._write(TOPIC_JOINTS, t, message)

    def event(self, t: float, kind: str, detail: str) -> None:
        """Log a discrete event (``"start"``, ``"fall"``, ``"end"``, ...).

        It goes to ``/walker/events`` (JSON, read back by :func:`read_log`) and, as a
        ``foxglove.Log`` line, to ``/log`` (Foxglove's Log panel).
        """
        kind, detail = str(kind), str(detail)
        self._write(TOPIC_EVENTS, t, {"t": float(t), "kind": kind, "detail": detail})
        self._write(TOPIC_LOG, t, log_message(t, kind, detail))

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
                Quaternions are MuJoCo's ``w, x, y, z``.
        """
        self._write(TOPIC_TF, t, frame_transforms(t, frames))

    def transforms_message(self, t: float, message: FrameTransforms) -> None:
        """Log a ready ``foxglove.FrameTransforms`` on ``/tf`` (see
        :class:`~walker.logs.scene.FrameTransformsBuffer`)."""
        self._write(TOPIC_TF, t, message)

    def robot(self, t: float, entities: Iterable[Any]) -> None:
        """Log the robot's geometry (:func:`robot_entities`) on ``/robot``."""
        self._write(TOPIC_ROBOT, t, scene_update(entities))

    def markers(self, t: float, entities: Iterable[Any]) -> None:
        """Log the walking markers (:func:`marker_entities`) on ``/markers``."""
        self._write(TOPIC_MARKERS, t, scene_update(entities))

    def flush(self) -> None:
        """Push the finished chunks to the operating system."""
        if not self._closed:
            self._file.flush()

    def close(self) -> None:
        """Write the summary and footer and close the file. Idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
        finally:
            self._file.close()
