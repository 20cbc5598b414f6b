"""``walker plan SCENARIO``: the scenario's walking pattern offline, and its timings."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from walker.cli.mujoco_import import import_mujoco
from walker.cli.output import format_value, print_json, table
from walker.errors import EXIT_OK


def cmd_plan(args: argparse.Namespace) -> int:
    import_mujoco()
    from walker.frontends.outputs import check_output_path
    from walker.frontends.plan import plan_generators
    from walker.planning.config import GENERATORS
    from walker.retarget import load_scenario_on

    robot, scenario = load_scenario_on(args.scenario, args.robot, args.model)
    if args.plot is not None:
        check_output_path(Path(args.plot), "plot")
    if args.generator == "both":
        generators = list(GENERATORS)
    else:
        generators = [args.generator or scenario.walk.generator]
    plans = plan_generators(scenario, robot=robot, generators=generators, book=args.book)
    plot = None
    if args.plot is not None and len(plans) > 1:
        from walker.frontends.book_figures import plot_generators

        plot = str(plot_generators(plans, args.plot, robot.sole_size_m))
    elif args.plot is not None:
        from walker.frontends.plan_plot import plot_plan

        plan = next(iter(plans.values()))
        plot = str(plot_plan(plan, args.plot, robot.sole_size_m, scenario.terrain))
    if len(plans) > 1:
        return _print_plans(plans, plot, args.json)
    plan = next(iter(plans.values()))
    if args.json:
        out = plan.as_dict()
        if plot is not None:
            out["plot"] = plot
        print_json(out)
        return EXIT_OK
    corr = plan.correction
    lines = [
        f"{plan.scenario}: {plan.steps} steps in {plan.duration_s:g} s, "
        f"z_c = {plan.com_height_m:.3f} m, generator {plan.generator}"
        + (" (the book's parameters)" if plan.book else ""),
        *_height_lines(plan),
        f"CoM solve (cart-table): median {plan.solve_ms:.3f} ms per regeneration; "
        f"three-step horizon alone {plan.cart_table_3steps_us:.0f} us",
        f"three-step regeneration with multi-body correction: median "
        f"{format_value(plan.regeneration_ms)} ms",
        f"largest start adjustment of the ZMP: {plan.adjustment_max_mm:.1f} mm",
    ]
    if corr:
        rows = [("iteration", "ZMP error RMS (mm)", "max (mm)")]
        rows += [
            (str(c["iteration"]), f"{c['zmp_error_rms_mm']:.3f}", f"{c['zmp_error_max_mm']:.3f}")
            for c in corr
        ]
        lines.append("multi-body correction of the first three-step regeneration:")
        lines.append(table(rows))
    if plot is not None:
        lines.append(f"plot: {plot}")
    print("\n".join(lines))
    return EXIT_OK


def _height_lines(plan: Any) -> list[str]:
    if abs(plan.evaluation_com_height_m - plan.com_height_m) < 1e-9:
        return []
    return [
        f"the legs do not reach z_c = {plan.com_height_m:.3f} m (IK stretches them): "
        f"multi-body ZMP evaluated with the CoM at {plan.evaluation_com_height_m:.3f} m, "
        "the highest height the legs reach along the walk"
    ]


def _plan_summary(plan: Any) -> dict[str, Any]:
    from walker.frontends.results import json_number

    return {
        "zmp_error": {k: json_number(v) for k, v in plan.zmp_error.items()},
        "modification_max_mm": json_number(plan.modification_max_mm),
        "modification_median_mm": json_number(plan.modification_median_mm),
        "generation_ms": json_number(plan.generation_ms),
        "solve_ms": json_number(plan.solve_ms),
        "steps": plan.steps,
        "leg_extension_mm": json_number(plan.leg_extension_mm),
    }


def _print_plans(plans: dict[str, Any], plot: str | None, as_json: bool) -> int:
    """``walker plan --generator both``: the generators side by side."""
    first = next(iter(plans.values()))
    if as_json:
        out: dict[str, Any] = {
            "scenario": first.scenario,
            "book": first.book,
            "com_height_m": first.com_height_m,
            "evaluation_com_height_m": first.evaluation_com_height_m,
            "generators": {name: _plan_summary(p) for name, p in plans.items()},
        }
        if plot is not None:
            out["plot"] = plot
        print_json(out)
        return EXIT_OK
    rows = [
        (
            "generator", "ZMP error before: RMS / max (mm)", "after: RMS / max (mm)",
            "modification: max / median (mm)", "regeneration, median (ms)",
        )
    ]  # fmt: skip
    for name, p in plans.items():
        e = p.zmp_error
        rows.append(
            (
                name,
                f"{e['before_rms_mm']:.1f} / {e['before_max_mm']:.1f}",
                "n/a (uncorrected)"
                if math.isnan(e["after_rms_mm"])
                else f"{e['after_rms_mm']:.2f} / {e['after_max_mm']:.2f}",
                f"{p.modification_max_mm:.1f} / {p.modification_median_mm:.1f}",
                format_value(p.generation_ms),
            )
        )
    lines = [
        f"{first.scenario}: {first.steps} steps in {first.duration_s:g} s, "
        f"z_c = {first.com_height_m:.3f} m" + (" (the book's parameters)" if first.book else ""),
        *_height_lines(first),
        "planned against multi-body ZMP, first lift-off to last touchdown:",
        table(rows),
    ]
    if plot is not None:
        lines.append(f"plot: {plot}")
    print("\n".join(lines))
    return EXIT_OK
