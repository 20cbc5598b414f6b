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

from . import ALL, SETTINGS, compare, load, run, save


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.baselines")
    parser.add_argument("scenarios", nargs="*", help="scenario names (default: all)")
    parser.add_argument("--update", action="store_true", help="rewrite baselines.json")
    args = parser.parse_args(argv)
    names = args.scenarios or ALL
    unknown = sorted(set(names) - set(ALL))
    if unknown:
        parser.error(f"unknown scenarios: {', '.join(unknown)}")
    try:
        baselines = load()
    except FileNotFoundError:
        baselines = {}
    bad = 0
    for name in names:
        for setting, stabilizer in SETTINGS.items():
            start = time.perf_counter()
            _, figures = run(name, stabilizer)
            wall = time.perf_counter() - start
            base = baselines.get(name, {}).get(setting)
            failures = compare(figures, base) if base is not None else ["no baseline"]
            status = "ok" if not failures else "; ".join(failures)
            print(f"{name:14s} {setting:3s} {wall:5.1f} s  {status}", flush=True)
            bad += bool(failures)
            if args.update:
                baselines.setdefault(name, {})[setting] = figures
    if args.update:
        save(baselines)
        print("rewrote tests/baselines/baselines.json: review `git diff` and commit it")
        return 0
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
