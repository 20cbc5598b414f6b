"""Scenario data back to TOML text: what ``walker sweep --export-case`` and ``walker
drive --record`` write, and :func:`walker.scenario.parse_scenario` reads.

Python's ``tomllib`` only reads TOML; scenarios need only scalars, tables (a component's
own table nested in one: ``[stabilizer.ankle_zmp]``) and arrays of tables, at the top
(``[[command]]``) or in a table (``[[terrain.feature]]``), which
:func:`dump_scenario` writes. Floats are written with
``repr``, the shortest text that reads back as the same double, so a scenario written
here parses to exactly the values it was written from.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any


def toml_value(value: Any) -> str:
    """One TOML value: a boolean, an integer, a float (round-tripping), a string or a list.

    Raises:
        TypeError: The value is none of these.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else "inf")
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and any(isinstance(v, dict) for v in value)


def table_lines(name: str, table: dict[str, Any], header: str | None = None) -> list[str]:
    """``[name]`` (or ``header``) with its values, then its sub-tables as
    ``[name.sub]`` and its arrays of tables as ``[[name.sub]]`` (``[[terrain.feature]]``)."""
    lines = ["", header or f"[{name}]"]
    lines += [
        f"{k} = {toml_value(v)}"
        for k, v in table.items()
        if not isinstance(v, dict) and not _is_table_array(v)
    ]
    for k, v in table.items():
        if isinstance(v, dict):
            lines += table_lines(f"{name}.{k}", v)
    for k, v in table.items():
        if _is_table_array(v):
            for entry in v:
                lines += table_lines(f"{name}.{k}", entry, header=f"[[{name}.{k}]]")
    return lines


def dump_scenario(data: dict[str, Any], header: Sequence[str] = ()) -> str:
    """A scenario's TOML data back as TOML text (scalars, tables, arrays of tables).

    Args:
        data: The document, as ``tomllib`` reads it.
        header: Comment lines written first (without their ``#``).
    """
    lines = [f"# {h}" for h in header]
    for key, value in data.items():
        if not isinstance(value, dict) and not _is_table_array(value):
            lines.append(f"{key} = {toml_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            lines += table_lines(key, value)
    for key, value in data.items():
        if _is_table_array(value):
            for entry in value:
                lines += table_lines(key, entry, header=f"[[{key}]]")
    return "\n".join(lines) + "\n"
