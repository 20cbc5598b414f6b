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
from walker.frontends.sweep.keys import FEATURE_KEY, IMPULSE


def plot_summary(rows: Sequence[dict[str, Any]], sweep: Sweep, path: Path) -> Path:
    """A survival heat map over the first impulse axis (push tolerance) or, failing one,
    the first terrain-feature axis (a limit sweep), and a histogram of the RMS ZMP error."""
    import matplotlib

    matplotlib.use("Agg")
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
            label = ", ".join(f"{k.split('.')[-1]}={params[k]}" for k in others) or "all"
            if label not in cells:
                labels.append(label)
                cells[label] = {}
            row = by_case.get(index)
            value = math.nan if row is None or row.get("error") else float(survived(row))
            cells[label][params[key]] = value
        grid = np.array([[cells[lab].get(i, math.nan) for i in impulses] for lab in labels])
        ax = axes[0, 0]
        ax.imshow(grid, cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto", interpolation="nearest")
        ax.set_xticks(range(len(impulses)), [f"{i:g}" for i in impulses], rotation=90, fontsize=7)
        ax.set_yticks(range(len(labels)), labels, fontsize=7)
        ax.set_xlabel(f"{key} (N s)" if key.endswith(f".{IMPULSE}") else key)
        ax.set_title("survived (green) / fell (red) / error or not run (white)")
    ax = axes[0, -1]
    rms = [r["zmp_error_rms_mm"] for r in rows if r.get("zmp_error_rms_mm") is not None]
    ax.hist(rms, bins=max(5, min(40, len(rms) // 2 or 1)), color="tab:blue")
    ax.set_xlabel("ZMP error RMS (mm)")
    ax.set_ylabel("cases")
    ax.set_title(f"{sweep.name}: {len(rows)} of {len(sweep.cases)} cases")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
