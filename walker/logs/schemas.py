"""The log's channels and their JSON schemas.

Every message is JSON (message encoding ``json``, schema encoding ``jsonschema``). The
channels, field by field, are documented in ``logs/README.md``:

=====================  ============================  ==================================
topic                  schema                        content
=====================  ============================  ==================================
``/walker/state``      ``walker.State``              CoM, ZMPs, support, contacts, feet
``/walker/footsteps``  ``walker.Footsteps``          the footstep plan and its solve time
``/walker/joints``     ``walker.Joints``             joint positions, references, torques
``/walker/events``     ``walker.Event``              start, regenerate, push, fall, end
``/tf``                ``foxglove.FrameTransforms``  body poses for Foxglove's 3D panel
``/scene``             ``foxglove.SceneUpdate``      robot geometry, footsteps, ZMP, CoM
=====================  ============================  ==================================
"""

from __future__ import annotations

from typing import Any

TOPIC_STATE = "/walker/state"
TOPIC_FOOTSTEPS = "/walker/footsteps"
TOPIC_JOINTS = "/walker/joints"
TOPIC_EVENTS = "/walker/events"
TOPIC_TF = "/tf"
TOPIC_SCENE = "/scene"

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

CHANNELS: tuple[tuple[str, dict[str, Any]], ...] = (
    (TOPIC_STATE, STATE_SCHEMA),
    (TOPIC_FOOTSTEPS, FOOTSTEPS_SCHEMA),
    (TOPIC_JOINTS, JOINTS_SCHEMA),
    (TOPIC_EVENTS, EVENT_SCHEMA),
    (TOPIC_TF, FRAME_TRANSFORMS_SCHEMA),
    (TOPIC_SCENE, SCENE_UPDATE_SCHEMA),
)
