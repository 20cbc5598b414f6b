"""``walker report``: the metrics and a figure of a run, from its MCAP log alone."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from walker.logs.reader import WalkerLog
from walker.metrics import StateSeries, compute_metrics, state_array
from walker.planning.geometry import sole_corners, support_polygon

_POLYGON_PERIOD_S = 0.5
_DPI = 120


def report_metrics(log: WalkerLog) -> dict[str, Any]:
    """The run metrics recomputed from a log.

    Args:
        log: A log from :func:`walker.logs.mcap_log.read_log`.

    Returns:
        :meth:`walker.metrics.RunMetrics.as_dict` (NaN as ``None``) plus ``fell`` (an
        event of kind ``"fall"`` exists), ``end_reason`` (detail of the last ``"end"``
        event, or ``None``) and ``log`` (the path, as a string).

    Raises:
        LogError: The metadata lacks a valid ``sole_size_m``.
    """
    result: dict[str, Any] = compute_metrics(
        StateSeries.from_log(log.states), log.sole_size_m
    ).as_dict()
    ends = [e for e in log.events if e.get("kind") == "end"]
    result["fell"] = any(e.get("kind") == "fall" for e in log.events)
    result["end_reason"] = str(ends[-1].get("detail", "")) if ends else None
    result["log"] = str(log.path)
    return result


def _executed_footsteps(log: WalkerLog) -> list[dict[str, Any]]:
    """Steps of each plan that touched down before the next plan replaced it, deduplicated."""
    steps: list[dict[str, Any]] = []
    seen: set[tuple[str, float, float]] = set()
    plans = log.footsteps
    for i, plan in enumerate(plans):
        t_next = plans[i + 1]["t"] if i + 1 < len(plans) else math.inf
        for step in plan["steps"]:
            key = (step["side"], round(step["x"], 3), round(step["y"], 3))
            if step["t_touchdown"] < t_next and key not in seen:
                seen.add(key)
                steps.append(step)
    return steps


def plot_report(log: WalkerLog, png_path: str | os.PathLike[str]) -> Path:
    """Draw a run's ZMP, CoM, footsteps and contact phases into a PNG.

    Panels: x(t) and y(t) of the measured, F/T, planned and reference ZMP and of the
    measured and planned CoM; the ground plane with the footsteps, support polygons
    every 0.5 s and the measured ZMP and CoM paths; and the measured contacts against
    the planned support.

    Args:
        log: A log from :func:`walker.logs.mcap_log.read_log`.
        png_path: Where to write the figure.

    Returns:
        The path written.

    Raises:
        LogError: The metadata lacks a valid ``sole_size_m``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    sole_size_m = log.sole_size_m
    states = log.states
    t = np.array([float(s["t"]) for s in states])
    series: dict[str, tuple[np.ndarray, dict[str, Any]]] = {
        "ZMP measured": (state_array(states, "zmp_measured", 2), dict(color="C3", lw=1.2)),
        "ZMP F/T": (state_array(states, "zmp_ft", 2), dict(color="C1", lw=0.8, alpha=0.7)),
        "ZMP planned": (state_array(states, "zmp_planned", 2), dict(color="C0", lw=1.2)),
        "ZMP reference": (
            state_array(states, "zmp_reference", 2),
            dict(color="k", lw=0.8, ls="--"),
        ),
        "CoM measured": (state_array(states, "com", 2), dict(color="C2", lw=1.5)),
        "CoM planned": (state_array(states, "com_planned", 2), dict(color="C4", lw=1.0, ls=":")),
    }

    fig = plt.figure(figsize=(15, 9), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=(1.2, 1.0), height_ratios=(1.0, 1.0, 0.6))
    ax_x = fig.add_subplot(grid[0, 0])
    ax_y = fig.add_subplot(grid[1, 0], sharex=ax_x)
    ax_contact = fig.add_subplot(grid[2, 0], sharex=ax_x)
    ax_ground = fig.add_subplot(grid[:, 1])

    for axis, ax in enumerate((ax_x, ax_y)):
        for label, (xy, style) in series.items():
            ax.plot(t, xy[:, axis], label=label, **style)
        ax.set_ylabel(f"{'xy'[axis]} in world (m)")
        ax.grid(True, alpha=0.3)
    ax_x.set_title(f"{log.path.name}: ZMP and CoM")
    ax_x.legend(loc="best", fontsize=8, ncols=2)

    # Contact phases: measured contact above the planned support, per foot.
    support = [s.get("support") for s in states]
    rows = (
        ("left measured", 3.0, [bool(s.get("contact", {}).get("left")) for s in states], "C0"),
        ("left planned", 2.0, [p in ("left", "double") for p in support], "C9"),
        ("right measured", 1.0, [bool(s.get("contact", {}).get("right")) for s in states], "C1"),
        ("right planned", 0.0, [p in ("right", "double") for p in support], "C8"),
    )
    for label, base, flags, color in rows:
        ax_contact.fill_between(
            t, base + 0.1, base + 0.9, where=np.array(flags, dtype=bool), step="post",
            color=color, label=label,
        )  # fmt: skip
    ax_contact.set_yticks([0.5, 1.5, 2.5, 3.5], [r[0] for r in rows][::-1])
    ax_contact.set_ylim(0.0, 4.0)
    ax_contact.set_xlabel("simulation time (s)")
    ax_contact.set_title("contact (measured) and support (planned)")
    ax_contact.grid(True, axis="x", alpha=0.3)

    # Ground plane.
    for step in _executed_footsteps(log):
        corners = sole_corners((step["x"], step["y"]), step["yaw"], sole_size_m)
        color = "C0" if step["side"] == "left" else "C1"
        ax_ground.add_patch(Polygon(corners, closed=True, fill=False, ec=color, lw=1.0))
    if len(t):
        sample_index = np.flatnonzero(np.diff(np.floor(t / _POLYGON_PERIOD_S), prepend=-1.0))
        for n, i in enumerate(sample_index):
            feet, contact = states[i].get("feet"), states[i].get("contact")
            if not feet or not contact:
                continue
            polygon = support_polygon(
                [
                    (feet[side]["pos"][0], feet[side]["pos"][1], feet[side]["yaw"])
                    for side in ("left", "right")
                    if contact.get(side)
                ],
                sole_size_m,
            )
            if len(polygon) >= 3:
                ax_ground.add_patch(
                    Polygon(
                        polygon, closed=True, fc="0.6", ec="0.3", alpha=0.25, lw=0.8,
                        label="support polygon (every 0.5 s)" if n == 0 else None,
                    )
                )  # fmt: skip
    ax_ground.plot([], [], color="C0", lw=1.0, label="footsteps left")
    ax_ground.plot([], [], color="C1", lw=1.0, label="footsteps right")
    for label in ("ZMP measured", "CoM measured", "ZMP planned"):
        xy, style = series[label]
        ax_ground.plot(xy[:, 0], xy[:, 1], label=label, **style)
    return finish_ground_plane(fig, ax_ground, png_path)


def finish_ground_plane(fig: Any, ax_ground: Any, png_path: str | os.PathLike[str]) -> Path:
    """Label the ground-plane panel (equal axes, world frame), save the figure, close it.

    Shared by the run report and the plan figure.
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
