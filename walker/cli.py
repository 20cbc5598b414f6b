"""The ``walker`` command line.

Subcommands:

* ``walker run SCENARIO``: simulate a scenario in closed loop, log it to MCAP and check
  its expectations;
* ``walker plan SCENARIO``: generate the scenario's walking pattern offline (no
  physics), with the multi-body correction, and report its timings; ``--generator
  both`` compares the cart-table and the book's LIP generator, ``--book`` walks with the
  book's example parameters;
* ``walker report LOG``: recompute a run's metrics (and a figure) from its log;
* ``walker sweep SWEEP``: run a grid or a random campaign of scenarios in parallel
  (a process pool or Ray) into one Parquet table and a summary;
* ``walker drive [SCENARIO]``: walk the robot live in the MuJoCo viewer from the
  keyboard or a gamepad, logged, and recorded as a scenario with ``--record``;
* ``walker components``: the installed stabilizers, pattern generators and push
  recoveries (walker's own and those of other packages), and where each comes from.

Exit codes: 0 passed, 1 an expectation failed, the robot fell or the physics diverged,
2 bad input (one line ``walker: error: <message>`` on stderr; ``--debug`` adds the
traceback), 3 an internal error (an unexpected exception, a bug: one line
``walker: internal error: <message>``; the run's log is still closed), 130 after
SIGINT, 143 after SIGTERM. ``walker report`` exits 0 whatever the run's verdict (it
prints it). When the reader of stdout goes away (``walker report LOG | head -1``) the
command ends quietly with 0.

Heavy modules (MuJoCo, matplotlib) are imported inside the subcommands, so that
``--help`` and ``--version`` are instant and ``MUJOCO_GL`` can still be chosen before
MuJoCo loads.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import textwrap
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import walker
from walker.errors import (
    EXIT_BY_END_REASON,
    EXIT_FAILED,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_SIGINT,
    WalkerError,
)

_MODEL_HELP = "MJCF scene to load instead of the robot's own model (it must use its names)"
_ROBOT_HELP = (
    "robot to walk: a folder of models/ (hrp2l, talos, g1; default: the scenario's robot, "
    "else hrp2l); a scenario written for another robot is mapped onto its reach and mass"
)


def _print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, allow_nan=False)
    sys.stdout.write("\n")
    sys.stdout.flush()


def _format(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"
    return str(value)


def _table(rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    return "\n".join(line.rstrip() for line in lines)


def _default_gl_for_video() -> None:
    """Offscreen rendering on a headless Linux machine: EGL unless told otherwise.

    MuJoCo reads ``MUJOCO_GL`` when it is imported, so this runs before any import of
    it. Set ``MUJOCO_GL=osmesa`` for software rendering where EGL is missing.
    """
    if sys.platform.startswith("linux") and not os.environ.get("MUJOCO_GL"):
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ["MUJOCO_GL"] = "egl"


def _import_mujoco() -> None:
    """Import MuJoCo, turning a broken ``MUJOCO_GL`` backend into a one-line error.

    MuJoCo loads its GL backend on import: ``MUJOCO_GL=osmesa`` without libOSMesa, for
    example, fails inside PyOpenGL before any walker code runs.
    """
    try:
        import mujoco  # noqa: F401
    except Exception as exc:
        gl = os.environ.get("MUJOCO_GL")
        backend = f" with MUJOCO_GL={gl}" if gl else ""
        raise WalkerError(f"cannot import MuJoCo{backend}: {type(exc).__name__}: {exc}") from exc


# ------------------------------------------------------------------------------ run


def _cmd_run(args: argparse.Namespace) -> int:
    if args.video is not None:
        _default_gl_for_video()
    _import_mujoco()
    from walker.frontends.run import run_scenario
    from walker.retarget import load_scenario_on
    from walker.scenario import with_components

    robot, scenario = load_scenario_on(args.scenario, args.robot, args.model)
    scenario = with_components(scenario, stabilizer=args.stabilizer, generator=args.generator)
    result = run_scenario(
        scenario,
        robot=robot,
        log_path=args.log,
        stabilizer=False if args.no_stabilizer else None,
        progress=sys.stderr.isatty(),
        video_path=args.video,
    )
    out = result.as_dict()
    if args.json:
        _print_json(out)
    else:
        print(_run_summary(out))
    if result.end_reason in EXIT_BY_END_REASON:
        return EXIT_BY_END_REASON[result.end_reason]
    return EXIT_OK if result.passed else EXIT_FAILED


def _expectation_rows(expectations: Sequence[dict[str, Any]]) -> list[tuple[str, ...]]:
    """The header and one row per checked expectation: name, value, limit, pass/FAIL."""
    rows: list[tuple[str, ...]] = [("metric", "value", "limit", "result")]
    for e in expectations:
        name = e["name"]
        bound = "<=" if name.endswith("_max") else ">=" if name.endswith("_min") else "=="
        limit = f"{bound} {_format(e['limit'])}"
        rows.append((name, _format(e["value"]), limit, "pass" if e["passed"] else "FAIL"))
    return rows


def _run_summary(result: dict[str, Any]) -> str:
    verdict = "PASSED" if result["passed"] else "FAILED"
    head = (
        f"{result['scenario']}: {verdict} (end: {result['end_reason']}, "
        f"{_format(result['sim_time_s'])} s simulated in {_format(result['wall_time_s'])} s, "
        f"stabilizer {'on' if result['stabilizer'] else 'off'})"
    )
    rows = _expectation_rows(result["expectations"])
    rows.append(("fell", _format(result["fell"]), "", "FAIL" if result["fell"] else ""))
    for name in (
        "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm", "ft_zmp_rms_mm",
        "distance_m", "distance_planned_m", "distance_error_ratio", "steps",
        "max_step_offset_m", "ik_error_max_mm", "regeneration_ms_median",
    ):  # fmt: skip
        rows.append((name, _format(result[name]), "", ""))
    lines = [head, _table(rows)]
    if result["warnings"]:
        warnings = ", ".join(f"{k} x{v}" for k, v in result["warnings"].items())
        lines.append(f"MuJoCo warnings: {warnings}")
    lines.append(f"log: {result['log']}")
    return "\n".join(lines)


# ------------------------------------------------------------------------------ plan


def _cmd_plan(args: argparse.Namespace) -> int:
    _import_mujoco()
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

        plot = str(plot_plan(next(iter(plans.values())), args.plot, robot.sole_size_m))
    if len(plans) > 1:
        return _print_plans(plans, plot, args.json)
    plan = next(iter(plans.values()))
    if args.json:
        out = plan.as_dict()
        if plot is not None:
            out["plot"] = plot
        _print_json(out)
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
        f"{_format(plan.regeneration_ms)} ms",
        f"largest start adjustment of the ZMP: {plan.adjustment_max_mm:.1f} mm",
    ]
    if corr:
        rows = [("iteration", "ZMP error RMS (mm)", "max (mm)")]
        rows += [
            (str(c["iteration"]), f"{c['zmp_error_rms_mm']:.3f}", f"{c['zmp_error_max_mm']:.3f}")
            for c in corr
        ]
        lines.append("multi-body correction of the first three-step regeneration:")
        lines.append(_table(rows))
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
        _print_json(out)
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
                _format(p.generation_ms),
            )
        )
    lines = [
        f"{first.scenario}: {first.steps} steps in {first.duration_s:g} s, "
        f"z_c = {first.com_height_m:.3f} m" + (" (the book's parameters)" if first.book else ""),
        *_height_lines(first),
        "planned against multi-body ZMP, first lift-off to last touchdown:",
        _table(rows),
    ]
    if plot is not None:
        lines.append(f"plot: {plot}")
    print("\n".join(lines))
    return EXIT_OK


# ------------------------------------------------------------------------------ report


def _cmd_report(args: argparse.Namespace) -> int:
    from walker.frontends.outputs import check_output_path
    from walker.frontends.report import plot_report, report_metrics
    from walker.logs.reader import read_log

    if args.plot is not None:
        check_output_path(Path(args.plot), "plot")
    log = read_log(args.log)
    metrics = report_metrics(log)
    # A log cut short (the process was killed, the disk filled) is reported up to the
    # point where it breaks off, and says so.
    metrics["truncated"] = log.truncated
    if args.plot is not None:
        metrics["plot"] = str(plot_report(log, args.plot))
    if args.json:
        _print_json(metrics)
        return EXIT_OK
    print(_report_summary(metrics))
    return EXIT_OK


def _report_summary(metrics: dict[str, Any]) -> str:
    verdict = {True: "PASSED", False: "FAILED", None: "no expectations in the log"}
    # The first line names the log (as it always has: scripts read it), the second the
    # scenario's verdict, checked again from the log.
    head = f"{metrics['log']}{' (truncated)' if metrics['truncated'] else ''}"
    verdict_line = (
        f"{metrics['scenario']}: {verdict[metrics['passed']]} (end: {metrics['end_reason']}, "
        f"{_format(metrics['sim_time_s'])} s simulated)"
    )
    rows = _expectation_rows(metrics["expectations"])
    skip = ("log", "plot", "truncated", "scenario", "passed", "expectations", "end_reason")
    rows += [(k, _format(v), "", "") for k, v in metrics.items() if k not in skip]
    lines = [head, verdict_line, _table(rows)]
    if "plot" in metrics:
        lines.append(f"plot: {metrics['plot']}")
    return "\n".join(lines)


# ------------------------------------------------------------------------------ drive


def _drive_robot(args: argparse.Namespace) -> Any:
    """The robot of ``walker drive``: ``--robot``, else the scenario's, else the HRP-2L."""
    from walker.model import RobotModel
    from walker.scenario import load_scenario

    name = args.robot
    if name is None and args.scenario is not None:
        name = load_scenario(args.scenario).robot
    return RobotModel(args.model, robot=name)


