"""``python -m tests.baselines [--update] [SCENARIO ...]``: compare runs with the baselines.

Without ``--update`` it runs the scenarios (all shipped ones when none are named), on
and off, and prints the figures out of tolerance. With ``--update`` it rewrites
``tests/baselines/baselines.json`` with the fresh figures (``make baselines``); review
the diff and commit it.
"""

from __future__ import annotations

import argparse
import sys
import time

from . import ALL, ROBOTS, SETTINGS, baselines_path, compare, load, run, save


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.baselines")
    parser.add_argument("scenarios", nargs="*", help="scenario names (default: all)")
    parser.add_argument("--update", action="store_true", help="rewrite baselines.json")
    parser.add_argument("--robot", choices=(*ROBOTS, "all"), default="hrp2l",
                        help="the robot (default hrp2l; all: every robot)")  # fmt: skip
    args = parser.parse_args(argv)
    names = args.scenarios or ALL
    unknown = sorted(set(names) - set(ALL))
    if unknown:
        parser.error(f"unknown scenarios: {', '.join(unknown)}")
    robots = ROBOTS if args.robot == "all" else (args.robot,)
    bad = 0
    for robot in robots:
        try:
            baselines = load(robot)
        except FileNotFoundError:
            baselines = {}
        for name in names:
            for setting, stabilizer in SETTINGS.items():
                start = time.perf_counter()
                _, figures = run(name, stabilizer, robot_name=robot)
                wall = time.perf_counter() - start
                base = baselines.get(name, {}).get(setting)
                failures = compare(figures, base) if base is not None else ["no baseline"]
                status = "ok" if not failures else "; ".join(failures)
                print(f"{robot:6s} {name:16s} {setting:3s} {wall:5.1f} s  {status}", flush=True)
                bad += bool(failures)
                if args.update:
                    baselines.setdefault(name, {})[setting] = figures
        if args.update:
            save(baselines, robot)
            print(f"rewrote {baselines_path(robot).name}: review `git diff` and commit it")
    return 0 if args.update or not bad else 1


if __name__ == "__main__":
    sys.exit(main())
