"""One case run in a worker, into its row: the row's columns, the worker's robot,
whether a row survived, and a failed row in one line."""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from walker.frontends.results import json_number

METRIC_COLUMNS = (
    "sim_time_s", "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm",
    "ft_zmp_rms_mm", "distance_m", "distance_planned_m", "distance_error_ratio",
    "max_step_offset_m", "ik_error_max_mm", "regeneration_ms_median", "wall_time_s",
    "case_wall_s", "foot_contacts", "ik_extra_iterations", "retimed_steps",
    "held_touchdowns", "ik_failed_solves", "waited_touchdowns",
)  # fmt: skip
"""Float columns of a row (NaN where a case gave nothing to measure)."""
TIMING_COLUMNS = ("wall_time_s", "case_wall_s", "regeneration_ms_median", "log")
"""Columns that differ between two runs of the same case (everything else is equal)."""


_ROBOTS: dict[tuple[str | None, str | None], Any] = {}


def worker_robot(model: str | None, name: str | None = None) -> Any:
    """The worker's robot (``name``, default the HRP-2L), compiled once per process."""
    key = (model, name)
    if key not in _ROBOTS:
        from walker.model import RobotModel

        _ROBOTS[key] = RobotModel(model, robot=name)
    return _ROBOTS[key]


def run_case(task: dict[str, Any]) -> dict[str, Any]:
    """Run one case; any exception becomes the row's ``error`` (the sweep goes on)."""
    from walker.frontends.run import run_scenario
    from walker.retarget import scenario_for_robot
    from walker.scenario import parse_scenario

    start = time.perf_counter()
    row: dict[str, Any] = {"case": task["index"], "seed": task["seed"], **task["params"]}
    log = task["log"]
    tmp = None
    try:
        scenario = parse_scenario(task["text"], f"{task['sweep']} case {task['index']}")
        robot = worker_robot(task["model"], task.get("robot") or scenario.robot)
        scenario = scenario_for_robot(scenario, robot)
        if log is None:
            # In the sweep's own temporary directory, which it removes at the end: a
            # worker killed before it could remove its file leaves nothing behind.
            fd, tmp = tempfile.mkstemp(suffix=".mcap", prefix="case-", dir=task["tmp_dir"])
            os.close(fd)
        result = run_scenario(scenario, robot=robot, log_path=log or tmp).as_dict()
        failed = [e["name"] for e in result["expectations"] if not e["passed"]]
        row |= {k: result[k] for k in ("passed", "fell", "end_reason", "steps", "stabilizer",
                                       "stabilizer_kind", "robot")}  # fmt: skip
        row |= {k: result.get(k) for k in METRIC_COLUMNS}
        row |= {
            "failed_expectations": ",".join(failed),
            "warnings": json.dumps(result["warnings"], sort_keys=True),
            "log": log,
            "error": None,
        }
    except Exception as exc:
        message = " ".join(str(exc).split()) or type(exc).__name__
        row |= {"passed": False, "fell": None, "end_reason": "error", "log": log,
                "error": f"{type(exc).__name__}: {message}"}  # fmt: skip
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
    row["case_wall_s"] = time.perf_counter() - start
    return {k: json_number(v) for k, v in row.items()}


def survived(row: dict[str, Any]) -> bool:
    return row.get("end_reason") == "completed" and not row.get("fell") and not row.get("error")


def failure_line(row: dict[str, Any]) -> str:
    params = ", ".join(f"{k}={row[k]}" for k in row if k not in _ROW_FIXED)
    head = f"case {row['case']} (seed {row['seed']}{', ' + params if params else ''})"
    if row.get("error"):
        return f"{head}: error: {row['error']}"
    what = row.get("failed_expectations") or ""
    t = row.get("sim_time_s")
    at = f" at {t:.2f} s" if t is not None else ""
    return f"{head}: {row.get('end_reason')}{at}" + (f", failed {what}" if what else "")


_ROW_FIXED = frozenset(
    ("case", "seed", "passed", "fell", "end_reason", "steps", "stabilizer",
     "stabilizer_kind", "robot", "failed_expectations", "warnings", "log", "error", *METRIC_COLUMNS)
)  # fmt: skip