def _cmd_drive(args: argparse.Namespace) -> int:
    if args.headless and args.script is None:
        raise WalkerError("walker drive --headless needs --script EVENTS.json")
    if not args.headless and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise WalkerError(
            "walker drive opens a window and needs a display ($DISPLAY); without one, run "
            "it under xvfb-run, or replay a script with --headless --script EVENTS.json"
        )
    _import_mujoco()
    from walker.frontends.drive.main import main_drive

    robot = _drive_robot(args)
    return main_drive(args, robot)


def _cmd_bench(args: argparse.Namespace) -> int:
    _import_mujoco()
    from walker.frontends.bench import main_bench

    return main_bench(args)


def _cmd_sweep(args: argparse.Namespace) -> int:
    _import_mujoco()
    from walker.frontends.sweep import main_sweep

    return main_sweep(args)


def _cmd_components(args: argparse.Namespace) -> int:
    from walker.components.registry import REGISTRIES

    listing = {
        key: {name: registry.origin(name) for name in registry.names()}
        for key, registry in REGISTRIES.items()
    }
    if args.json:
        _print_json(listing)
        return EXIT_OK
    rows: list[tuple[str, ...]] = [("stage", "name", "from")]
    for key, names in listing.items():
        rows += [(key, name, origin) for name, origin in names.items()]
    print(_table(rows))
    return EXIT_OK


