"""The parallel speedup of a small push sweep on 1 and 2 process workers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

SWEEP_BENCH = """\
description = "walker bench: the parallel speedup of a small push sweep."
seed = 3

[base]
name = "sweep_bench"
description = "Walk forward at 0.1 m a step and take a small forward push."
duration_s = 5.0

[base.walk]
first_swing = "left"

[[base.command]]
t_s = 0.0
sx_m = 0.1

[[base.push]]
body = "pelvis"
force_n = [40.0, 0.0, 0.0]
t_s = 1.7
duration_s = 0.1

[base.expect]
no_fall = true

[[axis]]
key = "stabilizer.enabled"
values = [true, false]

[[axis]]
key = "push[0].impulse_ns"
values = {impulses}
"""
"""A sweep of 5 s cases (stabilizer on/off x impulses) for :func:`bench_sweep_speedup`."""


@dataclass(frozen=True)
class SweepBench:
    """Wall time of one sweep on 1 and on 2 process workers.

    Attributes:
        cases: Cases in the sweep.
        one_worker_s: Sweep wall time with 1 worker, s.
        two_workers_s: The same with 2 workers, s.
    """

    cases: int
    one_worker_s: float
    two_workers_s: float

    @property
    def ratio(self) -> float:
        """Two workers' time over one worker's (0.5 is a perfect speedup)."""
        return self.two_workers_s / self.one_worker_s


def bench_sweep_speedup(cases: int, directory: Path) -> SweepBench:
    """Run the same small sweep (``walker sweep``) on 1 and 2 process workers.

    Args:
        cases: Cases in the sweep (even: stabilizer on and off per impulse).
        directory: Where the sweep file and its outputs go.
    """
    from walker.frontends.sweep import load_sweep, run_sweep

    impulses = [round(1.0 + 0.5 * k, 2) for k in range(cases // 2)]
    path = directory / "sweep_bench.toml"
    path.write_text(SWEEP_BENCH.replace("{impulses}", str(impulses)))
    sweep = load_sweep(path)
    walls = {}
    for workers in (1, 2):
        _, summary = run_sweep(sweep, directory / f"sweep_{workers}", workers=workers,
                               progress=False)  # fmt: skip
        walls[workers] = float(summary["wall_s"])
    return SweepBench(len(sweep.cases), walls[1], walls[2])
