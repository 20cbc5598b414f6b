"""The journal ``rows.jsonl``: one row per finished case, read back for ``--resume``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def read_journal(path: Path) -> dict[int, dict[str, Any]]:
    """Rows of a journal by case (a line cut short by a kill is skipped)."""
    rows: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return rows
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and "case" in row:
            rows[int(row["case"])] = row
    return rows
