"""The sweep's summary: push tolerance, falls per run-hour, ``summary.json`` and its
text."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from walker.frontends.sweep.cases import survived
from walker.frontends.sweep.figure import plot_summary
from walker.frontends.sweep.file import Sweep
from walker.frontends.sweep.keys import IMPULSE, axis_label
from walker.frontends.sweep.parquet import write_parquet


def push_tolerance(rows: Iterable[dict[str, Any]], sweep: Sweep) -> list[dict[str, Any]]:
    """For each impulse axis, per group of the other axes: the largest impulse up to
    which every impulse on the grid was survived (survival is not monotone near the
    limit, so this is the conservative figure)."""
    by_case = {r["case"]: r for r in rows}
    out = []
    for key, _ in sweep.axes:
        if not key.endswith(f".{IMPULSE}"):
            continue
        others = [k for k, _ in sweep.axes if k != key]
        groups: dict[tuple, list[tuple[float, dict | None]]] = {}
        for index, params in sweep.points():
            group = tuple(params[k] for k in others)
            groups.setdefault(group, []).append((params[key], by_case.get(index)))
        for group, entries in groups.items():
            entries.sort(key=lambda e: e[0])
            up_to = None
            first_fall = None
            for impulse, row in entries:
                if row is None or not survived(row):
                    first_fall = impulse if row is not None else None
                    break
                up_to = impulse
            out.append({
                "axis": key,
                **dict(zip(others, group, strict=True)),
                "survived_up_to_ns": up_to,
                "first_failure_ns": first_fall,
                "complete": all(row is not None for _, row in entries),
                "run": sum(row is not None for _, row in entries),
                "of": len(entries),
            })  # fmt: skip
    return out


_WORST_KEYS = (
    "case",
    "seed",
    "fell",
    "end_reason",
    "zmp_error_rms_mm",
    "zmp_error_max_mm",
    "error",
)


def random_summary(rows: Sequence[dict[str, Any]], worst: int = 5) -> dict[str, Any]:
    """Falls per run-hour of simulated time, and the worst cases with their seeds."""
    ran = [r for r in rows if not r.get("error")]
    hours = sum(r.get("sim_time_s") or 0.0 for r in ran) / 3600.0
    falls = sum(1 for r in ran if r.get("fell"))

    def badness(r: dict[str, Any]) -> tuple:
        rms = r.get("zmp_error_rms_mm")
        return (bool(r.get("error")), bool(r.get("fell")), -math.inf if rms is None else rms)

    ranked = sorted(rows, key=badness, reverse=True)[:worst]
    return {
        "runs": len(rows),
        "run_hours": hours,
        "falls": falls,
        "falls_per_run_hour": falls / hours if hours > 0 else None,
        "worst": [{k: r.get(k) for k in _WORST_KEYS} for r in ranked],
    }


def summarize(
    rows: list[dict[str, Any]], sweep: Sweep, out: Path, wall: float, workers: int, backend: str
) -> dict[str, Any]:
    """Write ``rows.parquet``, ``summary.json`` and ``summary.png``; return the summary."""
    rows = sorted(rows, key=lambda r: r["case"])
    write_parquet(rows, sweep, out / "rows.parquet")
    summary: dict[str, Any] = {
        "sweep": sweep.name,
        "file": sweep.path,
        "seed": sweep.seed,
        "cases": len(sweep.cases),
        "finished": len(rows),
        "passed": sum(1 for r in rows if r.get("passed")),
        "failed": sum(1 for r in rows if not r.get("passed")),
        "errors": sum(1 for r in rows if r.get("error")),
        "falls": sum(1 for r in rows if r.get("fell")),
        "wall_s": wall,
        "workers": workers,
        "backend": backend,
        "rows": str(out / "rows.parquet"),
    }
    tolerance = push_tolerance(rows, sweep)
    if tolerance:
        summary["push_tolerance"] = tolerance
    if sweep.random is not None:
        summary["random_joystick"] = random_summary(rows)
    if rows:
        summary["figure"] = str(plot_summary(rows, sweep, out / "summary.png"))
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    return summary


def summary_text(s: dict[str, Any]) -> str:
    lines = [
        f"{s['sweep']}: {s['finished']} of {s['cases']} cases, {s['passed']} passed, "
        f"{s['failed']} failed ({s['falls']} falls, {s['errors']} errors) in "
        f"{s['wall_s']:.1f} s on {s['workers']} {s['backend']} workers",
    ]
    for t in s.get("push_tolerance", ()):
        skip = ("axis", "survived_up_to_ns", "first_failure_ns", "complete", "run", "of")
        group = ", ".join(f"{k}={axis_label(k, v)}" for k, v in t.items() if k not in skip)
        up_to = t["survived_up_to_ns"]
        if not t.get("run", 1):
            lines.append(f"  {group or 'all'}: not run")
            continue
        survived = "no push" if up_to is None else f"every push up to {up_to:g} N s"
        partial = "" if t["complete"] else f" ({t['run']} of {t['of']} impulses run)"
        lines.append(f"  {group or 'all'}: survived {survived}{partial}")
    r = s.get("random_joystick")
    if r:
        per_hour = r["falls_per_run_hour"]
        worst = ", ".join(f"case {w['case']} seed {w['seed']}" for w in r["worst"])
        rate = "n/a" if per_hour is None else f"{per_hour:.2f}"
        lines.append(f"  {r['falls']} falls in {r['run_hours']:.2f} run-hours ({rate} per "
                     f"run-hour); worst: {worst}")  # fmt: skip
    lines.append(f"rows: {s['rows']}")
    if "figure" in s:
        lines.append(f"figure: {s['figure']}")
    return "\n".join(lines)
