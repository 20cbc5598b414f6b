"""What ``walker bench`` measures with: the scenarios, the repeats (:data:`FULL`,
:data:`QUICK`) and each figure's :class:`Target`."""

from __future__ import annotations

import math
import statistics
import sys
from dataclasses import dataclass

from walker.data import scenarios_dir

SCENARIO_DIR = scenarios_dir()
FORWARD = SCENARIO_DIR / "forward.toml"
STROLL = SCENARIO_DIR / "stroll.toml"
STAIRS = SCENARIO_DIR / "terrain" / "stairs_known.toml"
SEED_REGENERATION_MS = 140.0
"""Nishiwaki et al.'s three-step regeneration with multi-body correction (H7, dual
Pentium II 750 MHz), as the book reports it, ms."""
SCALING_SIZES = (1_000, 3_000, 10_000, 30_000, 100_000)
"""Horizon lengths N of the cart-table scaling fit, samples."""
HORIZON_STEPS = 3
SEED = 0
QUICK_STROLL_S = 10.0
HUMANOID_ID = "Humanoid-v5"


@dataclass(frozen=True)
class BenchSettings:
    """How much to repeat each measurement.

    Attributes:
        cart_table_repeats: Solves of the three-step horizon.
        scaling_repeats: Factorizations and solves per size N of the scaling fit.
        regeneration_walks: Forward walks whose three-step regenerations are timed
            (after one untimed warm-up walk).
        closed_loop_repeats: Runs of ``forward.toml`` (logged, and the replay).
        env_steps: Steps of each gymnasium env.
        stroll_duration_s: Simulated time of the stroll run (``None``: the file's).
    """

    cart_table_repeats: int
    scaling_repeats: int
    regeneration_walks: int
    closed_loop_repeats: int
    env_steps: int
    stroll_duration_s: float | None

    def __post_init__(self) -> None:
        for name in (
            "cart_table_repeats", "scaling_repeats", "regeneration_walks",
            "closed_loop_repeats", "env_steps",
        ):  # fmt: skip
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")


FULL = BenchSettings(
    cart_table_repeats=200,
    scaling_repeats=20,
    regeneration_walks=4,
    closed_loop_repeats=3,
    env_steps=500,
    stroll_duration_s=None,
)
QUICK = BenchSettings(
    cart_table_repeats=50,
    scaling_repeats=5,
    regeneration_walks=1,
    closed_loop_repeats=1,
    env_steps=100,
    stroll_duration_s=QUICK_STROLL_S,
)


@dataclass(frozen=True)
class Target:
    """A figure's target, for the table: ``low <= value <= high`` (either may be open)."""

    text: str
    low: float | None = None
    high: float | None = None

    def met(self, value: float | None) -> bool | None:
        """Whether ``value`` meets the target (``None`` when there is no value)."""
        if value is None or not math.isfinite(value):
            return None
        return (self.low is None or value >= self.low) and (self.high is None or value <= self.high)


TARGETS: dict[str, Target] = {
    "cart_table_3steps_us": Target("<= 200", high=200.0),
    "cart_table_scaling_exponent": Target("0.8 .. 1.2", low=0.8, high=1.2),
    "regeneration_ms": Target("< 140 (aim 10)", high=SEED_REGENERATION_MS),
    "stairs_regeneration_ms": Target("< 140", high=SEED_REGENERATION_MS),
    "closed_loop_rtf": Target(">= 10", low=10.0),
    "closed_loop_unlogged_rtf": Target(">= 15", low=15.0),
    "overhead_ratio": Target("<= 5", high=5.0),
    "env_steps_per_s": Target(">= 100", low=100.0),
    "peak_rss_mb": Target("<= 400", high=400.0),
    "sweep_speedup_ratio": Target("<= 0.6 (2 workers / 1)", high=0.6),
}

ROBOT_TARGETS = {
    "regeneration_ms": Target("<= 20 ms (median)", high=20.0),
    "rtf_vs_hrp2l": Target(">= 0.7", low=0.7),
}


def nan_median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan


def progress(message: str) -> None:
    if sys.stderr.isatty():
        print(f"bench: {message}", file=sys.stderr, flush=True)
