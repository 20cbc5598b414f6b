"""Baseline figures of every shipped scenario, closed and open loop, and their tolerances.

``baselines.json`` (next to this file) holds, per scenario and per stabilizer setting
(``"on"``, ``"off"``), the figures of :data:`FIGURES` for the HRP-2L;
``baselines_<robot>.json`` the same for each other robot (the scenarios mapped onto it,
:mod:`walker.retarget`). ``make baselines``
(``python -m tests.baselines --update``) reruns every scenario and rewrites the file, so
that ``git diff`` shows what a change did to the physics; ``tests/sim/test_baselines.py``
checks each figure of a fresh run against it with :func:`compare`.

Runs are cached per process (:func:`run`), so that the expectation checks of
``test_scenarios.py`` and the baseline checks reuse one simulation per scenario and
stabilizer setting.

Tolerances (:func:`compare`):

* errors (``zmp_error_rms_mm``, ``zmp_error_max_mm``, ``ft_zmp_rms_mm``): an upper bound,
  ``value <= max(1.3 * base, base + 2 mm)``; getting better never fails (rewrite the
  baselines to tighten them);
* margin (``zmp_margin_min_mm``): a lower bound, ``value >= base - max(0.3 |base|, 2 mm)``;
* ``distance_m``: within 5 % of the baseline either way (``|value - base| <= 0.05 |base|``,
  at least 5 mm so that standing scenarios do not fail on sub-millimetre drift);
* ``heading_deg`` (final pelvis yaw, unwrapped over the run, from the log's pelvis
  quaternion; ``RunResult`` has no heading): within ``max(5 % of |base|, 3 deg)``;
* ``fell`` and ``end_reason``: equal.

A NaN figure (nothing to measure, e.g. an open-loop run that fell before the first
sample with a foot down) must stay NaN, and a finite one finite.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from walker.frontends.run import RunResult
    from walker.model import RobotModel

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
BASELINES = Path(__file__).resolve().parent / "baselines.json"
ALL = sorted(p.stem for p in SCENARIOS.glob("*.toml"))
LONG = ("stroll",)
"""Scenarios too long for the default test run (their checks are marked soak)."""
SHORT = [name for name in ALL if name not in LONG]
SETTINGS = {"on": True, "off": False}
ROBOTS = ("hrp2l", "talos", "g1")
OTHER_ROBOTS = ROBOTS[1:]
ROBOT_DEFAULT_SET = ("forward", "turn", "joystick", "push_swing_side")
"""What the default suite runs on every robot besides the HRP-2L; ``make test-robots``
runs every scenario on every robot."""

ERRORS = ("zmp_error_rms_mm", "zmp_error_max_mm", "ft_zmp_rms_mm")
MARGINS = ("zmp_margin_min_mm",)
FIGURES = (*ERRORS, *MARGINS, "distance_m", "heading_deg", "fell", "end_reason")

ERROR_RATIO = 1.3
ERROR_SLACK_MM = 2.0
MARGIN_RATIO = 0.3
MARGIN_SLACK_MM = 2.0
DISTANCE_RATIO = 0.05
DISTANCE_SLACK_M = 0.005
HEADING_RATIO = 0.05
HEADING_SLACK_DEG = 3.0

_RUNS: dict[tuple[str, str, bool], tuple[RunResult, dict[str, Any]]] = {}
_ROBOT_MODELS: dict[str, RobotModel] = {}
_LOG_DIR: tempfile.TemporaryDirectory[str] | None = None


def heading_deg(log_path: str | Path) -> float:
    """Final pelvis yaw of a run, deg, unwrapped over the logged states."""
    from walker.logs.reader import read_log

    states = read_log(log_path).states
    if not states:
        return math.nan
    q = np.array([s["pelvis"]["quat_wxyz"] for s in states])
    w, x, y, z = q.T
    yaw = np.unwrap(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
    return math.degrees(float(yaw[-1]))


def figures_of(result: RunResult) -> dict[str, Any]:
    """The baseline figures of one run."""
    out: dict[str, Any] = {name: float(getattr(result, name)) for name in (*ERRORS, *MARGINS)}
    out["distance_m"] = float(result.distance_m)
    out["heading_deg"] = heading_deg(result.log)
    out["fell"] = bool(result.fell)
    out["end_reason"] = str(result.end_reason)
    return out


def baselines_path(robot_name: str = "hrp2l") -> Path:
    """The baselines file of a robot."""
    if robot_name == "hrp2l":
        return BASELINES
    return BASELINES.with_name(f"baselines_{robot_name}.json")


def robot_model(robot_name: str) -> RobotModel:
    """A robot's model, built once per process."""
    if robot_name not in _ROBOT_MODELS:
        from walker.model import RobotModel

        _ROBOT_MODELS[robot_name] = RobotModel(robot=robot_name)
    return _ROBOT_MODELS[robot_name]