# ------------------------------------------------------------------------------ main


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``walker`` command."""
    parser = argparse.ArgumentParser(
        prog="walker",
        description="A MuJoCo testbed for closed-loop ZMP-based biped walking.",
        epilog="Exit codes: 0 passed, 1 failed, fell or diverged, 2 bad input, 3 internal "
        "error, 130 SIGINT, 143 SIGTERM.",
    )
    parser.add_argument("--version", action="version", version=f"walker {walker.__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    # Accept --debug after the subcommand too, without overriding it when absent there.
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser(
        "run", parents=[common], help="simulate a scenario and check its expectations",
        description="Simulate a scenario in closed loop, log it to MCAP, check its "
        "expectations. Exit 0 when they pass, 1 when they fail or the robot falls.",
    )  # fmt: skip
    run.add_argument("scenario", metavar="SCENARIO", help="scenario .toml file")
    run.add_argument(
        "--log", metavar="PATH", help="MCAP log to write (default: logs/<scenario name>.mcap)"
    )
    run.add_argument("--no-stabilizer", action="store_true", help="run open loop")
    run.add_argument(
        "--stabilizer", metavar="KIND",
        help="stabilizer to run instead of the scenario's [stabilizer] kind, with its default "
        "parameters (walker components lists them)",
    )  # fmt: skip
    run.add_argument(
        "--generator", metavar="NAME", help="pattern generator instead of the scenario's"
    )
    run.add_argument("--model", metavar="XML", help=_MODEL_HELP)
    run.add_argument("--robot", metavar="NAME", help=_ROBOT_HELP)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.add_argument(
        "--video", metavar="MP4", help="also render an MP4 (needs imageio, imageio-ffmpeg)"
    )
    run.set_defaults(func=_cmd_run)

    plan = sub.add_parser(
        "plan", parents=[common], help="generate a scenario's pattern offline (no physics)",
        description="Generate the walking pattern of a scenario's command timeline "
        "offline, with three multi-body correction iterations, and report timings.",
    )  # fmt: skip
    plan.add_argument("scenario", metavar="SCENARIO", help="scenario .toml file")
    plan.add_argument("--plot", metavar="PNG", help="draw the pattern into a PNG")
    plan.add_argument("--model", metavar="XML", help=_MODEL_HELP)
    plan.add_argument("--robot", metavar="NAME", help=_ROBOT_HELP)
    plan.add_argument("--json", action="store_true", help="print one JSON object")
    plan.add_argument(
        "--generator", choices=("cart_table", "lip", "both"), default=None,
        help="pattern generator (default: the scenario's walk.generator); both: side by "
        "side, the LIP's multi-body ZMP against the cart-table's before and after correction",
    )  # fmt: skip
    plan.add_argument(
        "--book", action="store_true",
        help="the book's example walk: z_c = 0.8 m, T_sup = 0.7 s, T_dbl = 0.1 s, a = 10, b = 1",
    )  # fmt: skip
    plan.set_defaults(func=_cmd_plan)

    report = sub.add_parser(
        "report", parents=[common], help="metrics (and a figure) of a run from its log",
        description="Recompute a run's metrics from its MCAP log and check its scenario's "
        "expectations again (the scenario is in the log's metadata).",
    )  # fmt: skip
    report.add_argument("log", metavar="LOG", help="MCAP log of a run")
    report.add_argument(
        "--plot", metavar="PNG", help="draw the run into a PNG (.png is added without a suffix)"
    )
    report.add_argument("--json", action="store_true", help="print one JSON object")
    report.set_defaults(func=_cmd_report)

    from walker.frontends.drive.bindings import help_text

    drive = sub.add_parser(
        "drive", parents=[common], help="walk the robot live in the MuJoCo viewer",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(
            "Walk the robot live in the MuJoCo viewer from the keyboard or a gamepad, "
            "paced to the wall clock, and keep the drive: the usual MCAP log, and with "
            "--record a scenario file that `walker run` replays to the same states. A "
            "scenario sets the walk and the stabilizer; its commands and pushes are not used."
        ),
        epilog="controls (also shown in the viewer; F8 hides them):\n" + help_text()
        + "\n\n" + textwrap.fill(
            "Home resets to standing and starts a new take: its files get a -2, -3, ... "
            "suffix. Closing the window, Ctrl-C or SIGTERM end the drive with its log and "
            "record written. Exit 0, or 130 / 143 after SIGINT / SIGTERM."
        ),
    )  # fmt: skip
    drive.add_argument("scenario", metavar="SCENARIO", nargs="?",
                       help="scenario .toml whose walk and stabilizer to drive with")  # fmt: skip
    drive.add_argument("--model", metavar="XML", help=_MODEL_HELP)
    drive.add_argument("--robot", metavar="NAME", help=_ROBOT_HELP)
    drive.add_argument("--log", metavar="PATH",
                       help="MCAP log to write (default: logs/<record stem>.mcap)")  # fmt: skip
    drive.add_argument("--record", metavar="OUT.toml",
                       help="write the drive's commands and pushes as a scenario")  # fmt: skip
    drive.add_argument("--gamepad", metavar="DEVICE", nargs="?", const="auto",
                       help="also drive from a gamepad: /dev/input/eventN, or none given: the "
                       "first one found (needs pip install 'walker[gamepad]')")  # fmt: skip
    drive.add_argument("--push-impulse", metavar="NS", type=float, default=20.0,
                       help="impulse of a push key, N s, over 0.1 s (default 20)")  # fmt: skip
    drive.add_argument("--no-stabilizer", action="store_true", help="drive open loop")
    testing = drive.add_argument_group("scripted drives (tests, the README's screenshot)")
    testing.add_argument("--script", metavar="EVENTS.json",
                         help="also apply these timed events: a JSON list of {period, kind "
                         "(key, button, axis), code, value}")  # fmt: skip
    testing.add_argument("--headless", action="store_true",
                         help="no window: run the script unpaced (for CI)")  # fmt: skip
    testing.add_argument("--duration", metavar="S", type=float,
                         help="stop after S s (wall clock in the viewer, simulated headless; "
                         "headless default: 1 s after the script's last event)")  # fmt: skip
    testing.add_argument("--screenshot", metavar="PNG",
                         help="write the X screen as a PNG before closing (needs xwd)")  # fmt: skip
    drive.set_defaults(func=_cmd_drive)

    bench = sub.add_parser(
        "bench", parents=[common], help="measure the performance figures in one run",
        description="Time the cart-table solve, the regeneration, the closed loop against "
        "physics alone, the gymnasium env against Humanoid-v5, and the memory of a stroll.",
    )  # fmt: skip
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--quick", action="store_true", help="fewer repeats, a 10 s stroll")
    bench.add_argument(
        "--robot", metavar="NAME",
        help="time this robot's regeneration and closed loop beside the HRP-2L's",
    )  # fmt: skip
    bench.set_defaults(func=_cmd_bench)

    sweep = sub.add_parser(
        "sweep", parents=[common], help="run many cases of a scenario in parallel",
        description="Run a sweep file's cases (a grid over scenario values, random joystick "
        "runs) on a process pool or Ray; write rows.parquet, summary.json and summary.png. "
        "Exit 0 when every case passed, 1 otherwise, 130 after SIGINT (Ctrl-C), 143 after "
        "SIGTERM (finished rows kept, every worker stopped).",
    )  # fmt: skip
    sweep.add_argument("sweep", metavar="SWEEP", help="sweep .toml file (scenarios/sweeps/)")
    sweep.add_argument("--workers", type=int, metavar="N", help="parallel cases (default: cores)")
    sweep.add_argument("--backend", choices=("process", "ray"), default="process",
                       help="process pool (default) or Ray tasks")  # fmt: skip
    sweep.add_argument("--address", metavar="ADDR", help="Ray cluster to join (ray.init address)")
    sweep.add_argument("--out", metavar="DIR", help="output directory (default logs/sweeps/NAME)")
    sweep.add_argument("--resume", action="store_true", help="skip the cases already in DIR")
    sweep.add_argument("--logs", action="store_true", help="keep each case's MCAP in DIR/logs")
    sweep.add_argument("--limit", type=int, metavar="N", help="run at most N pending cases")
    sweep.add_argument("--export-case", type=int, metavar="K",
                       help="write case K as DIR/case-K.toml and run nothing")  # fmt: skip
    sweep.add_argument("--model", metavar="XML", help=_MODEL_HELP)
    sweep.add_argument("--robot", metavar="NAME", help=_ROBOT_HELP)
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON")
    sweep.set_defaults(func=_cmd_sweep)

    components = sub.add_parser(
        "components", parents=[common], help="list the installed components",
        description="List the stabilizers, pattern generators and push recoveries that a "
        "scenario (or --stabilizer, --generator, a sweep axis) can name: walker's own, and "
        "those other packages register through entry points.",
    )  # fmt: skip
    components.add_argument("--json", action="store_true", help="print one JSON object")
    components.set_defaults(func=_cmd_components)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: The arguments after the program name; ``sys.argv[1:]`` when ``None``.

    Returns:
        The exit code.
    """
    args = build_parser().parse_args(argv)
    debug = bool(getattr(args, "debug", False))
    try:
        return int(args.func(args))
    except BrokenPipeError:
        return _broken_pipe()
    except WalkerError as err:
        if debug:
            traceback.print_exc()
        message = " ".join(str(err).split())
        print(f"walker: error: {message}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("walker: interrupted", file=sys.stderr)
        return EXIT_SIGINT
    except Exception as exc:  # a bug in walker: still one line, unless --debug
        if debug:
            traceback.print_exc()
        parts = [f"{type(exc).__name__}: {exc}", *getattr(exc, "__notes__", ())]
        message = " ".join("; ".join(parts).split())
        print(f"walker: internal error: {message} (--debug shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def _broken_pipe() -> int:
    """The reader of stdout went away (``walker report LOG | head -1``): end quietly.

    Python would print a traceback, and another one when it flushes stdout at exit;
    point stdout at /dev/null instead, and exit 0: what was asked was done, and the
    reader chose to stop reading.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout has no file descriptor (a test's capture)
        pass
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
