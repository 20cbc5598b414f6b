"""The log's channels, their encodings and schemas.

walker's own records are JSON (message encoding ``json``, schema encoding
``jsonschema``); what Foxglove draws uses Foxglove's official protobuf schemas
(message encoding ``protobuf``, the schema a ``FileDescriptorSet`` from
``foxglove-schemas-protobuf``). The channels, field by field, are documented in
``logs/README.md``:

=====================  ============================  =====================================
topic                  schema                        content
=====================  ============================  =====================================
``/walker/state``      ``walker.State`` (JSON)       CoM, ZMPs, support, contacts, feet
``/walker/footsteps``  ``walker.Footsteps`` (JSON)   the footstep plan and its solve time
``/walker/joints``     ``walker.Joints`` (JSON)      joint positions, references, torques
``/walker/events``     ``walker.Event`` (JSON)       start, regenerate, push, fall, end
``/tf``                ``foxglove.FrameTransforms``  body poses
``/robot``             ``foxglove.SceneUpdate``      the robot's geometry, every second
``/markers``           ``foxglove.SceneUpdate``      ZMPs, CoM, support polygon, footsteps
``/log``               ``foxglove.Log``              the events, for Foxglove's Log panel
=====================  ============================  =====================================

Every JSON schema stays inside the subset that Foxglove's JSON-schema parser accepts
(see :func:`foxglove_schema_problems`): an object at the root, every object with its
``properties``, one ``type`` per field (never a list such as ``["array", "null"]``),
arrays of one item type and no arrays of arrays. A value that may be absent is left
out of the message and flagged by a boolean (``has_zmp_measured``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

TOPIC_STATE = "/walker/state"
TOPIC_FOOTSTEPS = "/walker/footsteps"
TOPIC_JOINTS = "/walker/joints"
TOPIC_EVENTS = "/walker/events"
TOPIC_TF = "/tf"
TOPIC_ROBOT = "/robot"
TOPIC_MARKERS = "/markers"
TOPIC_LOG = "/log"

_NUMBER: dict[str, Any] = {"type": "number"}
_BOOLEAN: dict[str, Any] = {"type": "boolean"}


def _vector_schema(n: int, description: str) -> dict[str, Any]:
    return {
        "type": "array",
        "items": _NUMBER,
        "minItems": n,
        "maxItems": n,
        "description": description,
    }


def _sides_schema(item: Mapping[str, Any], description: str) -> dict[str, Any]:
    return {
        "type": "object",
        "description": description,
        "properties": {"left": dict(item), "right": dict(item)},
        "required": ["left", "right"],
    }


_FOOT_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "pos": _vector_schema(3, "sole centre, m, world"),
        "yaw": {"type": "number", "description": "sole heading about world z, rad"},
    },
    "required": ["pos", "yaw"],
}

STATE_REQUIRED_FIELDS: tuple[str, ...] = (
    "t",
    "com",
    "com_planned",
    "zmp_reference",
    "zmp_planned",
    "support",
    "contact",
    "feet",
)
"""Fields every ``/walker/state`` record carries (``has_zmp_*`` are added by the writer)."""

OPTIONAL_VECTOR_FIELDS: tuple[tuple[str, str], ...] = (
    ("zmp_measured", "has_zmp_measured"),
    ("zmp_ft", "has_zmp_ft"),
)
"""State fields that have no value at times (no foot loaded), with their flag."""

STATE_SCHEMA: dict[str, Any] = {
    "title": "walker.State",
    "description": "Walking state at one control period. Positions in m in the world frame.",
    "type": "object",
    "properties": {
        "t": {"type": "number", "description": "simulation time, s"},
        "com": _vector_schema(3, "measured CoM, m, world"),
        "com_planned": _vector_schema(3, "planned CoM (of the IK reference posture), m, world"),
        "zmp_reference": _vector_schema(2, "ZMP reference of the footsteps, m, world"),
        "zmp_planned": _vector_schema(2, "ZMP of the executing pattern, m, world"),
        "has_zmp_measured": {
            "type": "boolean",
            "description": "whether zmp_measured is present (a foot on the ground)",
        },
        "zmp_measured": _vector_schema(
            2, "ZMP (CoP) of the contact forces, m, world; absent in flight"
        ),
        "has_zmp_ft": {
            "type": "boolean",
            "description": "whether zmp_ft is present (a foot carries load)",
        },
        "zmp_ft": _vector_schema(2, "ZMP of the ankle force/torque sensors, m, world"),
        "zmp_command": _vector_schema(2, "the stabilizer's ZMP command, m, world"),
        "dcm_error": _vector_schema(2, "measured minus planned DCM, m, world"),
        "support": {
            "type": "string",
            "enum": ["left", "right", "double"],
            "description": "planned support phase",
        },
        "contact": _sides_schema(_BOOLEAN, "measured contact of each foot"),
        "feet": _sides_schema(_FOOT_SCHEMA, "measured sole poses"),
        "pelvis": {
            "type": "object",
            "description": "measured pelvis pose",
            "properties": {
                "pos": _vector_schema(3, "pelvis origin, m, world"),
                "quat_wxyz": _vector_schema(4, "pelvis orientation (w, x, y, z), world"),
            },
            "required": ["pos", "quat_wxyz"],
        },
        "ik_error_m": {
            "type": "number",
            "description": "largest pelvis or sole target error of the IK solve, m",
        },
        "feet_touching": {
            "type": "boolean",
            "description": "whether the two soles touch each other",
        },
        "touchdown": {
            "type": "object",
            "description": "a foot touched down off its planned time in this period "
            "(present only then; F/T sensors)",
            "properties": {
                "side": {"type": "string", "enum": ["left", "right"]},
                "timing": {"type": "string", "enum": ["early", "late"]},
                "dt_s": {
                    "type": "number",
                    "description": "measured minus planned touchdown time, s",
                },
            },
            "required": ["side", "timing", "dt_s"],
        },
    },
    "required": [*STATE_REQUIRED_FIELDS, "has_zmp_measured", "has_zmp_ft"],
    "additionalProperties": False,
}

STATE_FIELDS: frozenset[str] = frozenset(STATE_SCHEMA["properties"])
"""Every field a ``/walker/state`` record may carry; the writer refuses any other."""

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


def joints_schema(names: Sequence[str]) -> dict[str, Any]:
    """The ``/walker/joints`` schema for these joints: ``q``, ``q_ref`` and ``tau`` are
    objects keyed by joint name, so that Foxglove plots ``/walker/joints.q.left_knee``."""

    def by_name(description: str) -> dict[str, Any]:
        return {
            "type": "object",
            "description": description,
            "properties": {str(n): _NUMBER for n in names},
            "required": [str(n) for n in names],
        }

    return {
        "title": "walker.Joints",
        "description": "Joint positions (rad), IK references (rad) and torques (N m), by name.",
        "type": "object",
        "properties": {
            "t": {"type": "number", "description": "simulation time, s"},
            "names": {
                "type": "array",
                "items": {"type": "string"},
                "description": "the joints, in walker's order",
            },
            "q": by_name("measured joint positions, rad"),
            "q_ref": by_name("joint references from IK and the stabilizer, rad"),
            "tau": by_name("actuator torques, N m"),
        },
        "required": ["t", "names", "q", "q_ref", "tau"],
    }


EVENT_SCHEMA: dict[str, Any] = {
    "title": "walker.Event",
    "description": "A discrete event of the run (start, regenerate, push, fall, end, ...).",
    "type": "object",
    "properties": {"t": _NUMBER, "kind": {"type": "string"}, "detail": {"type": "string"}},
    "required": ["t", "kind", "detail"],
}

JSON_CHANNELS: tuple[tuple[str, dict[str, Any]], ...] = (
    (TOPIC_STATE, STATE_SCHEMA),
    (TOPIC_FOOTSTEPS, FOOTSTEPS_SCHEMA),
    (TOPIC_EVENTS, EVENT_SCHEMA),
)
"""JSON channels registered when the log opens; ``/walker/joints`` is registered at the
first joint message (its schema names the joints)."""

_SCALAR_TYPES = ("boolean", "string", "number", "integer")


def foxglove_schema_problems(schema: Mapping[str, Any], path: str = "") -> list[str]:
    """What Foxglove's JSON-schema parser would refuse in ``schema`` (empty: accepted).

    A port of the rules of ``parseJsonSchema`` in Foxglove's ``mcap-support``: the
    schema is an object with ``properties``; each field has one ``type`` among
    ``boolean``, ``string``, ``number``, ``integer``, ``object`` (with its own
    ``properties``) and ``array``, whose ``items`` have one scalar or object type (no
    nested arrays, no ``null``, no type lists); ``oneOf`` only as numeric constants;
    strings without ``contentEncoding`` other than ``base64``.
    """
    where = path or "<root>"
    if schema.get("type") != "object":
        return [f'{where}: expected "type": "object", got {schema.get("type")!r}']
    properties = schema.get("properties")
    if not isinstance(properties, Mapping):
        return [f"{where}: an object needs properties"]
    problems: list[str] = []
    for name, field in properties.items():
        key = f"{path}.{name}" if path else str(name)
        if not isinstance(field, Mapping):
            problems.append(f"{key}: not a schema")
            continue
        if "oneOf" in field:
            alternatives = field["oneOf"]
            if not (
                isinstance(alternatives, list)
                and all(isinstance(a, Mapping) and _is_number(a.get("const")) for a in alternatives)
            ):
                problems.append(f"{key}: oneOf alternatives must be numeric constants")
            continue
        kind = field.get("type")
        if kind in _SCALAR_TYPES:
            encoding = field.get("contentEncoding")
            if kind == "string" and encoding not in (None, "base64"):
                problems.append(f"{key}: unsupported contentEncoding {encoding!r}")
        elif kind == "object":
            problems.extend(foxglove_schema_problems(field, key))
        elif kind == "array":
            items = field.get("items")
            item_kind = items.get("type") if isinstance(items, Mapping) else None
            if item_kind == "object":
                assert isinstance(items, Mapping)
                problems.extend(foxglove_schema_problems(items, f"{key}[]"))
            elif item_kind in _SCALAR_TYPES:
                if item_kind == "string" and items.get("contentEncoding") is not None:  # type: ignore[union-attr]
                    problems.append(f"{key}[]: contentEncoding on array items")
            else:
                problems.append(f"{key}: array items of unsupported type {item_kind!r}")
        else:
            problems.append(f"{key}: unsupported type {kind!r} (one type per field)")
    return problems


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def all_json_schemas(joint_names: Iterable[str] = ("joint",)) -> list[dict[str, Any]]:
    """Every JSON schema walker writes (the joints one for ``joint_names``)."""
    return [schema for _, schema in JSON_CHANNELS] + [joints_schema(list(joint_names))]
