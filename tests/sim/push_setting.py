"""The push table's setting (``scenarios/sweeps/push_table.toml``) as a scenario with
one push: a 0.1 s pelvis push at mid single support of the fourth step of a 0.15 m
walk (the fourth step stands on the left foot), 12 steps, 6.75 s, no fall expected."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from walker.frontends.run import RunResult, run_scenario
from walker.logs.reader import read_log
from walker.model import RobotModel
from walker.scenario import Scenario, parse_scenario


def push_table_scenario(
    name: str,
    description: str,
    force_n: tuple[float, float, float],
    stabilizer: dict[str, bool | float],
) -> Scenario:
    """The push table's walk pushed by ``force_n`` (N, world) for 0.1 s at 3.75 s, with
    the ``[stabilizer]`` switches ``stabilizer``."""
    switches = "\n".join(f"{key} = {str(value).lower()}" for key, value in stabilizer.items())
    fx, fy, fz = force_n
    return parse_scenario(
        f"""
name = "{name}"
description = "{description}"
duration_s = 6.75

[walk]
max_steps = 12

[[command]]
t_s = 0.0
sx_m = 0.15
sy_m = 0.16

[[push]]
body = "pelvis"
force_n = [{fx}, {fy}, {fz}]
t_s = 3.75
duration_s = 0.1

[stabilizer]
{switches}

[expect]
no_fall = true
"""
    )


def run_pushed(
    robot: RobotModel,
    log_path: Path,
    force_n: tuple[float, float, float],
    stabilizer: dict[str, bool | float],
    kind: str,
) -> tuple[RunResult, Any, list[str]]:
    """:func:`push_table_scenario` run and logged: its result, its log read back, and the
    details of the log's ``kind`` events."""
    scenario = push_table_scenario(
        log_path.stem, f"The push table's walk pushed by {force_n} N.", force_n, stabilizer
    )
    result = run_scenario(scenario, robot=robot, log_path=log_path)
    log = read_log(log_path)
    return result, log, [e["detail"] for e in log.events if e["kind"] == kind]
