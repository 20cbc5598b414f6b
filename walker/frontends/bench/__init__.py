"""``walker bench``: walker's performance figures, measured side by side in one process.

Absolute times drift from one machine (and one minute) to the next, so every figure is
a median over repeats, and every ratio is taken against a baseline measured in the same
invocation:

=================================  ======================================================
``cart_table_3steps_us``           the CoM solve (x and y) of a three-step horizon
``cart_table_scaling_exponent``    slope of log(time) against log(N), N = 1e3 .. 1e5
``regeneration_ms``                a full three-step regeneration with the multi-body
                                   correction, as the control loop runs it (with its
                                   breakdown), against the seed's 140 ms
``lip_regeneration_ms``            the same walk's three-step regenerations by the
                                   book's LIP generator (uncorrected), beside it
``stairs_regeneration_ms``         the same on ``terrain/stairs_known.toml``: landings
                                   fitted, the correction on the lifted horizon; and
                                   its ratio to ``regeneration_ms``
``closed_loop_rtf``                ``scenarios/forward.toml`` through ``run_scenario``,
                                   logging on: simulated seconds per wall second
``physics_only_rtf``               the same simulated time of ``mj_step`` alone, the
                                   servo targets replayed from a closed-loop run
``env_steps_per_s``                ``walker/HRP2LWalk-v0`` with random actions, against
                                   gymnasium's ``Humanoid-v5``
``peak_rss_mb``                    peak resident memory of ``walker run stroll.toml``
                                   (a child process), and its log bytes per simulated s
=================================  ======================================================

``--quick`` cuts the repeats and runs a 10 s stroll instead of the full minute; the
``notes`` field says so. The benchmark reports; it never fails on a figure.

The package, one module per figure family: :mod:`.planning`, :mod:`.loop`, :mod:`.envs`,
:mod:`.memory` and :mod:`.sweep_speedup`; :mod:`.settings` (repeats, targets),
:mod:`.figures` (all of them in one run), :mod:`.tables` and :mod:`.main` (the command).
"""

from walker.frontends.bench.envs import (
    EnvBench,
    bench_env,
)
from walker.frontends.bench.figures import (
    machine_info,
    run_bench,
    run_robot_bench,
)
from walker.frontends.bench.loop import (
    ClosedLoopBench,
    bench_closed_loop,
)
from walker.frontends.bench.main import (
    main_bench,
)
from walker.frontends.bench.memory import (
    MemoryBench,
    bench_memory,
)
from walker.frontends.bench.planning import (
    RegenerationBench,
    bench_cart_table_3steps,
    bench_cart_table_scaling,
    bench_lip_regeneration,
    bench_regeneration,
)
from walker.frontends.bench.settings import (
    FORWARD,
    FULL,
    HORIZON_STEPS,
    HUMANOID_ID,
    QUICK,
    QUICK_STROLL_S,
    ROBOT_TARGETS,
    SCALING_SIZES,
    SCENARIO_DIR,
    SEED,
    SEED_REGENERATION_MS,
    STROLL,
    TARGETS,
    BenchSettings,
    Target,
)
from walker.frontends.bench.sweep_speedup import (
    SWEEP_BENCH,
    SweepBench,
    bench_sweep_speedup,
)
from walker.frontends.bench.tables import (
    format_robot_table,
    format_table,
)

__all__ = [
    "BenchSettings",
    "ClosedLoopBench",
    "EnvBench",
    "FORWARD",
    "FULL",
    "HORIZON_STEPS",
    "HUMANOID_ID",
    "MemoryBench",
    "QUICK",
    "QUICK_STROLL_S",
    "ROBOT_TARGETS",
    "RegenerationBench",
    "SCALING_SIZES",
    "SCENARIO_DIR",
    "SEED",
    "SEED_REGENERATION_MS",
    "STROLL",
    "SWEEP_BENCH",
    "SweepBench",
    "TARGETS",
    "Target",
    "bench_cart_table_3steps",
    "bench_cart_table_scaling",
    "bench_closed_loop",
    "bench_env",
    "bench_lip_regeneration",
    "bench_memory",
    "bench_regeneration",
    "bench_sweep_speedup",
    "format_robot_table",
    "format_table",
    "machine_info",
    "main_bench",
    "run_bench",
    "run_robot_bench",
]
