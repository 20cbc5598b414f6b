"""``walker plan --plot``: the offline pattern drawn like the book's figures.

Three panels from a :class:`~walker.frontends.run.PlanResult`:

* x(t) and y(t): the soles on the floor as bars (the range of the sole along the axis,
  over the time it stands still on the floor), the reference ZMP, the cart-table ZMP
  of the cart CoM (:func:`~walker.planning.cart_table.zmp_of_com`), the multi-body ZMP
  before and after the correction, and the CoM;
* the ground plane: the footprints as rectangles, and the ZMP and CoM paths; over the
  scenario's terrain, the known ground's height as a shaded map and the ground the plan
  is not told of outlined.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from walker.frontends.plan import PlanResult
from walker.frontends.report import finish_ground_plane
from walker.planning.cart_table import zmp_of_com
from walker.planning.geometry import sole_corners
from walker.terrain import Terrain

_DPI = 120
_STILL_TOL_M = 1e-9
_SIDE_COLOR = {"left": "C0", "right": "C1"}
_TERRAIN_GRID_M = 0.01
"""Spacing of the samples of the known ground's height map in the ground-plane panel."""


def _draw_terrain(fig: Any, ax: Any, terrain: Terrain) -> None:
    """The known ground's height as a shaded map (with a colour bar), and the features
    the plan is not told of outlined, dashed."""
    from matplotlib.patches import Rectangle

    surfaces = terrain.surfaces
    if not surfaces:
        return
    known = terrain.known()
    if known.surfaces:
        x0 = min(f.start_x_m for f in known.surfaces) - 0.1
        x1 = max(f.end_x_m for f in known.surfaces) + 0.1
        half = 0.5 * max(f.width_m for f in known.surfaces)
        x = np.arange(x0, x1 + _TERRAIN_GRID_M, _TERRAIN_GRID_M)
        y = np.arange(-half, half + _TERRAIN_GRID_M, _TERRAIN_GRID_M)
        heights = known.height_m(x[None, :], y[:, None])
        image = ax.imshow(
            heights, extent=(x[0], x[-1], y[0], y[-1]), origin="lower", cmap="Greys",
            alpha=0.5, aspect="auto", zorder=0, interpolation="nearest",
        )  # fmt: skip
        fig.colorbar(image, ax=ax, shrink=0.5, label="known ground height (m)")
    for n, f in enumerate(s for s in surfaces if not s.known):
        ax.add_patch(
            Rectangle(
                (f.start_x_m, -0.5 * f.width_m), f.end_x_m - f.start_x_m, f.width_m,
                fill=False, ec="0.3", ls="--", lw=1.0,
                label="ground the plan is not told of" if n == 0 else None,
            )
        )  # fmt: skip


def stance_intervals(foot: np.ndarray, t: np.ndarray) -> list[tuple[float, float, np.ndarray]]:
    """Intervals in which a sole stands still on the floor.

    Args:
        foot: Sole pose per sample, x, y, z, yaw; shape (N, 4).
        t: Sample times, shape (N,).

    Returns:
        ``(t_start, t_end, pose)`` per interval, with the pose (4,) held in it.
    """
    on_floor = np.abs(foot[:, 2]) <= _STILL_TOL_M
    moved = np.r_[True, np.any(np.abs(np.diff(foot, axis=0)) > _STILL_TOL_M, axis=1)]
    intervals: list[tuple[float, float, np.ndarray]] = []
    start: int | None = None
    for i in range(len(t) + 1):
        ends = i == len(t) or not on_floor[i] or moved[i]
        if start is not None and ends:
            intervals.append((float(t[start]), float(t[i - 1]), foot[start]))
            start = None
        if i < len(t) and on_floor[i] and start is None:
            start = i
    return intervals


def plot_plan(
    plan: PlanResult,
    png_path: str | os.PathLike[str],
    sole_size_m: Sequence[float],
    terrain: Terrain | None = None,
) -> Path:
    """Draw a plan into a PNG.

    Args:
        plan: From :func:`walker.frontends.run.plan_scenario`.
        png_path: Where to write the figure.
        sole_size_m: Sole (length, width), m.
        terrain: The scenario's terrain, drawn under the footprints.

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon, Rectangle

    s = plan.samples
    t = s["t"]
    cart_zmp = zmp_of_com(s["com"], plan.com_height_m, plan.dt_s)
    # The end samples have no neighbour on one side; zmp_of_com assumes rest there.
    series: dict[str, tuple[np.ndarray, dict[str, Any]]] = {
        "ZMP reference": (s["zmp_reference"], dict(color="k", lw=1.0, ls="--")),
        "ZMP cart-table": (cart_zmp, dict(color="C0", lw=1.0)),
        "ZMP multi-body, before correction": (
            s["zmp_multibody_before"],
            dict(color="C3", lw=0.9, alpha=0.8),
        ),
        "ZMP multi-body, after correction": (s["zmp_multibody_after"], dict(color="C2", lw=1.2)),
        "CoM (cart)": (s["com"], dict(color="C4", lw=1.5)),
    }
    fig = plt.figure(figsize=(15, 8), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.3, 1.0))
    ax_x = fig.add_subplot(grid[0, 0])
    ax_y = fig.add_subplot(grid[1, 0], sharex=ax_x)
    ax_ground = fig.add_subplot(grid[:, 1])

    intervals = {side: stance_intervals(s[f"{side}_foot"], t) for side in ("left", "right")}
    for axis, ax in enumerate((ax_x, ax_y)):
        for side, spans in intervals.items():
            for n, (t0, t1, pose) in enumerate(spans):
                corners = sole_corners(pose[:2].tolist(), float(pose[3]), sole_size_m)
                low, high = corners[:, axis].min(), corners[:, axis].max()
                ax.add_patch(
                    Rectangle(
                        (t0, low), max(t1 - t0, plan.dt_s), high - low,
                        fc=_SIDE_COLOR[side], alpha=0.15, lw=0,
                        label=f"{side} sole" if n == 0 else None,
                    )
                )  # fmt: skip
        for label, (xy, style) in series.items():
            ax.plot(t, xy[:, axis], label=label, **style)
        ax.set_ylabel(f"{'xy'[axis]} in world (m)")
        ax.grid(True, alpha=0.3)
    ax_x.set_title(
        f"{plan.scenario}: pattern (z_c = {plan.com_height_m:.3f} m, {plan.steps} steps)"
    )
    ax_x.legend(loc="best", fontsize=8)
    ax_y.set_xlabel("time (s)")

    if terrain is not None:
        _draw_terrain(fig, ax_ground, terrain)
    stance = [(f["side"], f["x"], f["y"], f["yaw"]) for f in plan.stance]
    landed = [(f["side"], f["x"], f["y"], f["yaw"]) for f in plan.footsteps]
    for n, (side, x, y, yaw) in enumerate(stance + landed):
        corners = sole_corners((x, y), yaw, sole_size_m)
        ax_ground.add_patch(
            Polygon(corners, closed=True, fill=False, ec=_SIDE_COLOR[side], lw=1.0,
                    ls=":" if n < len(stance) else "-")
        )  # fmt: skip
    ax_ground.plot([], [], color="C0", lw=1.0, label="left footprints")
    ax_ground.plot([], [], color="C1", lw=1.0, label="right footprints")
    for label in ("ZMP reference", "ZMP multi-body, after correction", "CoM (cart)"):
        xy, style = series[label]
        ax_ground.plot(xy[:, 0], xy[:, 1], label=label, **style)
    return finish_ground_plane(fig, ax_ground, png_path)
