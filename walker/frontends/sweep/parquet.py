"""The rows as one typed Parquet table, ``rows.parquet``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from walker.frontends.sweep.cases import METRIC_COLUMNS
from walker.frontends.sweep.file import Sweep


def write_parquet(rows: Sequence[dict[str, Any]], sweep: Sweep, path: Path) -> None:
    """The rows as one typed Parquet table, sorted by case."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, Any] = {}
    ordered = sorted(rows, key=lambda r: r["case"])

    def column(name: str, kind: Any) -> None:
        columns[name] = pa.array([r.get(name) for r in ordered], type=kind)

    column("case", pa.int64())
    column("seed", pa.int64())
    for key in [k for k, _ in sweep.axes] + (["run"] if sweep.random is not None else []):
        values = [r.get(key) for r in ordered]
        try:
            columns[key] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # an axis of mixed types
            columns[key] = pa.array([None if v is None else str(v) for v in values])
    for name, kind in (("passed", pa.bool_()), ("fell", pa.bool_()), ("end_reason", pa.string()),
                       ("stabilizer", pa.bool_()), ("steps", pa.int64())):  # fmt: skip
        column(name, kind)
    for name in METRIC_COLUMNS:
        columns[name] = pa.array(
            [math.nan if r.get(name) is None else float(r[name]) for r in ordered], pa.float64()
        )
    for name in ("stabilizer_kind", "robot", "failed_expectations", "warnings", "log", "error"):
        column(name, pa.string())
    pq.write_table(pa.table(columns), path)
