"""The sweep's figure, ``summary.png``: survival over the impulse (or the terrain) and the
ZMP error histogram."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from walker.frontends.sweep.cases import survived
from walker.frontends.sweep.file import Sweep
from walker.frontends.sweep.keys import FEATURE_KEY, IMPULSE, axis_label

NOT_RUN, ERROR = -1.0, 0.5
"""The heat map's cells that are neither a survival (1) nor a fall (0)."""


def plot_summary(rows: Sequence[dict[str, Any]], sweep: Sweep, path: Path) -> Path:
    """A survival heat map over the first impulse axis (push tolerance) or, failing one,
    the first terrain-feature axis (a limit sweep), and a histogram of the RMS ZMP error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.colors
    import matplotlib.pyplot as plt

    by_case = {r["case"]: r for r in rows}
    impulse_axes = [k for k, _ in sweep.axes if k.endswith(f".{IMPULSE}")]
    impulse_axes = impulse_axes or [k for k, _ in sweep.axes if FEATURE_KEY.match(k)]
    panels = 2 if impulse_axes else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.5), squeeze=False)
    if impulse_axes:
        key = impulse_axes[0]
        impulses = sorted(set(dict(sweep.axes)[key]))
        others = [k for k, _ in sweep.axes if k != key]
        labels: list[str] = []
        cells: dict[str, dict[float, float]] = {}
        for index, params in sweep.points():
            label = ", ".join(f"{k.split('.')[-1]}={axis_label(k, params[k])}" for k in others)
            label = label or "all"
            if label not in cells:
                labels.append(label)
                cells[label] = {}
            row = by_case.get(index)
            if row is None:
                value = NOT_RUN
            elif row.get("error"):
                value = ERROR
            else:
                value = float(survived(row))
            cells[label][params[key]] = value
        grid = np.array([[cells[lab].get(i, NOT_RUN) for i in impulses] for lab in labels])
        ax = axes[0, 0]
        colors = matplotlib.colors.ListedColormap(["white", "#d73027", "#fdae61", "#1a9850"])
        norm = matplotlib.colors.BoundaryNorm([-1.5, -0.5, 0.25, 0.75, 1.5], colors.N)
        ax.pcolormesh(grid, cmap=colors, norm=norm, edgecolors="0.6", linewidth=0.5)
        ax.invert_yaxis()
        ax.set_xticks(np.arange(len(impulses)) + 0.5, [f"{i:g}" for i in impulses], rotation=90,
                      fontsize=7)  # fmt: skip
        ax.set_yticks(np.arange(len(labels)) + 0.5, labels, fontsize=7)
        ax.set_xlabel(f"{key} (N s)" if key.endswith(f".{IMPULSE}") else key)
        ax.set_title("survived (green), fell (red), error (orange), not run (white)", fontsize=9)
    ax = axes[0, -1]
    _histogram(ax, rows)
    ax.set_title(f"{sweep.name}: {len(rows)} of {len(sweep.cases)} cases")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _histogram(ax: Any, rows: Sequence[dict[str, Any]]) -> None:
    """The RMS ZMP error of the runs that stood, one stacked colour per stabilizer kind
    (open loop apart); falls are counted in the legend, not mixed in."""
    from matplotlib.ticker import MaxNLocator

    groups: dict[str, list[float]] = {}
    falls: dict[str, int] = {}
    for r in rows:
        kind = str(r.get("stabilizer_kind") or ("on" if r.get("stabilizer", True) else "none"))
        if r.get("fell"):
            falls[kind] = falls.get(kind, 0) + 1
        elif r.get("zmp_error_rms_mm") is not None and math.isfinite(r["zmp_error_rms_mm"]):
            groups.setdefault(kind, []).append(float(r["zmp_error_rms_mm"]))
    kinds = sorted(set(groups) | set(falls))
    values = [groups.get(k, []) for k in kinds]
    count = sum(len(v) for v in values)
    if count:
        ax.hist(values, bins=max(5, min(40, count // 2 or 1)), stacked=True,
                label=[f"{k}: {len(groups.get(k, []))} stood, {falls.get(k, 0)} fell"
                       for k in kinds])  # fmt: skip
        ax.legend(fontsize=8)
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("ZMP error RMS of the runs that stood (mm)")
    ax.set_ylabel("cases")
