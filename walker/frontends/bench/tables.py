"""The figures as text tables, each beside its target."""

from __future__ import annotations

from typing import Any

from walker.frontends.bench.settings import ROBOT_TARGETS, TARGETS


def _format(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.0f}"
    return str(value)


def format_table(result: dict[str, Any]) -> str:
    """The figures as a text table, each beside its target."""
    breakdown = result["regeneration_breakdown_ms"]
    rows = [("figure", "value", "target", "")]
    names = [
        "cart_table_3steps_us", "cart_table_scaling_exponent", "regeneration_ms",
        "regeneration_vs_seed", "lip_regeneration_ms", "stairs_regeneration_ms",
        "stairs_vs_flat_regeneration", "closed_loop_rtf",
        "closed_loop_unlogged_rtf", "physics_only_rtf", "overhead_ratio", "env_steps_per_s",
        "humanoid_steps_per_s", "env_vs_humanoid_ratio", "sweep_speedup_ratio", "peak_rss_mb",
        "log_bytes_per_sim_s",
    ]  # fmt: skip
    for name in names:
        target = TARGETS.get(name)
        met = target.met(result[name]) if target is not None else None
        mark = {True: "ok", False: "MISSED", None: ""}[met]
        rows.append((name, _format(result[name]), target.text if target else "", mark))
        if name == "regeneration_ms":
            for part, value in breakdown.items():
                rows.append((f"  {part}", _format(value), "", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    m = result["machine"]
    lines.append(
        f"{m['date_utc']}  {m['processor']}, {m['cpu_count']} CPUs, {m['platform']}, "
        f"Python {m['python']}, MuJoCo {m['mujoco']}  ({result['bench_wall_s']:.0f} s)"
    )
    if result["notes"]:
        lines.append(f"notes: {result['notes']}")
    return "\n".join(lines)


def format_robot_table(result: dict[str, Any]) -> str:
    """:func:`run_robot_bench`'s figures as a text table."""
    rows = [("figure", "value", "target", "")]
    for name in ("mass_kg", "regeneration_ms", "hrp2l_regeneration_ms", "closed_loop_rtf",
                 "hrp2l_closed_loop_rtf", "rtf_vs_hrp2l"):  # fmt: skip
        target = ROBOT_TARGETS.get(name)
        met = target.met(result[name]) if target is not None else None
        mark = {True: "ok", False: "MISSED", None: ""}[met]
        rows.append((name, _format(result[name]), target.text if target else "", mark))
        if name == "regeneration_ms":
            for part, value in result["regeneration_breakdown_ms"].items():
                rows.append((f"  {part}", _format(value), "", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [f"robot: {result['robot']}"]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    m = result["machine"]
    lines.append(
        f"{m['date_utc']}  {m['processor']}, {m['cpu_count']} CPUs, Python {m['python']}, "
        f"MuJoCo {m['mujoco']}  ({result['bench_wall_s']:.0f} s)"
    )
    return "\n".join(lines)
