"""``walker bench --quick --json`` reports every figure, each a finite number.

The benchmark reports; a test does not time. This runs the quick benchmark once in a
subprocess (well under a minute) and checks only that the figures are all there.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
BENCH_TIMEOUT_S = 300.0

FIGURES = (
    "cart_table_3steps_us", "cart_table_scaling_exponent", "regeneration_ms",
    "seed_regeneration_ms", "regeneration_vs_seed", "closed_loop_rtf",
    "closed_loop_unlogged_rtf", "physics_only_rtf", "overhead_ratio", "env_steps_per_s",
    "peak_rss_mb", "log_bytes_per_sim_s", "bench_wall_s", "lip_regeneration_ms",
    "sweep_one_worker_s", "sweep_two_workers_s", "sweep_speedup_ratio",
    "stairs_regeneration_ms", "stairs_vs_flat_regeneration",
)  # fmt: skip
BREAKDOWN = ("cart_table_solve", "ik_horizon", "inverse_dynamics", "other")
HUMANOID_FIGURES = ("humanoid_steps_per_s", "env_vs_humanoid_ratio")
MACHINE = ("processor", "platform", "cpu_count", "python", "mujoco", "date_utc")


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


@pytest.fixture(scope="module")
def bench() -> dict[str, Any]:
    proc = subprocess.run(
        [sys.executable, "-m", "walker.cli", "bench", "--quick", "--json"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=BENCH_TIMEOUT_S,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1, "--json prints exactly one JSON object"
    result: dict[str, Any] = json.loads(lines[0])
    return result


def test_figures_are_finite(bench: dict[str, Any]) -> None:
    for name in FIGURES:
        assert name in bench, name
        assert _finite(bench[name]), f"{name} = {bench[name]!r}"


def test_regeneration_breakdown_is_finite(bench: dict[str, Any]) -> None:
    breakdown = bench["regeneration_breakdown_ms"]
    assert set(breakdown) == set(BREAKDOWN)
    for name in BREAKDOWN:
        assert _finite(breakdown[name]), f"{name} = {breakdown[name]!r}"


def test_humanoid_baseline_is_finite_or_explained(bench: dict[str, Any]) -> None:
    for name in HUMANOID_FIGURES:
        assert name in bench, name
        if bench["humanoid_error"] is None:
            assert _finite(bench[name]), f"{name} = {bench[name]!r}"
        else:
            assert bench[name] is None


def test_quick_run_is_noted_and_machine_described(bench: dict[str, Any]) -> None:
    assert bench["quick"] is True
    assert "quick" in bench["notes"]
    for name in MACHINE:
        assert bench["machine"][name], name
