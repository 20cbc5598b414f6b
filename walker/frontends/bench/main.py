"""``walker bench [--json] [--quick] [--robot NAME]``: the command."""

from __future__ import annotations

import argparse
import json
import sys

from walker.errors import EXIT_OK
from walker.frontends.bench.figures import run_bench, run_robot_bench
from walker.frontends.bench.tables import format_robot_table, format_table
from walker.robots import find_description


def main_bench(args: argparse.Namespace) -> int:
    """``walker bench [--json] [--quick] [--robot NAME]``: print the figures; exit 0."""
    robot = getattr(args, "robot", None)
    if robot is not None and robot != "hrp2l":
        find_description(robot)  # an unknown name: one line listing the robots
        result = run_robot_bench(robot, quick=bool(args.quick))
        text = format_robot_table(result)
    else:
        result = run_bench(quick=bool(args.quick))
        text = format_table(result)
    if args.json:
        json.dump(result, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
        sys.stdout.flush()
    else:
        print(text)
    return EXIT_OK
