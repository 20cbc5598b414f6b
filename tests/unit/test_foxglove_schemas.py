"""The log as Foxglove reads it: JSON schemas in its parser's subset, official protobufs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from walker.logs.foxglove_check import check_log
from walker.logs.scene import marker_entities, robot_entities
from walker.logs.schemas import (
    STATE_SCHEMA,
    TOPIC_EVENTS,
    TOPIC_FOOTSTEPS,
    TOPIC_JOINTS,
    TOPIC_LOG,
    TOPIC_MARKERS,
    TOPIC_ROBOT,
    TOPIC_STATE,
    TOPIC_TF,
    all_json_schemas,
    foxglove_schema_problems,
)
from walker.logs.writer import McapLogWriter

LAYOUT = Path(__file__).resolve().parents[2] / "logs" / "foxglove_layout.json"
METADATA = {"scenario": "", "version": "0", "model_sha256": "0", "sole_size_m": "[0.24, 0.14]"}


@pytest.mark.parametrize("schema", all_json_schemas(["left_knee", "right_knee"]))
def test_every_json_schema_is_in_foxglove_subset(schema: dict) -> None:
    assert foxglove_schema_problems(schema) == []


def test_state_schema_declares_one_type_per_field() -> None:
    def walk(node: object) -> None:
        if isinstance(node, dict):
            assert not isinstance(node.get("type"), list), node
            assert node.get("type") != "null"
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(STATE_SCHEMA)
    written = {"zmp_command", "dcm_error", "pelvis", "ik_error_m", "has_zmp_measured"}
    assert written <= set(STATE_SCHEMA["properties"])


@pytest.mark.parametrize(
    ("schema", "complaint"),
    [
        ({"type": "array"}, "object"),
        ({"type": "object"}, "properties"),
        ({"type": "object", "properties": {"a": {"type": ["array", "null"]}}}, "one type"),
        ({"type": "object", "properties": {"a": {"type": "null"}}}, "unsupported type"),
        (
            {"type": "object", "properties": {"a": {"type": "array", "items": {"type": "array"}}}},
            "array items",
        ),
        ({"type": "object", "properties": {"a": {"type": "object"}}}, "properties"),
        (
            {"type": "object", "properties": {"a": {"oneOf": [{"type": "string"}]}}},
            "oneOf",
        ),
    ],
)
def test_the_checker_refuses_what_foxglove_refuses(schema: dict, complaint: str) -> None:
    problems = foxglove_schema_problems(schema)
    assert problems and any(complaint in p for p in problems), problems


def _fake_state(i: int) -> dict:
    x = 0.001 * i
    return {
        "t": 0.005 * i,
        "com": [x, 0.0, 0.8],
        "com_planned": [x, 0.0, 0.8],
        "zmp_reference": [x, 0.0],
        "zmp_planned": [x, 0.0],
        "zmp_measured": None if i % 7 == 0 else [x, 0.001],
        "zmp_ft": [x, 0.002],
        "support": "double",
        "contact": {"left": True, "right": i % 7 != 0},
        "feet": {
            "left": {"pos": [x, 0.1, 0.0], "yaw": 0.0},
            "right": {"pos": [x, -0.1, 0.0], "yaw": 0.0},
        },
    }


def test_a_written_log_reads_as_foxglove_reads_it(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    geoms = [{"body_name": "pelvis", "type": "box", "size": [0.1, 0.1, 0.1]}]
    with McapLogWriter(path, METADATA) as log:
        log.robot(0.0, robot_entities(geoms))
        log.event(0.0, "start", "synthetic")
        log.footsteps(0.0, [], 0.1)
        for i in range(50):
            state = _fake_state(i)
            log.state(state)
            log.joints(state["t"], ["a", "b"], [0.0, 1.0], [0.0, 1.0], [0.0, 0.0])
            log.transforms(state["t"], [("world", "pelvis", [0, 0, 0.8], [1, 0, 0, 0])])
            if i % 10 == 0:
                entities = marker_entities(
                    state["t"], [], state["zmp_planned"], state["zmp_measured"],
                    state["com"], [], (0.24, 0.14),
                )  # fmt: skip
                log.markers(state["t"], entities)
        log.event(0.25, "end", "completed")
    result = check_log(path)
    assert result.problems == []
    assert result.counts[TOPIC_STATE] == result.counts[TOPIC_JOINTS] == 50
    assert {TOPIC_EVENTS, TOPIC_FOOTSTEPS, TOPIC_TF, TOPIC_ROBOT, TOPIC_MARKERS, TOPIC_LOG} <= set(
        result.counts
    )
    assert all(isinstance(m, FrameTransforms) for m in result.messages[TOPIC_TF])
    assert all(isinstance(m, SceneUpdate) for m in result.messages[TOPIC_MARKERS])
    assert [m.message for m in result.messages[TOPIC_LOG]] == ["start: synthetic", "end: completed"]
    assert all(isinstance(m, Log) for m in result.messages[TOPIC_LOG])


def test_the_layout_names_only_what_the_log_has() -> None:
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    kinds = {key.split("!")[0] for key in panels}
    assert {"3D", "Plot", "StateTransitions", "RosOut"} <= kinds
    three_d = next(v for k, v in panels.items() if k.startswith("3D!"))
    assert three_d["followTf"] == "pelvis"
    assert set(three_d["topics"]) == {TOPIC_ROBOT, TOPIC_MARKERS}
    state_fields = set(STATE_SCHEMA["properties"])
    for key, panel in panels.items():
        for entry in panel.get("paths", []):
            topic, _, field_path = entry["value"].partition(".")
            assert topic == TOPIC_STATE, key
            assert re.split(r"[.\[]", field_path)[0] in state_fields, entry["value"]
    # every panel of the tree has a config and every config is in the tree
    tree = json.dumps(layout["layout"])
    assert all(f'"{key}"' in tree for key in panels)
