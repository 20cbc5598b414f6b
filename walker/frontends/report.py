"""``walker report``: the metrics, the verdict and a figure of a run, from its log alone.

The verdict is the one ``walker run`` gave: the scenario's TOML is in the log's
metadata, so its ``[expect]`` limits are parsed again (:func:`walker.scenario.parse_scenario`)
and checked against the metrics recomputed from the logged states; a run passes when
every limit holds and it ran to completion. A log whose metadata holds no scenario
(a gym env episode) has no verdict.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from walker.errors import WalkerError
from walker.logs.reader import WalkerLog
from walker.metrics import StateSeries, compute_metrics, log_support_polygon, state_array
from walker.planning.geometry import sole_corners

_POLYGON_PERIOD_S = 0.5
_DPI = 120
_TOUCHDOWN_TOLERANCE_S = 1e-6
"""A plan stamped within this of a touchdown counts as made at the touchdown."""

# One colour per quantity, the same in every panel.
COLORS = {
    "zmp_measured": "#d62728",  # red
    "zmp_ft": "#9467bd",  # purple
    "zmp_planned": "#1f77b4",  # blue
    "zmp_reference": "#000000",  # black, dashed
    "com": "#2ca02c",  # green
    "com_planned": "#8c564b",  # brown, dotted
    "left": "#17becf",  # cyan
    "right": "#ff7f0e",  # orange
    "error_x": "#2f4f4f",  # dark slate
    "error_y": "#e377c2",  # pink
    "push": "#bcbd22",  # olive
    "fall": "#e41a1c",
    "end": "#444444",
}


@dataclass(frozen=True)
class ScenarioCheck:
    """The scenario found in a log's metadata, and its expectations checked again.

    Attributes:
        name: The scenario's name (or, without a scenario, the ``start`` event's detail
            or the file's stem).
        expectations: ``{"name", "value", "limit", "passed"}`` per ``[expect]`` key.
        passed: All hold and the run completed; ``None`` when the log holds no
            scenario (nothing to check).
    """

    name: str
    expectations: tuple[dict[str, Any], ...]
    passed: bool | None


def check_scenario(log: WalkerLog, metrics: Mapping[str, Any]) -> ScenarioCheck:
    """Parse the scenario in ``log.metadata`` and check its expectations on ``metrics``.

    Args:
        log: The log (its ``scenario`` metadata and events).
        metrics: The recomputed metrics, with ``fell`` and ``end_reason``; ``None``
            values are NaN.
    """
    from walker.scenario import parse_scenario

    starts = [e for e in log.events if e.get("kind") == "start"]
    fallback = str(starts[0].get("detail", "")) if starts else ""
    text = log.metadata.get("scenario", "")
    try:
        scenario = parse_scenario(text, log.metadata.get("scenario_path", str(log.path)))
    except WalkerError:
        return ScenarioCheck(fallback if fallback else log.path.stem, (), None)
    values = {k: (math.nan if v is None else v) for k, v in metrics.items()}
    checked: list[dict[str, Any]] = []
    for expectation in scenario.expect:
        value, ok = expectation.check(values)
        shown: float | bool | None = value
        if isinstance(value, float) and math.isnan(value):
            shown = None  # JSON has no NaN
        checked.append(
            {"name": expectation.key, "value": shown, "limit": expectation.limit, "passed": ok}
        )
    # A run passes when it completes; a drive, when its viewer was closed ("closed"):
    # both end as they were meant to. A fall, a divergence or a signal does not.
    ended = metrics.get("end_reason") in ("completed", "closed")
    passed = all(e["passed"] for e in checked) and ended
    return ScenarioCheck(scenario.name, tuple(checked), passed)


def report_metrics(log: WalkerLog) -> dict[str, Any]:
    """The run metrics recomputed from a log, and the scenario's verdict.

    Args:
        log: A log from :func:`walker.logs.reader.read_log`.

    Returns:
        :meth:`walker.metrics.RunMetrics.as_dict` (NaN as ``None``) plus ``fell`` (an
        event of kind ``"fall"`` exists), ``end_reason`` (detail of the last ``"end"``
        event, or ``None``), ``scenario`` (its name), ``passed`` (``None`` without a
        scenario), ``expectations`` (see :class:`ScenarioCheck`), ``log`` (the path) and
        ``robot`` (the robot's name, from the metadata).

    Raises:
        LogError: The metadata lacks a valid ``sole_size_m``.
    """
    result: dict[str, Any] = compute_metrics(
        StateSeries.from_log(log.states), log.sole_size_m
    ).as_dict()
    ends = [e for e in log.events if e.get("kind") == "end"]
    result["fell"] = any(e.get("kind") == "fall" for e in log.events)
    result["end_reason"] = str(ends[-1].get("detail", "")) if ends else None
    check = check_scenario(log, result)
    result["scenario"] = check.name
    result["passed"] = check.passed
    result["expectations"] = list(check.expectations)
    result["log"] = str(log.path)
    # Logs written before robots had names are the HRP-2L's.
    result["robot"] = log.metadata.get("robot", "hrp2l")
    return result


def executed_footsteps(log: WalkerLog) -> list[dict[str, Any]]:
    """The steps that actually landed, in order of touchdown.

    A step of a plan landed when its touchdown is no later than the last logged state
    and the plan was still the one in force then: the next plan was made at or after
    the touchdown. A plan made at the very touchdown (the planner regenerates there)
    no longer lists the step that just landed, so "at" counts as "after". A step listed
    by several plans in force at its touchdown is drawn once, as the latest of them had
    it.
    """
    if not log.states:
        return []
    t_last = float(log.states[-1]["t"])
    tol = _TOUCHDOWN_TOLERANCE_S
    plans = sorted(log.footsteps, key=lambda p: float(p["t"]))
    landed: dict[tuple[str, float], dict[str, Any]] = {}
    for i, plan in enumerate(plans):
        t_next = float(plans[i + 1]["t"]) if i + 1 < len(plans) else math.inf
        for step in plan["steps"]:
            t_touchdown = float(step["t_touchdown"])
            if t_touchdown <= t_last + tol and t_touchdown <= t_next + tol:
                landed[(str(step["side"]), round(t_touchdown, 3))] = step
    return sorted(landed.values(), key=lambda s: float(s["t_touchdown"]))


_PUSH_DURATION = re.compile(r"for ([-+0-9.eE]+) s\s*$")


def push_spans(log: WalkerLog) -> list[tuple[float, float]]:
    """``(start, end)`` of each logged push, s (from the ``push`` events' detail)."""
    spans = []
    for event in log.events:
        if event.get("kind") != "push":
            continue
        match = _PUSH_DURATION.search(str(event.get("detail", "")))
        duration = float(match.group(1)) if match else 0.0
        spans.append((float(event["t"]), float(event["t"]) + duration))
    return spans


def _rms(values: np.ndarray) -> float:
    values = values[~np.isnan(values)]
    return float(np.sqrt(np.mean(values**2))) if values.size else math.nan


def _mm(value: Any) -> str:
    return (
        "n/a"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else (f"{value:.1f} mm")
    )


def _verdict(passed: bool | None) -> str:
    return {True: "PASSED", False: "FAILED", None: "no expectations"}[passed]


def _plot_path(png_path: str | os.PathLike[str]) -> Path:
    """The file the figure goes to: ``png_path``, with ``.png`` added when it has no
    suffix (matplotlib would add it itself, and the path printed would be wrong)."""
    path = Path(png_path)
    return path if path.suffix else path.with_name(path.name + ".png")


def logged_terrain(log: WalkerLog) -> Any:
    """The :class:`~walker.terrain.Terrain` of the logged scenario, or ``None`` on the
    flat floor (or when the scenario cannot be read back)."""
    from walker.scenario import parse_scenario

    text = log.metadata.get("scenario")
    if not text:
        return None
    try:
        terrain = parse_scenario(text, log.metadata.get("scenario_path", str(log.path))).terrain
    except WalkerError:
        return None
    return None if terrain.flat else terrain


def _plot_heights(ax: Any, t: np.ndarray, states: list[dict[str, Any]], terrain: Any) -> None:
    """The heights a terrain walk is read by: the ground under the CoM's path, the CoM,
    and each sole."""
    com = np.array([s["com"] for s in states], dtype=float)
    ground = np.asarray(terrain.height_m(com[:, 0], com[:, 1]), dtype=float)
    ax.fill_between(t, ground.min() - 0.05, ground, step="post", color="0.85", lw=0,
                    label="ground under the CoM")  # fmt: skip
    ax.plot(t, com[:, 2], color=COLORS["com"], lw=1.5, label="CoM measured")
    for side in ("left", "right"):
        z = np.array([s["feet"][side]["pos"][2] for s in states], dtype=float)
        ax.plot(t, z, color=COLORS[side], lw=1.0, label=f"{side} sole")
    ax.set_ylabel("z in world (m)")
    ax.set_title("heights: ground, CoM and soles", fontsize=10, loc="left")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=4, loc="upper left")


def plot_report(log: WalkerLog, png_path: str | os.PathLike[str]) -> Path:
    """Draw a run into a figure, the first thing a walking engineer reads.

    The title gives the scenario, PASSED / FAILED, the end reason and the ZMP error.
    Left, on one time axis: x(t) and y(t) of the measured, F/T, planned and reference
    ZMP and of the measured and planned CoM; the ZMP error (measured - planned) in x and
    y with its RMS; and the measured contacts against the planned support. Every time
    panel marks the pushes (spans), the touchdowns (dotted), the fall and the end.
    Right: the ground plane with every footstep that landed (none that was replanned
    away or not yet reached), the initial stance, support polygons every 0.5 s and the
    ZMP and CoM paths, fitted to the walk.

    Args:
        log: A log from :func:`walker.logs.reader.read_log`.
        png_path: Where to write the figure (``.png`` is added when it has no suffix).

    Returns:
        The path written.

    Raises:
        LogError: The metadata lacks a valid ``sole_size_m``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    path = _plot_path(png_path)
    sole_size_m = log.sole_size_m
    metrics = report_metrics(log)
    states = log.states
    t = np.array([float(s["t"]) for s in states])
    zmp_measured = state_array(states, "zmp_measured", 2)
    zmp_planned = state_array(states, "zmp_planned", 2)
    series: dict[str, tuple[np.ndarray, dict[str, Any]]] = {
        "ZMP measured": (zmp_measured, dict(color=COLORS["zmp_measured"], lw=1.2)),
        "ZMP F/T": (
            state_array(states, "zmp_ft", 2),
            dict(color=COLORS["zmp_ft"], lw=0.8, alpha=0.8),
        ),
        "ZMP planned": (zmp_planned, dict(color=COLORS["zmp_planned"], lw=1.2)),
        "ZMP reference": (
            state_array(states, "zmp_reference", 2),
            dict(color=COLORS["zmp_reference"], lw=0.8, ls="--"),
        ),
        "CoM measured": (state_array(states, "com", 2), dict(color=COLORS["com"], lw=1.5)),
        "CoM planned": (
            state_array(states, "com_planned", 2),
            dict(color=COLORS["com_planned"], lw=1.0, ls=":"),
        ),
    }
    steps = executed_footsteps(log)
    pushes = push_spans(log)
    falls = [float(e["t"]) for e in log.events if e.get("kind") == "fall"]
    ends = [e for e in log.events if e.get("kind") == "end"]

    terrain = logged_terrain(log)
    ratios = (1.0, 1.0, 0.8, 0.55) if terrain is None else (1.0, 1.0, 0.8, 0.8, 0.55)
    fig = plt.figure(figsize=(16, 11 if terrain is None else 13), layout="constrained")
    grid = fig.add_gridspec(len(ratios), 2, width_ratios=(1.25, 1.0), height_ratios=ratios)
    ax_x = fig.add_subplot(grid[0, 0])
    ax_y = fig.add_subplot(grid[1, 0], sharex=ax_x)
    ax_err = fig.add_subplot(grid[2, 0], sharex=ax_x)
    ax_height = None if terrain is None else fig.add_subplot(grid[3, 0], sharex=ax_x)
    ax_contact = fig.add_subplot(grid[len(ratios) - 1, 0], sharex=ax_x)
    ax_ground = fig.add_subplot(grid[: len(ratios) - 1, 1])
    ax_text = fig.add_subplot(grid[len(ratios) - 1, 1])
    time_axes = tuple(a for a in (ax_x, ax_y, ax_err, ax_height, ax_contact) if a is not None)
    if ax_height is not None and terrain is not None:
        _plot_heights(ax_height, t, states, terrain)

    truncated = " (log truncated)" if log.truncated else ""
    end_reason = metrics["end_reason"] or "no end event"
    fig.suptitle(
        f"{metrics['scenario']}: {_verdict(metrics['passed'])}  —  end: {end_reason}"
        f"{truncated}, {t[-1]:.2f} s simulated  —  ZMP error RMS "
        f"{_mm(metrics['zmp_error_rms_mm'])}, max {_mm(metrics['zmp_error_max_mm'])}"
        f"\n{log.path.name}",
        fontsize=13,
        color="#b00000" if metrics["passed"] is False else "black",
    )

    for axis, ax in enumerate((ax_x, ax_y)):
        for label, (xy, style) in series.items():
            ax.plot(t, xy[:, axis], label=label, **style)
        ax.set_ylabel(f"{'xy'[axis]} in world (m)")
        ax.set_title(f"ZMP and CoM, {'xy'[axis]}", fontsize=10, loc="left")
        ax.grid(True, alpha=0.3)

    error_mm = 1e3 * (zmp_measured - zmp_planned)
    for axis, color in ((0, COLORS["error_x"]), (1, COLORS["error_y"])):
        rms = _rms(error_mm[:, axis])
        ax_err.plot(
            t, error_mm[:, axis], color=color, lw=1.0,
            label=f"{'xy'[axis]} (RMS {rms:.1f} mm)",
        )  # fmt: skip
    ax_err.axhline(0.0, color="0.5", lw=0.6)
    ax_err.set_ylabel("measured - planned (mm)")
    ax_err.set_title(
        f"ZMP error; |e| RMS {_mm(metrics['zmp_error_rms_mm'])}", fontsize=10, loc="left"
    )
    ax_err.grid(True, alpha=0.3)

    # Contact phases: measured contact above the planned support, per foot.
    support = [s.get("support") for s in states]
    rows = (
        ("left measured", 3.0, [bool(s.get("contact", {}).get("left")) for s in states], "left"),
        ("left planned", 2.0, [p in ("left", "double") for p in support], "left"),
        ("right measured", 1.0, [bool(s.get("contact", {}).get("right")) for s in states], "right"),
        ("right planned", 0.0, [p in ("right", "double") for p in support], "right"),
    )
    for label, base, flags, side in rows:
        ax_contact.fill_between(
            t, base + 0.1, base + 0.9, where=np.array(flags, dtype=bool), step="post",
            color=COLORS[side], alpha=1.0 if "measured" in label else 0.45, lw=0,
        )  # fmt: skip
    ax_contact.set_yticks([0.5, 1.5, 2.5, 3.5], [r[0] for r in rows][::-1])
    ax_contact.set_ylim(0.0, 4.0)
    ax_contact.set_xlabel("simulation time (s)")
    ax_contact.set_title("contact (measured) and support (planned)", fontsize=10, loc="left")
    ax_contact.grid(True, axis="x", alpha=0.3)

    # Events on every time axis: pushes, touchdowns, the fall and the end.
    for ax in time_axes:
        for n, (start, stop) in enumerate(pushes):
            ax.axvspan(
                start, max(stop, start + 1e-3), color=COLORS["push"], alpha=0.3, lw=0,
                label="push" if n == 0 else None,
            )  # fmt: skip
        for n, step in enumerate(steps):
            ax.axvline(
                float(step["t_touchdown"]), color=COLORS[str(step["side"])], lw=0.7, ls=":",
                label="touchdown" if n == 0 else None,
            )  # fmt: skip
        for n, t_fall in enumerate(falls):
            ax.axvline(t_fall, color=COLORS["fall"], lw=2.0, label="fall" if n == 0 else None)
        if ends:
            ax.axvline(float(ends[-1]["t"]), color=COLORS["end"], lw=1.2, ls="--", label="end")
    if ends:
        ax_x.annotate(
            f"end: {end_reason}", xy=(float(ends[-1]["t"]), 1.0),
            xycoords=("data", "axes fraction"), xytext=(-4, -4), textcoords="offset points",
            ha="right", va="top", fontsize=9, color=COLORS["end"],
            bbox=dict(boxstyle="round", fc="white", ec=COLORS["end"], alpha=0.85),
        )  # fmt: skip
    for ax in (ax_x, ax_err):
        ax.legend(loc="upper left", fontsize=8, ncols=3 if ax is ax_x else 2, framealpha=0.85)
    if len(t):
        t_end = max(float(t[-1]), float(ends[-1]["t"]) if ends else float(t[-1]))
        span = max(t_end - float(t[0]), 1e-3)
        ax_x.set_xlim(float(t[0]) - 0.01 * span, t_end + 0.01 * span)
    for ax in (ax_x, ax_y, ax_err):
        ax.tick_params(labelbottom=False)

    _draw_ground(ax_ground, log, steps, series, sole_size_m, Polygon)
    _draw_expectations(ax_text, metrics)
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def _draw_ground(
    ax: Any,
    log: WalkerLog,
    steps: Sequence[Mapping[str, Any]],
    series: Mapping[str, tuple[np.ndarray, dict[str, Any]]],
    sole_size_m: tuple[float, float],
    polygon_patch: Any,
) -> None:
    """The ground plane: landed footsteps, initial stance, support polygons, paths."""
    states = log.states
    points: list[np.ndarray] = []
    for n, step in enumerate(steps):
        side = str(step["side"])
        corners = sole_corners((step["x"], step["y"]), step["yaw"], sole_size_m)
        points.append(corners)
        ax.add_patch(
            polygon_patch(
                corners, closed=True, fc=COLORS[side], ec=COLORS[side], alpha=0.25, lw=1.2,
            )
        )  # fmt: skip
        ax.add_patch(polygon_patch(corners, closed=True, fill=False, ec=COLORS[side], lw=1.2))
        ax.annotate(
            str(n + 1), (float(step["x"]), float(step["y"])), ha="center", va="center",
            fontsize=7, color="0.15",
        )  # fmt: skip
    first_feet = states[0].get("feet") if states else None
    if first_feet:
        for side in ("left", "right"):
            foot = first_feet.get(side)
            if foot:
                corners = sole_corners(foot["pos"], foot["yaw"], sole_size_m)
                points.append(corners)
                ax.add_patch(
                    polygon_patch(
                        corners, closed=True, fill=False, ec="0.35", lw=1.0, ls="--",
                        label="initial stance" if side == "left" else None,
                    )
                )  # fmt: skip
    t = np.array([float(s["t"]) for s in states])
    if len(t):
        sample_index = np.flatnonzero(np.diff(np.floor(t / _POLYGON_PERIOD_S), prepend=-1.0))
        drawn = False
        for i in sample_index:
            feet, contact = states[i].get("feet"), states[i].get("contact")
            if not feet or not contact:
                continue
            polygon = log_support_polygon(feet, contact, sole_size_m)
            if len(polygon) >= 3:
                ax.add_patch(
                    polygon_patch(
                        polygon, closed=True, fc="0.6", ec="0.4", alpha=0.15, lw=0.6,
                        label=None if drawn else "support polygon (every 0.5 s)",
                    )
                )  # fmt: skip
                drawn = True
    ax.plot([], [], color=COLORS["left"], lw=6, alpha=0.5, label="left steps landed")
    ax.plot([], [], color=COLORS["right"], lw=6, alpha=0.5, label="right steps landed")
    for label in ("ZMP planned", "ZMP measured", "CoM measured"):
        xy, style = series[label]
        ax.plot(xy[:, 0], xy[:, 1], label=label, **style)
        points.append(xy[~np.isnan(xy).any(axis=1)])
    ax.set_aspect("equal", adjustable="datalim")
    every = np.concatenate([p.reshape(-1, 2) for p in points if len(p)]) if points else None
    if every is not None and len(every):
        low, high = every.min(axis=0), every.max(axis=0)
        margin = 0.08 + 0.05 * float(np.max(high - low))
        # Fit the view to the walk: the data limits are the footsteps and paths plus
        # a margin; the equal aspect then widens one of them to fill the panel.
        ax.dataLim.set_points(np.array([low - margin, high + margin]))
        ax.margins(0.0)
        ax.autoscale_view()
    ax.set_xlabel("x in world (m)")
    ax.set_ylabel("y in world (m)")
    ax.set_title(f"ground plane: {len(steps)} steps landed", fontsize=10, loc="left")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)


def _draw_expectations(ax: Any, metrics: Mapping[str, Any]) -> None:
    """The scenario's expectations, checked again, as a small table."""
    ax.axis("off")
    rows = []
    for e in metrics["expectations"]:
        name = str(e["name"])
        bound = "<=" if name.endswith("_max") else ">=" if name.endswith("_min") else "=="
        value = e["value"]
        shown = "n/a" if value is None else (f"{value:.4g}" if not isinstance(value, bool) else
                                             str(value).lower())  # fmt: skip
        limit = e["limit"]
        limit_text = str(limit).lower() if isinstance(limit, bool) else f"{limit:g}"
        rows.append([name, shown, f"{bound} {limit_text}", "pass" if e["passed"] else "FAIL"])
    rows.append(["end", str(metrics["end_reason"]), "== completed",
                 "pass" if metrics["end_reason"] == "completed" else "FAIL"])  # fmt: skip
    title = f"expectations, checked again from the log: {_verdict(metrics['passed'])}"
    if metrics["passed"] is None:
        rows = [["(no scenario in the log's metadata)", "", "", ""]]
    table = ax.table(
        cellText=rows, colLabels=["expectation", "value", "limit", "result"],
        loc="upper center", cellLoc="left", colLoc="left",
        colWidths=[0.46, 0.2, 0.2, 0.14],
    )  # fmt: skip
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    for (row, col), cell in table.get_celld().items():
        cell.set_edgecolor("0.8")
        if row > 0 and col == 3 and cell.get_text().get_text() == "FAIL":
            cell.get_text().set_color("#b00000")
            cell.get_text().set_fontweight("bold")
    ax.set_title(title, fontsize=10, loc="left")


def finish_ground_plane(fig: Any, ax_ground: Any, png_path: str | os.PathLike[str]) -> Path:
    """Label the ground-plane panel (equal axes, world frame), save the figure, close it.

    Used by the plan figure (:mod:`walker.frontends.plan_plot`).
    """
    import matplotlib.pyplot as plt

    ax_ground.set_aspect("equal", adjustable="datalim")
    ax_ground.autoscale_view()
    ax_ground.set_xlabel("x in world (m)")
    ax_ground.set_ylabel("y in world (m)")
    ax_ground.set_title("ground plane")
    ax_ground.grid(True, alpha=0.3)
    ax_ground.legend(loc="best", fontsize=8)
    path = Path(png_path)
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path
