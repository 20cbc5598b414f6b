"""A sweep's dotted keys (``walk.dt_s``, ``push[0].impulse_ns``): checked against what a
scenario has, and applied to a scenario's TOML data."""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from walker.errors import FieldError, ScenarioError

IMPULSE = "impulse_ns"
DIRECTION = "direction_deg"
DOTTED_KEY = re.compile(r"^(?P<top>[a-z_]+)(?:\[(?P<index>\d+)\])?(?:\.(?P<leaf>[a-z_]+))?$")
FEATURE_KEY = re.compile(r"^terrain\.feature\[(?P<index>\d+)\]\.(?P<leaf>[a-z_]+)$")
"""A terrain feature's key, ``terrain.feature[0].angle_deg``: a sweep over the ground."""
_TABLES = ("walk", "stabilizer", "expect")
_ARRAYS = ("command", "push")
_SCALARS = ("name", "description", "duration_s", "seed")


def sweep_error(path: str, key: str | None, message: str) -> ScenarioError:
    return ScenarioError(path, key, message)


def check_key(path: str, where: str, key: object, base: dict[str, Any]) -> str:
    """Raise unless ``key`` is a dotted key that a scenario (or a push) has."""
    from walker import scenario as sc

    if isinstance(key, str) and (f := FEATURE_KEY.match(key)) is not None:
        return _check_feature_key(path, where, key, int(f["index"]), f["leaf"], base)
    if not isinstance(key, str) or (m := DOTTED_KEY.match(key)) is None:
        raise sweep_error(
            path, where, f"bad key {key!r}; expected e.g. walk.single_support_s or push[0].t_s"
        )
    top, index, leaf = m["top"], m["index"], m["leaf"]
    table_keys = sc.TABLE_KEYS
    allowed: tuple[str, ...] = {
        "walk": table_keys["walk"],
        "stabilizer": table_keys["stabilizer"],
        "expect": table_keys["expect"],
        "command": table_keys["command"],
        "push": (*table_keys["push"], IMPULSE, DIRECTION),
    }.get(top, ())
    if top in _SCALARS and index is None and leaf is None:
        return key
    if top in _TABLES and index is None and leaf in allowed:
        return key
    if top in _ARRAYS and index is not None and leaf in allowed:
        entries = base.get(top, [])
        if int(index) >= len(entries):
            raise sweep_error(path, where, f"{key}: the base has {len(entries)} [[{top}]] entries")
        return key
    keys = ", ".join(allowed) if allowed else "name, duration_s, seed, walk.*, stabilizer.*, "
    keys += "" if allowed else "expect.*, command[i].*, push[i].*"
    raise sweep_error(path, where, f"unknown key {key!r}; allowed: {keys}")


def _check_feature_key(
    path: str, where: str, key: str, index: int, leaf: str, base: dict[str, Any]
) -> str:
    """Raise unless the base has ``[[terrain.feature]]`` ``index`` and its kind ``leaf``."""
    from walker import scenario as sc
    from walker.terrain import FEATURES

    features = base.get("terrain", {}).get("feature", [])
    if not isinstance(features, list) or index >= len(features):
        count = len(features) if isinstance(features, list) else 0
        raise sweep_error(path, where, f"{key}: the base has {count} [[terrain.feature]] entries")
    kind = features[index].get("kind") if isinstance(features[index], dict) else None
    if kind not in FEATURES:
        raise sweep_error(path, where, f"{key}: the base's feature has no valid kind")
    allowed = ("kind", *sc.feature_keys(FEATURES[kind]))
    if leaf not in allowed:
        raise sweep_error(
            path, where, f"unknown key {key!r}; a {kind!r} feature has: {', '.join(allowed)}"
        )
    return key


def apply_overrides(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """A copy of a scenario's TOML data with dotted-key overrides applied.

    ``push[i].impulse_ns`` and ``push[i].direction_deg`` are derived: the push's force
    becomes ``impulse / duration_s`` along its direction (degrees from +x in the
    horizontal plane; its vertical part is then zero). An impulse alone keeps the
    base force's direction, a direction alone keeps its magnitude.
    """
    data = json.loads(json.dumps(base))  # a deep copy of plain TOML values
    derived: dict[int, dict[str, float]] = {}
    for key, value in overrides.items():
        if (f := FEATURE_KEY.match(key)) is not None:
            data["terrain"]["feature"][int(f["index"])][f["leaf"]] = value
            continue
        m = DOTTED_KEY.match(key)
        assert m is not None
        top, index, leaf = m["top"], m["index"], m["leaf"]
        if top == "push" and leaf in (IMPULSE, DIRECTION):
            derived.setdefault(int(index), {})[leaf] = value
        elif index is not None:
            data[top][int(index)][leaf] = value
        elif leaf is not None:
            data.setdefault(top, {})[leaf] = value
        else:
            data[top] = value
    for i, d in derived.items():
        for leaf, value in d.items():
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise FieldError(f"push[{i}].{leaf}", f"must be a number, got {value!r}")
            if not math.isfinite(value):
                raise FieldError(f"push[{i}].{leaf}", f"must be finite, got {value!r}")
        push = data["push"][i]
        force = np.array(push.get("force_n", [0.0, 0.0, 0.0]), dtype=float)
        duration = float(push["duration_s"])
        if DIRECTION in d:
            angle = math.radians(float(d[DIRECTION]))
            norm = float(np.linalg.norm(force[:2])) if IMPULSE not in d else 1.0
            force = np.array([math.cos(angle) * norm, math.sin(angle) * norm, 0.0])
        if IMPULSE in d:
            n = float(np.linalg.norm(force))
            if n == 0.0:
                raise FieldError(f"push[{i}].{IMPULSE}", "the base push has no force direction")
            force = force / n * float(d[IMPULSE]) / duration
        push["force_n"] = [round(float(f), 9) + 0.0 for f in force]
    return data


def flatten_table(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"walk": {"max_steps": 4}}`` (TOML's reading of ``walk.max_steps = 4``) flat."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            out.update(flatten_table(value, full))
        else:
            out[full] = value
    return out


DIRECTIONS = {0.0: "forward", 90.0: "left", 180.0: "backward", 270.0: "right"}
"""A push's direction (deg from +x, in the horizontal plane) by name."""


def axis_label(key: str, value: Any) -> str:
    """An axis value as the summary prints it: a push direction by name as well."""
    if key.endswith(".direction_deg") and isinstance(value, int | float):
        name = DIRECTIONS.get(float(value) % 360.0)
        return f"{value:g} ({name})" if name else f"{value:g}"
    return str(value)
