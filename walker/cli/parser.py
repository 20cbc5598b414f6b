"""The ``walker`` command's argument parser: one subparser per subcommand."""

from __future__ import annotations

import argparse
import importlib.metadata
import textwrap
from typing import NoReturn

import walker
from walker.cli.bench import cmd_bench
from walker.cli.check import KINDS, cmd_check
from walker.cli.components import cmd_components
from walker.cli.drive import cmd_drive
from walker.cli.plan import cmd_plan
from walker.cli.report import cmd_report
from walker.cli.run import cmd_run
from walker.cli.sweep import cmd_sweep
from walker.errors import EXIT_BAD_INPUT

MODEL_HELP = "MJCF scene to load instead of the robot's own model (it must use its names)"
ROBOT_HELP = (
    "robot to walk: a folder of models/ (hrp2l, talos, g1; default: the scenario's robot, "
    "else hrp2l); a scenario written for another robot is mapped onto its reach and mass"
)


VERSIONED = ("mujoco", "mink", "example-robot-data")
"""The packages whose versions ``walker --version`` prints beside walker's own: what a
run's figures depend on."""


def version_line() -> str:
    """``walker 0.2.0 (mujoco 4.2.0, mink 1.3.0, example-robot-data 6.0.0)``; a package
    that is not installed reads "not installed"."""
    parts = []
    for name in VERSIONED:
        try:
            parts.append(f"{name} {importlib.metadata.version(name)}")
        except importlib.metadata.PackageNotFoundError:
            parts.append(f"{name} not installed")
    return f"walker {walker.__version__} ({', '.join(parts)})"


class _Parser(argparse.ArgumentParser):
    """argparse's parser, with its errors in walker's one line (exit 2): ``walker: error:
    walker sweep: argument --limit: invalid int value: 'x' (walker sweep --help)``."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"walker: error: {self.prog}: {message} ({self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``walker`` command."""
    parser = _Parser(
        prog="walker",
        description="A MuJoCo testbed for closed-loop ZMP-based biped walking.",
        epilog="Exit codes: 0 passed, 1 failed, fell or diverged, 2 bad input, 3 internal "
        "error, 4 a plugin failed to load or raised, 130 SIGINT, 143 SIGTERM.",
    )
    parser.add_argument("--version", action="version", version=version_line())
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    # Accept --debug after the subcommand too, without overriding it when absent there.
    common = _Parser(add_help=False)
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
    run.add_argument("--model", metavar="XML", help=MODEL_HELP)
    run.add_argument("--robot", metavar="NAME", help=ROBOT_HELP)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.add_argument(
        "--video", metavar="MP4", help="also render an MP4 (needs imageio, imageio-ffmpeg)"
    )
    run.set_defaults(func=cmd_run)

    plan = sub.add_parser(
        "plan", parents=[common], help="generate a scenario's pattern offline (no physics)",
        description="Generate the walking pattern of a scenario's command timeline "
        "offline, with three multi-body correction iterations, and report timings.",
    )  # fmt: skip
    plan.add_argument("scenario", metavar="SCENARIO", help="scenario .toml file")
    plan.add_argument("--plot", metavar="PNG", help="draw the pattern into a PNG")
    plan.add_argument("--model", metavar="XML", help=MODEL_HELP)
    plan.add_argument("--robot", metavar="NAME", help=ROBOT_HELP)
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
    plan.set_defaults(func=cmd_plan)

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
    report.set_defaults(func=cmd_report)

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
    drive.add_argument("--model", metavar="XML", help=MODEL_HELP)
    drive.add_argument("--robot", metavar="NAME", help=ROBOT_HELP)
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
    drive.set_defaults(func=cmd_drive)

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
    bench.set_defaults(func=cmd_bench)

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
    sweep.add_argument(
        "--limit",
        type=int,
        metavar="N",
        help="run at most N pending cases (exit 0 when every case run passed)",
    )
    sweep.add_argument("--export-case", type=int, metavar="K",
                       help="write case K as DIR/case-NNNN.toml (K zero-padded to four "
                       "digits) and run nothing")  # fmt: skip
    sweep.add_argument("--model", metavar="XML", help=MODEL_HELP)
    sweep.add_argument("--robot", metavar="NAME", help=ROBOT_HELP)
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON")
    sweep.set_defaults(func=cmd_sweep)

    check = sub.add_parser(
        "check", parents=[common], help="read scenario, sweep, robot or drive files; run nothing",
        description="Read each file as a run would (a scenario onto its robot, a robot's model "
        "built, a sweep's every axis value, a drive script) and run nothing. Exit 0 when all "
        "are valid, 2 with one line naming the first bad file and key.",
    )  # fmt: skip
    check.add_argument("files", nargs="+", metavar="FILE",
                       help="a scenario or sweep (.toml, or a shipped one's name), a robot "
                       "folder or robot.toml, a drive script (.json)")  # fmt: skip
    check.add_argument("--kind", choices=KINDS, help="what the files are (default: told from "
                       "each file's name and content)")  # fmt: skip
    check.add_argument("--robot", metavar="NAME", help=ROBOT_HELP)
    check.set_defaults(func=cmd_check)

    components = sub.add_parser(
        "components", parents=[common], help="list the installed components",
        description="List the stabilizers, pattern generators and push recoveries that a "
        "scenario (or --stabilizer, --generator, a sweep axis) can name: walker's own, and "
        "those other packages register through entry points.",
    )  # fmt: skip
    components.add_argument("--json", action="store_true", help="print one JSON object")
    components.set_defaults(func=cmd_components)
    return parser
