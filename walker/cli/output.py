"""Printing a command's result: one JSON object, or aligned plain-text tables."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from typing import Any


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, allow_nan=False)
    sys.stdout.write("\n")
    sys.stdout.flush()


def format_value(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"
    return str(value)


def table(rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    return "\n".join(line.rstrip() for line in lines)


def expectation_rows(expectations: Sequence[dict[str, Any]]) -> list[tuple[str, ...]]:
    """The header and one row per checked expectation: name, value, limit, pass/FAIL."""
    rows: list[tuple[str, ...]] = [("metric", "value", "limit", "result")]
    for e in expectations:
        name = e["name"]
        bound = "<=" if name.endswith("_max") else ">=" if name.endswith("_min") else "=="
        limit = f"{bound} {format_value(e['limit'])}"
        rows.append((name, format_value(e["value"]), limit, "pass" if e["passed"] else "FAIL"))
    return rows
