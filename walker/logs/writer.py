"""The MCAP writer the control loop feeds.

Timestamps: a message at simulation time ``t`` (s) has ``log_time = publish_time =
round(t * 1e9)`` ns, so the log's clock is the simulation clock, starting at zero.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.writer import CompressionType, Writer

from walker.errors import LogError
from walker.logs.scene import foxglove_quaternion, foxglove_time, foxglove_vector3, log_time_ns
from walker.logs.schemas import (
    CHANNELS,
    STATE_REQUIRED_FIELDS,
    TOPIC_EVENTS,
    TOPIC_FOOTSTEPS,
    TOPIC_JOINTS,
    TOPIC_SCENE,
    TOPIC_STATE,
    TOPIC_TF,
)

METADATA_NAME = "walker"
"""Name of the MCAP metadata record that holds the run's string map."""

# Chunks are written whole: a process killed with SIGKILL loses at most one unfinished
# chunk, so keep them small enough that this is a fraction of a second of state.
_CHUNK_SIZE_BYTES = 128 * 1024


# JSON encoding helpers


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
        for topic, schema in CHANNELS:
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
        if self._closed:
            return
        data = _encode(message)
        time_ns = log_time_ns(t)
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
        stamp = foxglove_time(t)
        message = {
            "transforms": [
                {
                    "timestamp": stamp,
                    "parent_frame_id": str(parent),
                    "child_frame_id": str(child),
                    "translation": foxglove_vector3(pos),
                    "rotation": foxglove_quaternion(quat_wxyz),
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
        stamp = foxglove_time(t)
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
        self._closed = True
        try:
            self._writer.finish()
        finally:
            self._file.close()
