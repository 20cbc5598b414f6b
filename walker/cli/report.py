"""``walker report LOG``: a run's metrics (and a figure), recomputed from its log."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from walker.cli.output import expectation_rows, format_value, print_json, table
from walker.errors import EXIT_FAILED, EXIT_OK


def cmd_report(args: argparse.Namespace) -> int:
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
    metrics["damage"] = log.damage
    if args.plot is not None:
        metrics["plot"] = str(plot_report(log, args.plot))
    # A damaged log (bytes that do not decode before its end) is reported up to the
    # damage, said in one line on stderr, and exits 1: the figures are partial.
    code = EXIT_FAILED if log.damage else EXIT_OK
    if args.json:
        print_json(metrics)
    else:
        print(_report_summary(metrics))
    if log.damage:
        print(
            f"walker: {args.log}: damaged {log.damage}; reported the {len(log.states)} states "
            "before it",
            file=sys.stderr,
        )
    return code


def _report_summary(metrics: dict[str, Any]) -> str:
    verdict = {True: "PASSED", False: "FAILED", None: "no expectations in the log"}
    # The first line names the log (as it always has: scripts read it), the second the
    # scenario's verdict, checked again from the log.
    head = f"{metrics['log']}{' (truncated)' if metrics['truncated'] else ''}"
    if metrics.get("damage"):
        head = f"{metrics['log']} (damaged {metrics['damage']}: read up to the damage)"
    verdict_line = (
        f"{metrics['scenario']}: {verdict[metrics['passed']]} (end: {metrics['end_reason']}, "
        f"{format_value(metrics['sim_time_s'])} s simulated)"
    )
    rows = expectation_rows(metrics["expectations"])
    skip = (
        "log",
        "plot",
        "truncated",
        "damage",
        "scenario",
        "passed",
        "expectations",
        "end_reason",
    )
    rows += [(k, format_value(v), "", "") for k, v in metrics.items() if k not in skip]
    lines = [head, verdict_line, table(rows)]
    if "plot" in metrics:
        lines.append(f"plot: {metrics['plot']}")
    return "\n".join(lines)
