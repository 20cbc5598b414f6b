"""Check a log the way Foxglove reads it: its JSON schemas and protobuf messages.

``python -m walker.logs.foxglove_check LOG...`` prints one line per channel and exits
1 when a JSON schema is outside the subset Foxglove's parser accepts, a JSON message
does not parse, a protobuf message does not decode with the official Foxglove class
(or its schema is not that class's ``FileDescriptorSet``), or a channel's log time
runs backwards. The tests run the same checks (:func:`check_log`).
"""

from __future__ import annotations

import json
import os
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.descriptor_pb2 import FileDescriptorSet
from google.protobuf.message import DecodeError
from google.protobuf.message import Message as ProtobufMessage
from mcap.reader import make_reader
from mcap_protobuf.schema import build_file_descriptor_set

from walker.logs.schemas import foxglove_schema_problems

OFFICIAL_CLASSES: dict[str, type[ProtobufMessage]] = {
    "foxglove.FrameTransforms": FrameTransforms,
    "foxglove.SceneUpdate": SceneUpdate,
    "foxglove.Log": Log,
}
"""The Foxglove messages walker writes, by schema name."""


@dataclass
class LogCheck:
    """What :func:`check_log` found.

    Attributes:
        counts: Messages per topic.
        decoded: Protobuf messages decoded per topic (their official class instances
            are kept in ``messages`` for the caller to inspect).
        messages: Decoded protobuf messages per topic, in file order.
        problems: Everything Foxglove would refuse or that breaks the log's rules.
    """

    counts: Counter[str] = field(default_factory=Counter)
    messages: dict[str, list[ProtobufMessage]] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)


def check_log(path: str | os.PathLike[str]) -> LogCheck:
    """Read every message of a log as Foxglove would, and check the log's rules."""
    result = LogCheck()
    last_time: dict[str, int] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None:
            result.problems.append("no summary (the writer never closed the file)")
            return result
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            if schema is None:
                result.problems.append(f"{channel.topic}: no schema")
            elif channel.message_encoding == "json":
                if schema.encoding != "jsonschema":
                    result.problems.append(f"{channel.topic}: schema encoding {schema.encoding}")
                    continue
                problems = foxglove_schema_problems(json.loads(schema.data))
                result.problems += [f"{channel.topic} ({schema.name}): {p}" for p in problems]
            elif channel.message_encoding == "protobuf":
                official = OFFICIAL_CLASSES.get(schema.name)
                if official is None or schema.encoding != "protobuf":
                    result.problems.append(f"{channel.topic}: unexpected schema {schema.name}")
                    continue
                stored = FileDescriptorSet.FromString(schema.data)
                if stored != build_file_descriptor_set(official):
                    result.problems.append(
                        f"{channel.topic}: schema is not the official {schema.name} descriptor"
                    )
            else:
                result.problems.append(f"{channel.topic}: encoding {channel.message_encoding}")
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            topic = channel.topic
            result.counts[topic] += 1
            if message.log_time < last_time.get(topic, 0):
                result.problems.append(
                    f"{topic}: log time runs backwards at message {result.counts[topic]}"
                )
            last_time[topic] = message.log_time
            if channel.message_encoding == "json":
                try:
                    json.loads(message.data)
                except ValueError as exc:
                    result.problems.append(f"{topic}: a message is not JSON ({exc})")
            elif schema is not None and schema.name in OFFICIAL_CLASSES:
                try:
                    decoded = OFFICIAL_CLASSES[schema.name].FromString(message.data)
                except DecodeError as exc:
                    result.problems.append(f"{topic}: a message does not decode ({exc})")
                    continue
                result.messages.setdefault(topic, []).append(decoded)
    return result


def main(argv: Sequence[str] | None = None) -> int:
    """Check the logs named on the command line; 0 when all pass."""
    paths = list(sys.argv[1:] if argv is None else argv)
    failed = False
    for path in paths:
        result = check_log(path)
        counts = ", ".join(f"{t} {n}" for t, n in sorted(result.counts.items()))
        print(f"{path}: {'ok' if not result.problems else 'PROBLEMS'} ({counts})")
        for problem in result.problems:
            print(f"  {problem}")
        failed = failed or bool(result.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