def run(
    name: str, stabilizer: bool, robot: RobotModel | None = None, robot_name: str = "hrp2l"
) -> tuple[RunResult, dict]:
    """Run a scenario once per process (cached) and return its result and figures.

    Args:
        name: The scenario.
        stabilizer: Closed or open loop.
        robot: The HRP-2L's model when the caller has one (the session fixture).
        robot_name: The robot; the scenario is mapped onto it.
    """
    global _LOG_DIR
    key = (robot_name, name, stabilizer)
    if key not in _RUNS:
        from walker.frontends.run import run_scenario
        from walker.retarget import scenario_for_robot
        from walker.scenario import load_scenario

        if robot is None or robot.name != robot_name:
            robot = robot_model(robot_name)
        if _LOG_DIR is None:
            _LOG_DIR = tempfile.TemporaryDirectory(prefix="walker-baselines-")
        scenario = scenario_for_robot(load_scenario(SCENARIOS / f"{name}.toml"), robot)
        setting = "on" if stabilizer else "off"
        log = Path(_LOG_DIR.name) / f"{robot_name}-{name}-{setting}.mcap"
        result = run_scenario(scenario, robot=robot, log_path=log, stabilizer=stabilizer)
        _RUNS[key] = (result, figures_of(result))
    return _RUNS[key]


def load(robot_name: str = "hrp2l") -> dict[str, dict[str, dict[str, Any]]]:
    """The committed baselines: ``{scenario: {"on"|"off": {figure: value}}}`` (NaN for null)."""
    data = json.loads(baselines_path(robot_name).read_text())
    return {
        name: {
            setting: {k: (math.nan if v is None else v) for k, v in figs.items()}
            for setting, figs in settings.items()
        }
        for name, settings in data.items()
        if not name.startswith("_")
    }


def _json_value(v: Any) -> Any:
    if isinstance(v, float):
        return None if not math.isfinite(v) else round(v, 3)
    return v


def stamp() -> dict[str, str]:
    """What the figures were measured with: versions, machine, and the commit (the tree
    measured is that commit plus the change being recorded)."""
    import importlib.metadata
    import platform
    import subprocess

    from tests.state_hashes import fingerprint

    here = fingerprint()
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
            check=True, timeout=10,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    return {
        "walker": importlib.metadata.version("walker"),
        "mujoco": here["mujoco"],
        "mink": here["mink"],
        "numpy": here["numpy"],
        "python": platform.python_version(),
        "cpu": here["cpu"],
        "commit": commit,
    }


def load_stamp(robot_name: str = "hrp2l") -> dict[str, str]:
    """The ``_stamp`` of a robot's baselines file (empty for a file written before)."""
    return dict(json.loads(baselines_path(robot_name).read_text()).get("_stamp", {}))


def save(baselines: dict[str, dict[str, dict[str, Any]]], robot_name: str = "hrp2l") -> None:
    """Write the baselines file (sorted keys, values rounded to 0.001, NaN as null)."""
    out: dict[str, Any] = {
        "_note": "Rewritten by `make baselines`; checked by test_baselines.py.",
        "_stamp": stamp(),
    }
    for name in sorted(baselines):
        out[name] = {
            setting: {k: _json_value(baselines[name][setting][k]) for k in FIGURES}
            for setting in sorted(baselines[name])
        }
    baselines_path(robot_name).write_text(json.dumps(out, indent=2) + "\n")


def compare(figures: dict[str, Any], base: dict[str, Any]) -> list[str]:
    """What of a run's figures is out of tolerance of its baseline (empty when none)."""
    failures = []

    def finite_mismatch(key: str, value: float, ref: float) -> bool:
        if math.isfinite(value) != math.isfinite(ref):
            failures.append(f"{key}={value} but baseline {ref}")
            return True
        return not math.isfinite(ref)  # both NaN: nothing more to check

    for key in ERRORS:
        value, ref = figures[key], base[key]
        if finite_mismatch(key, value, ref):
            continue
        limit = max(ERROR_RATIO * ref, ref + ERROR_SLACK_MM)
        if value > limit:
            failures.append(f"{key}={value:.2f} > {limit:.2f} (baseline {ref:.2f})")
    for key in MARGINS:
        value, ref = figures[key], base[key]
        if finite_mismatch(key, value, ref):
            continue
        limit = ref - max(MARGIN_RATIO * abs(ref), MARGIN_SLACK_MM)
        if value < limit:
            failures.append(f"{key}={value:.2f} < {limit:.2f} (baseline {ref:.2f})")
    for key, ratio, slack in (
        ("distance_m", DISTANCE_RATIO, DISTANCE_SLACK_M),
        ("heading_deg", HEADING_RATIO, HEADING_SLACK_DEG),
    ):
        value, ref = figures[key], base[key]
        if finite_mismatch(key, value, ref):
            continue
        tol = max(ratio * abs(ref), slack)
        if abs(value - ref) > tol:
            failures.append(f"{key}={value:.3f} not within {tol:.3f} of baseline {ref:.3f}")
    for key in ("fell", "end_reason"):
        if figures[key] != base[key]:
            failures.append(f"{key}={figures[key]!r} but baseline {base[key]!r}")
    return failures
