"""Reading a run log back (``walker report``, tests)."""

from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import zstandard
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata
from mcap.stream_reader import StreamReader

from walker.errors import LogError
from walker.logs.schemas import TOPIC_EVENTS, TOPIC_FOOTSTEPS, TOPIC_JOINTS, TOPIC_STATE
from walker.logs.writer import METADATA_NAME

MCAP_MAGIC = b"\x89MCAP0\r\n"
_TRUNCATION_ERRORS = (McapError, struct.error)
"""What the mcap reader raises where a file breaks off (a record cut short)."""
_DAMAGE_ERRORS = (McapError, struct.error, OSError, EOFError, ValueError, LogError,
                  zstandard.ZstdError, RuntimeError, KeyError, IndexError, TypeError,
                  MemoryError, OverflowError)  # fmt: skip
"""What reading a damaged file raises: a record cut short or garbled, a chunk that does
not decompress (zstd, lz4: RuntimeError), a seek past either end, an index naming a
channel or schema that is not there, a length that asks for more memory than there is,
a message that is not JSON."""


@dataclass(frozen=True)
class WalkerLog:
    """A run log read back by :func:`read_log`.

    Attributes:
        path: The file read.
        metadata: The ``"walker"`` metadata record (empty if absent).
        states: ``/walker/state`` records in the order written.
        footsteps: ``/walker/footsteps`` messages (``t``, ``solve_ms``, ``steps``).
        joints: ``/walker/joints`` messages (``t``, ``names``, ``q``, ``q_ref``, ``tau``),
            with ``q``, ``q_ref`` and ``tau`` as lists in the order of ``names`` (the file
            holds them keyed by name; logs before that held lists, read the same).
        events: ``/walker/events`` messages (``t``, ``kind``, ``detail``).
        truncated: Whether the file lacked its summary (the writer never closed it) and
            was read up to the point where it breaks off.
        damage: ``None`` for a sound file (closed, or cut short between records); else
            where and how the file is damaged (``"at byte 5120 of 40960: zstd: Data
            corruption detected"``): what came before was read.
    """

    path: Path
    metadata: dict[str, str]
    states: list[dict[str, Any]] = field(default_factory=list)
    footsteps: list[dict[str, Any]] = field(default_factory=list)
    joints: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    truncated: bool = False
    damage: str | None = None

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
        self.damage: str | None = None

    def add(self, topic: str, data: bytes) -> None:
        """Decode one message of a topic the reader keeps.

        Raises:
            LogError: The message is not JSON: the log was not written by walker, or
                was altered (a cut-off file ends between records, never inside one).
        """
        if topic not in self.by_topic:
            return
        try:
            message = json.loads(data)
        except ValueError as exc:
            count = len(self.by_topic[topic])
            raise LogError(f"message {count} on {topic} is not valid JSON ({exc})") from exc
        if topic == TOPIC_JOINTS:
            message = _joint_lists(message)
        self.by_topic[topic].append(message)


def _joint_lists(message: dict[str, Any]) -> dict[str, Any]:
    """A joints message with ``q``, ``q_ref`` and ``tau`` as lists in ``names`` order
    (they are objects keyed by joint name in the file; a missing joint reads NaN)."""
    names = message.get("names") or []
    for key in ("q", "q_ref", "tau"):
        value = message.get(key)
        if isinstance(value, dict):
            message[key] = [value.get(n, math.nan) for n in names]
    return message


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
    """Read record by record from the start, keeping everything before a break; a break
    before the file's end is damage, said in :attr:`_Collected.damage`."""
    collected = _Collected()
    channels: dict[int, str] = {}
    size = path.stat().st_size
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
        except _DAMAGE_ERRORS as exc:  # the file breaks off here; keep what came before
            at = stream.tell()
            if at < size or not isinstance(exc, _TRUNCATION_ERRORS):
                reason = " ".join(str(exc).split()) or type(exc).__name__
                collected.damage = f"at byte {at} of {size}: {reason}"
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
        try:
            collected = _read_indexed(path)
        except _DAMAGE_ERRORS:  # a damaged summary or chunk: fall back to streaming
            collected = None
        if collected is None:
            truncated = True
            collected = _read_streaming(path)
    except LogError as exc:
        raise LogError(f"{path}: {exc}") from exc
    if truncated and not collected.topics:
        detail = f"at byte {collected.damage}" if collected.damage else "cut short"
        raise LogError(
            f"{path}: damaged MCAP file ({detail}): nothing readable "
            f"({path.stat().st_size} bytes, no channel)"
        )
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
        damage=collected.damage,
    )
