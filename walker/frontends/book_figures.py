"""``walker plan --generator both --plot``: the two generators drawn as the book draws them.

Three rows of x(t) | y(t) panels from two :class:`~walker.frontends.plan.PlanResult`:

(a) the LIP generator (Kajita et al., Fig. 4.31): the pendulum's CoM and ZMP, with the
    foot places as planned and as modified (p*);
(b) the LIP's ZMP against the multi-body ZMP when the pelvis follows the LIP's CoM
    (Fig. 4.32), with the error in the legend;
(c) the same walk from the cart-table generator: its planned ZMP against the multi-body
    ZMP before and after the correction, on the axes of (b).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from walker.frontends.plan import PlanResult, walk_span

_DPI = 110


def _mm(value: float) -> str:
    return f"{value:.2f}" if value < 1.0 else f"{value:.1f}"


def _error_label(name: str, rms_mm: float, max_mm: float) -> str:
    return f"{name} (error RMS {_mm(rms_mm)} / max {_mm(max_mm)} mm)"


def _foot_places(ax, plan: PlanResult, axis: int, t_end: float) -> None:  # noqa: ANN001
    """Each landed foot place as a step held from its touchdown to the next one."""
    key = "xy"[axis]
    steps = plan.footsteps
    for n, step in enumerate(steps):
        t0 = step["t_touchdown"]
        t1 = steps[n + 1]["t_touchdown"] if n + 1 < len(steps) else t_end
        ax.hlines(step[key], t0, t1, color="0.35", lw=2.2, alpha=0.6,
                  label="foot place, modified (p*)" if n == 0 else None)  # fmt: skip
        ax.plot(t0, step[f"planned_{key}"], "x", color="k", ms=6, mew=1.3,
                label="foot place, planned (p)" if n == 0 else None)  # fmt: skip


def plot_generators(
    plans: Mapping[str, PlanResult],
    png_path: str | os.PathLike[str],
    sole_size_m: Sequence[float],
) -> Path:
    """Draw the LIP and the cart-table generator's walks into one PNG.

    Args:
        plans: ``{"lip": ..., "cart_table": ...}`` from
            :func:`walker.frontends.plan.plan_generators`.
        png_path: Where to write the figure.
        sole_size_m: Sole (length, width), m (unused; the foot places are drawn as the
            book draws them, as points).

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lip, cart = plans["lip"], plans["cart_table"]
    fig, axes = plt.subplots(3, 2, figsize=(15, 12), sharex=True, layout="constrained")
    ls, cs = lip.samples, cart.samples
    t_lip, t_cart = ls["t"], cs["t"]
    span = walk_span(ls["support"])
    t_end = float(t_lip[-1])

    el, ec = lip.zmp_error, cart.zmp_error
    for axis in range(2):
        name = "xy"[axis]
        a, b, c = axes[0, axis], axes[1, axis], axes[2, axis]
        _foot_places(a, lip, axis, t_end)
        a.plot(t_lip, ls["zmp_planned"][:, axis], color="C0", lw=1.2, label="ZMP (pendulum)")
        a.plot(t_lip, ls["com"][:, axis], color="C4", lw=1.6, label="CoM")
        a.set_title(f"(a) LIP generator: CoM and ZMP, {name}")

        b.plot(t_lip, ls["zmp_planned"][:, axis], color="C0", lw=1.2, label="ZMP of the LIP")
        b.plot(
            t_lip, ls["zmp_multibody_before"][:, axis], color="C3", lw=1.0,
            label=_error_label("multi-body ZMP, pelvis follows the LIP CoM",
                               el["before_rms_mm"], el["before_max_mm"]),
        )  # fmt: skip
        b.set_title(f"(b) LIP: its ZMP against the multi-body ZMP (Fig. 4.32), {name}")

        c.plot(t_cart, cs["zmp_planned"][:, axis], color="C0", lw=1.2, label="planned ZMP")
        c.plot(
            t_cart, cs["zmp_multibody_before"][:, axis], color="C3", lw=1.0,
            label=_error_label("multi-body ZMP, before correction",
                               ec["before_rms_mm"], ec["before_max_mm"]),
        )  # fmt: skip
        c.plot(
            t_cart, cs["zmp_multibody_after"][:, axis], color="C2", lw=1.0, ls="--",
            label=_error_label("multi-body ZMP, after correction",
                               ec["after_rms_mm"], ec["after_max_mm"]),
        )  # fmt: skip
        c.set_title(f"(c) cart-table generator, the same walk: {name}")
        c.set_xlabel("time (s)")
        # (b) and (c) on one scale: the union of what both show.
        both = np.concatenate(
            [ls["zmp_multibody_before"][:, axis], ls["zmp_planned"][:, axis],
             cs["zmp_multibody_before"][:, axis], cs["zmp_planned"][:, axis]]
        )  # fmt: skip
        pad = 0.05 * float(np.ptp(both)) + 0.005
        for ax in (b, c):
            ax.set_ylim(float(both.min()) - pad, float(both.max()) + pad)
        for ax in (a, b, c):
            ax.set_ylabel(f"{name} (m)")
            ax.grid(True, alpha=0.3)
            ax.axvspan(t_lip[0], t_lip[span.start], color="0.9", lw=0)
            ax.axvspan(t_lip[span.stop - 1], t_end, color="0.9", lw=0)
            if axis == 0:  # x climbs from lower left: its upper left is free
                ax.legend(loc="upper left", fontsize=8)

    lines = [f"{lip.scenario}: {lip.steps} steps, z_c = {lip.com_height_m:.3f} m"]
    if lip.book:
        lines[0] += ", the book's parameters (T_sup = 0.7 s, T_dbl = 0.1 s, a = 10, b = 1)"
    if abs(lip.evaluation_com_height_m - lip.com_height_m) > 1e-9:
        lines.append(
            f"The legs do not reach z_c = {lip.com_height_m:.2f} m: the multi-body ZMP is "
            f"evaluated with the CoM at {lip.evaluation_com_height_m:.3f} m, the highest "
            f"they reach (a cart alone would differ by {el['height_mismatch_rms_mm']:.1f} "
            "mm RMS for that)"
        )
    lines.append(
        "Errors over the walk, first lift-off to last touchdown (unshaded); the LIP's "
        "start and stop are uncorrected cart-table transitions; legends (left) hold for "
        "x and y"
    )
    fig.suptitle("\n".join(lines), fontsize=11)
    path = Path(png_path)
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path
