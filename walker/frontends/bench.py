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
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from walker.control.episode import run_episode
from walker.control.multibody import MultibodyZmp
from walker.control.records import ControlPeriod, EpisodeEnd
from walker.control.simulation import SETTLE_S, LoopSettings, robot_step_limits
from walker.errors import EXIT_OK, WalkerError
from walker.frontends.plan import generation_ms, home_stance, offline_regenerations
from walker.frontends.run import episode_for, run_scenario, simulation_for
from walker.model import RobotModel
from walker.planning import cart_table
from walker.planning.config import WalkConfig
from walker.planning.online import OnlinePlanner
from walker.planning.pattern import Pattern, solve_pattern
from walker.retarget import scenario_for_robot
from walker.robots import find_description
from walker.scenario import Scenario, command_at, load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO_DIR = ROOT / "scenarios"
FORWARD = SCENARIO_DIR / "forward.toml"
STROLL = SCENARIO_DIR / "stroll.toml"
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
    "closed_loop_rtf": Target(">= 10", low=10.0),
    "closed_loop_unlogged_rtf": Target(">= 15", low=15.0),
    "overhead_ratio": Target("<= 5", high=5.0),
    "env_steps_per_s": Target(">= 100", low=100.0),
    "peak_rss_mb": Target("<= 400", high=400.0),
    "sweep_speedup_ratio": Target("<= 0.6 (2 workers / 1)", high=0.6),
}


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan


def _progress(message: str) -> None:
    if sys.stderr.isatty():
        print(f"bench: {message}", file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------ planning


@dataclass(frozen=True)
class RegenerationBench:
    """Timings of the three-step regenerations of a forward walk.

    Attributes:
        regeneration_ms: Median wall time of one regeneration (``Regeneration.total_ms``).
        breakdown_ms: Medians per regeneration of ``cart_table_solve`` (the pattern's
            solve plus the correction solves), ``ik_horizon`` (leg IK along the
            horizon), ``inverse_dynamics`` (``mj_inverse`` per evaluated sample) and
            ``other`` (the rest: schedule, sampling, footsteps). Medians of parts need
            not add up to the median of the whole.
        count: Regenerations timed.
        first_walking: The first three-step pattern planned while walking (for the
            cart-table figure).
    """

    regeneration_ms: float
    breakdown_ms: dict[str, float]
    count: int
    first_walking: Pattern


def bench_regeneration(
    robot: RobotModel, scenario: Scenario, walks: int, loop: LoopSettings | None = None
) -> RegenerationBench:
    """Time the three-step regenerations of ``scenario``'s walk as the loop runs them.

    The planner starts from the home stance with the loop's corrector
    (:meth:`MultibodyZmp.correct_fast` with the :class:`LoopSettings` iterations and
    stride) and regenerates at every touchdown without physics. One walk warms the
    factorization caches untimed; ``walks`` more are timed.

    Args:
        robot: The compiled model.
        scenario: A walking scenario (``forward.toml``).
        walks: Timed walks.
        loop: The loop settings (defaults: :class:`LoopSettings`).

    Returns:
        The medians over all three-step regenerations of the timed walks.

    Raises:
        WalkerError: The walk never plans three steps.
    """
    loop = loop or LoopSettings()
    config = scenario.walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))
    multibody = MultibodyZmp(
        robot, iterations=loop.correction_iterations, stride=loop.correction_stride
    )
    multibody.set_com_height(config.z_c_m)
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    totals: list[float] = []
    parts: dict[str, list[float]] = {
        "cart_table_solve": [], "ik_horizon": [], "inverse_dynamics": [], "other": [],
    }  # fmt: skip
    first_walking: Pattern | None = None
    for walk in range(walks + 1):
        planner = OnlinePlanner(
            config, limits, left, right, com_xy, config.first_swing, config.max_steps,
            corrector=multibody.correct_fast,
        )  # fmt: skip
        before = dict(multibody.timing_ms)
        for regeneration in offline_regenerations(scenario, planner):
            after = dict(multibody.timing_ms)
            pattern = regeneration.pattern
            if walk > 0 and len(pattern.schedule.steps) == HORIZON_STEPS:
                solve = pattern.solve_ms + after["solve"] - before["solve"]
                ik = after["ik"] - before["ik"]
                inverse = after["inverse_dynamics"] - before["inverse_dynamics"]
                totals.append(regeneration.total_ms)
                parts["cart_table_solve"].append(solve)
                parts["ik_horizon"].append(ik)
                parts["inverse_dynamics"].append(inverse)
                parts["other"].append(regeneration.total_ms - solve - ik - inverse)
                if first_walking is None and regeneration.landed is not None:
                    first_walking = pattern
            before = after
    if not totals or first_walking is None:
        raise WalkerError(f"{scenario.path}: the walk never plans {HORIZON_STEPS} steps")
    return RegenerationBench(
        regeneration_ms=_median(totals),
        breakdown_ms={name: _median(values) for name, values in parts.items()},
        count=len(totals),
        first_walking=first_walking,
    )


def bench_lip_regeneration(robot: RobotModel, scenario: Scenario, walks: int) -> tuple[float, int]:
    """Median wall time of a three-step regeneration by the book's LIP generator, ms.

    The same walk as :func:`bench_regeneration` with ``walk.generator = "lip"`` (no
    corrector: the book's generator is uncorrected); only the LIP's own patterns are
    timed (:func:`walker.frontends.plan.generation_ms`), after one untimed walk.

    Returns:
        ``(median_ms, count)``.
    """
    config = dataclasses.replace(scenario.walk, generator="lip").for_model(
        robot.home_com_height_m, -float(robot.model.opt.gravity[2])
    )
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    times: list[float] = []
    for walk in range(walks + 1):
        planner = OnlinePlanner(
            config, limits, left, right, com_xy, config.first_swing, config.max_steps
        )
        timed = generation_ms(offline_regenerations(scenario, planner), "lip")
        if walk > 0:
            times += timed
    return _median(times), len(times)


def bench_cart_table_3steps(pattern: Pattern, config: WalkConfig, repeats: int) -> float:
    """Median time of :func:`solve_pattern` (x and y) on a three-step horizon, µs.

    Args:
        pattern: A three-step pattern planned while walking; its schedule, sampling and
            start state are solved again.
        config: The walk configuration it was planned with.
        repeats: Solves timed.
    """
    com_now, com_next, com_before = pattern.com[0], pattern.com[1], pattern.com_before
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        solve_pattern(pattern.schedule, pattern.sampled, config, com_now, com_next, com_before)
        times.append(time.perf_counter() - start)
    return 1e6 * _median(times)


def bench_cart_table_scaling(
    config: WalkConfig, repeats: int, sizes: tuple[int, ...] = SCALING_SIZES
) -> tuple[float, dict[int, float]]:
    """Slope of log(time) against log(N) of a fresh factorization and solve.

    :func:`cart_table.solve_com` caches its factor by N, so the cache is cleared before
    every timed call: each timing is one ``dgttrf`` plus one ``dgttrs`` on a random
    (N, 2) ZMP (seeded).

    Args:
        config: Supplies the cart height and the sampling period.
        repeats: Timed calls per N.
        sizes: The horizon lengths N.

    Returns:
        ``(exponent, median time in µs by N)``.
    """
    rng = np.random.default_rng(SEED)
    medians: dict[int, float] = {}
    for n in sizes:
        zmp = rng.uniform(-0.1, 0.1, size=(n, 2))
        times = []
        for _ in range(repeats):
            cart_table.factorize.cache_clear()
            start = time.perf_counter()
            cart_table.solve_com(zmp, config.z_c_m, config.dt_s)
            times.append(time.perf_counter() - start)
        medians[n] = 1e6 * _median(times)
    cart_table.factorize.cache_clear()
    slope = np.polyfit(np.log(list(medians)), np.log(list(medians.values())), 1)[0]
    return float(slope), medians


# ------------------------------------------------------------------------------ loop


@dataclass(frozen=True)
class ClosedLoopBench:
    """Real-time factors of the forward walk, all on the same simulated time.

    Attributes:
        closed_loop_rtf: ``run_scenario`` with logging, median over repeats.
        closed_loop_unlogged_rtf: The same loop without logging (the recording run).
        physics_only_rtf: ``mj_step`` alone with the recorded servo targets.
        sim_time_s: Simulated time of one run, s.
        fell: The logged run fell or did not complete.
    """

    closed_loop_rtf: float
    closed_loop_unlogged_rtf: float
    physics_only_rtf: float
    sim_time_s: float
    fell: bool


def _record_ctrl(robot: RobotModel, scenario: Scenario) -> tuple[np.ndarray, float]:
    """Run the loop unlogged and keep ``data.ctrl`` of every control period.

    Returns:
        ``(ctrl of shape (periods, nu), wall time of the loop in s)``.
    """
    sim = simulation_for(scenario, robot)
    episode = episode_for(scenario, sim)
    recorder = _CtrlRecorder(sim.data)
    episode.recorders.append(recorder)
    start = time.perf_counter()
    run_episode(episode, lambda t: command_at(scenario, t), scenario.duration_s)
    wall_s = time.perf_counter() - start
    return np.array(recorder.rows), wall_s


class _CtrlRecorder:
    """Keeps ``data.ctrl`` after every control period (an episode recorder)."""

    def __init__(self, data: mujoco.MjData) -> None:
        self.data = data
        self.rows: list[np.ndarray] = []

    def command(self, t_s: float, command: object) -> None:
        """Nothing to keep."""

    def push(self, t_s: float, push: object) -> None:
        """Nothing to keep."""

    def period(self, record: ControlPeriod) -> None:
        """Keep the servo targets of the period just stepped."""
        self.rows.append(self.data.ctrl.copy())

    def end(self, end: EpisodeEnd) -> None:
        """Nothing to keep."""


def _replay(robot: RobotModel, ctrl: np.ndarray, substeps: int) -> float:
    """Wall time of ``mj_step`` alone over the recorded servo targets, s.

    The state starts at ``home`` and settles as :meth:`WalkingSimulation.reset` does
    (untimed, as in the closed loop), then every period sets ``data.ctrl`` and steps.
    """
    model = robot.model
    data = mujoco.MjData(model)
    robot.reset_home(data)
    mujoco.mj_step(model, data, nstep=int(round(SETTLE_S / model.opt.timestep)))
    start = time.perf_counter()
    for row in ctrl:
        data.ctrl[:] = row
        mujoco.mj_step(model, data, nstep=substeps)
    return time.perf_counter() - start


def bench_closed_loop(
    robot: RobotModel, scenario: Scenario, repeats: int, log_dir: Path
) -> ClosedLoopBench:
    """The forward walk logged, unlogged, and as physics alone.

    Args:
        robot: The compiled model.
        scenario: The scenario (``forward.toml``).
        repeats: Runs of each kind (medians).
        log_dir: Where the logs go (a temporary directory).
    """
    dt_s = scenario.walk.dt_s
    substeps = int(round(dt_s / float(robot.model.opt.timestep)))
    logged, unlogged, physics = [], [], []
    sim_time_s = math.nan
    fell = False
    for i in range(repeats):
        result = run_scenario(scenario, robot=robot, log_path=log_dir / f"forward_{i}.mcap")
        # The last logged state starts the last period: add that period.
        sim_time_s = result.sim_time_s + dt_s
        fell = fell or result.end_reason != "completed"
        logged.append(sim_time_s / result.wall_time_s)
        ctrl, wall_s = _record_ctrl(robot, scenario)
        replay_sim_s = len(ctrl) * dt_s
        unlogged.append(replay_sim_s / wall_s)
        physics.append(replay_sim_s / _replay(robot, ctrl, substeps))
    return ClosedLoopBench(_median(logged), _median(unlogged), _median(physics), sim_time_s, fell)


# ------------------------------------------------------------------------------ envs


@dataclass(frozen=True)
class EnvBench:
    """Steps per wall second of a gymnasium env with random actions.

    Attributes:
        steps_per_s: Env steps per wall second, resets included (NaN if it failed).
        step_sim_s: Simulated time of one env step, s.
        error: Why the env could not be run, else ``None``.
    """

    steps_per_s: float
    step_sim_s: float
    error: str | None = None


def bench_env(env_id: str, steps: int, **kwargs: Any) -> EnvBench:
    """Step ``env_id`` with seeded random actions, resetting at each episode end.

    Any exception (the env is not installed, MuJoCo bindings are missing) is caught
    and reported in :attr:`EnvBench.error`.
    """
    import gymnasium

    try:
        env = gymnasium.make(env_id, **kwargs)
    except Exception as exc:
        return EnvBench(math.nan, math.nan, f"{type(exc).__name__}: {exc}")
    try:
        env.action_space.seed(SEED)
        env.reset(seed=SEED)
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        wall_s = time.perf_counter() - start
        dt = float(getattr(env.unwrapped, "dt", math.nan))
    except Exception as exc:
        return EnvBench(math.nan, math.nan, f"{type(exc).__name__}: {exc}")
    finally:
        env.close()
    return EnvBench(steps / wall_s, dt)


# ------------------------------------------------------------------------------ memory


@dataclass(frozen=True)
class MemoryBench:
    """Peak memory and log size of a logged stroll, run in a child process.

    Attributes:
        peak_rss_mb: Peak resident set size of the child, MiB.
        log_bytes_per_sim_s: Log file size per simulated second, bytes/s.
        sim_time_s: Simulated time of the run, s.
        wall_time_s: Wall time of the child, s.
    """

    peak_rss_mb: float
    log_bytes_per_sim_s: float
    sim_time_s: float
    wall_time_s: float


def _shortened(path: Path, duration_s: float, directory: Path) -> Path:
    """A copy of a scenario file cut to ``duration_s``, without the later commands.

    The file is edited as text (the standard library reads TOML but does not write
    it): the top-level ``duration_s`` is replaced and every ``[[command]]`` or
    ``[[push]]`` table that starts at or after the new end is dropped.
    """
    text = path.read_text(encoding="utf-8")
    text, count = re.subn(
        r"^duration_s\s*=.*$", f"duration_s = {duration_s!r}", text, count=1, flags=re.M
    )
    if count != 1:
        raise WalkerError(f"{path}: no top-level duration_s to shorten")
    # Each table runs from its header to the next header.
    sections = re.split(r"(?m)^(?=\[)", text)
    kept = []
    for section in sections:
        if re.match(r"\[\[(command|push)\]\]", section):
            t_s = tomllib.loads(section.split("\n", 1)[1]).get("t_s", 0.0)
            if t_s >= duration_s:
                continue
        kept.append(section)
    out = directory / path.name
    out.write_text("".join(kept), encoding="utf-8")
    return out


def bench_memory(scenario_path: Path, log_dir: Path) -> MemoryBench:
    """Run ``walker run SCENARIO --json --log LOG`` in a child and read its peak RSS.

    ``RUSAGE_CHILDREN`` holds the largest peak of the waited-for children; this is the
    only child the benchmark starts.

    Raises:
        WalkerError: The child failed with another exit code than 0 or 1 (a failed
            expectation), or printed no result.
    """
    log = log_dir / "stroll.mcap"
    command = [
        sys.executable, "-m", "walker.cli", "run", str(scenario_path), "--json", "--log", str(log),
    ]  # fmt: skip
    start = time.perf_counter()
    child = subprocess.run(command, capture_output=True, text=True, check=False)
    wall_s = time.perf_counter() - start
    if child.returncode not in (0, 1):
        tail = child.stderr.strip().splitlines()[-1:] or ["no output"]
        raise WalkerError(f"walker run {scenario_path.name} exited {child.returncode}: {tail[0]}")
    result = json.loads(child.stdout)
    maxrss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rss_bytes = maxrss if sys.platform == "darwin" else 1024 * maxrss
    sim_time_s = float(result["sim_time_s"])
    return MemoryBench(rss_bytes / 2**20, log.stat().st_size / sim_time_s, sim_time_s, wall_s)


# ------------------------------------------------------------------------------ report


def machine_info() -> dict[str, Any]:
    """The machine and the versions the figures were measured with."""
    return {
        "processor": platform.processor() or platform.machine(),
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    return value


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


def run_bench(quick: bool = False) -> dict[str, Any]:
    """Measure every figure; JSON-ready (NaN as ``None``).

    Args:
        quick: Fewer repeats and a 10 s stroll (:data:`QUICK`), else :data:`FULL`.

    Returns:
        The figures, ``notes``, ``machine`` and the benchmark's own wall time.
    """
    settings = QUICK if quick else FULL
    start = time.perf_counter()
    robot = RobotModel()
    forward = load_scenario(FORWARD, robot.body_names)
    config = forward.walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))
    notes = []

    _progress("regeneration")
    regen = bench_regeneration(robot, forward, settings.regeneration_walks)
    lip_ms, lip_count = bench_lip_regeneration(robot, forward, settings.regeneration_walks)
    _progress("cart-table solve")
    cart_us = bench_cart_table_3steps(regen.first_walking, config, settings.cart_table_repeats)
    exponent, scaling_us = bench_cart_table_scaling(config, settings.scaling_repeats)

    with tempfile.TemporaryDirectory(prefix="walker-bench-") as tmp:
        directory = Path(tmp)
        _progress("closed loop (forward.toml)")
        loop = bench_closed_loop(robot, forward, settings.closed_loop_repeats, directory)
        if loop.fell:
            notes.append("the forward run did not complete: its real-time factor is partial")
        _progress("gymnasium envs")
        env = bench_env("walker/HRP2LWalk-v0", settings.env_steps)
        humanoid = bench_env(HUMANOID_ID, settings.env_steps)
        _progress("memory (stroll.toml, child process)")
        stroll = STROLL
        if settings.stroll_duration_s is not None:
            stroll = _shortened(STROLL, settings.stroll_duration_s, directory)
            notes.append(
                f"quick: stroll shortened to {settings.stroll_duration_s:g} s; "
                f"{settings.env_steps} env steps; fewer repeats"
            )
        memory = bench_memory(stroll, directory)
        _progress("sweep speedup (1 and 2 workers)")
        sweep = bench_sweep_speedup(8 if quick else 16, directory)

    if env.error is not None:
        notes.append(f"walker/HRP2LWalk-v0: {env.error}")
    if humanoid.error is not None:
        notes.append(f"{HUMANOID_ID}: {humanoid.error}")
    out: dict[str, Any] = {
        "quick": quick,
        "cart_table_3steps_us": cart_us,
        "cart_table_scaling_exponent": exponent,
        "cart_table_scaling_us": {str(n): t for n, t in scaling_us.items()},
        "regeneration_ms": regen.regeneration_ms,
        "regeneration_breakdown_ms": regen.breakdown_ms,
        "regeneration_count": regen.count,
        "seed_regeneration_ms": SEED_REGENERATION_MS,
        "regeneration_vs_seed": regen.regeneration_ms / SEED_REGENERATION_MS,
        "lip_regeneration_ms": lip_ms,
        "lip_regeneration_count": lip_count,
        "closed_loop_rtf": loop.closed_loop_rtf,
        "closed_loop_unlogged_rtf": loop.closed_loop_unlogged_rtf,
        "physics_only_rtf": loop.physics_only_rtf,
        "overhead_ratio": loop.physics_only_rtf / loop.closed_loop_rtf,
        "closed_loop_sim_s": loop.sim_time_s,
        "env_steps_per_s": env.steps_per_s,
        "env_step_sim_s": env.step_sim_s,
        "humanoid_steps_per_s": humanoid.steps_per_s,
        "humanoid_step_sim_s": humanoid.step_sim_s,
        "env_vs_humanoid_ratio": env.steps_per_s / humanoid.steps_per_s,
        "humanoid_error": humanoid.error,
        "sweep_cases": sweep.cases,
        "sweep_one_worker_s": sweep.one_worker_s,
        "sweep_two_workers_s": sweep.two_workers_s,
        "sweep_speedup_ratio": sweep.ratio,
        "peak_rss_mb": memory.peak_rss_mb,
        "log_bytes_per_sim_s": memory.log_bytes_per_sim_s,
        "stroll_sim_s": memory.sim_time_s,
        "notes": "; ".join(notes),
        "machine": machine_info(),
        "bench_wall_s": time.perf_counter() - start,
    }
    return _finite(out)


def _format(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.0f}"
    return str(value)


def format_table(result: dict[str, Any]) -> str:
    """The figures as a text table, each beside its target."""
    breakdown = result["regeneration_breakdown_ms"]
    rows = [("figure", "value", "target", "")]
    names = [
        "cart_table_3steps_us", "cart_table_scaling_exponent", "regeneration_ms",
        "regeneration_vs_seed", "lip_regeneration_ms", "closed_loop_rtf",
        "closed_loop_unlogged_rtf", "physics_only_rtf", "overhead_ratio", "env_steps_per_s",
        "humanoid_steps_per_s", "env_vs_humanoid_ratio", "sweep_speedup_ratio", "peak_rss_mb",
        "log_bytes_per_sim_s",
    ]  # fmt: skip
    for name in names:
        target = TARGETS.get(name)
        met = target.met(result[name]) if target is not None else None
        mark = {True: "ok", False: "MISSED", None: ""}[met]
        rows.append((name, _format(result[name]), target.text if target else "", mark))
        if name == "regeneration_ms":
            for part, value in breakdown.items():
                rows.append((f"  {part}", _format(value), "", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    m = result["machine"]
    lines.append(
        f"{m['date_utc']}  {m['processor']}, {m['cpu_count']} CPUs, {m['platform']}, "
        f"Python {m['python']}, MuJoCo {m['mujoco']}  ({result['bench_wall_s']:.0f} s)"
    )
    if result["notes"]:
        lines.append(f"notes: {result['notes']}")
    return "\n".join(lines)


def run_robot_bench(name: str, quick: bool = False) -> dict[str, Any]:
    """The robot's own figures beside the HRP-2L's, measured in the same run.

    ``scenarios/forward.toml`` mapped onto the robot (:mod:`walker.retarget`): its
    median three-step regeneration as the loop runs it, with the breakdown, and the
    closed loop's real-time factor, each beside the HRP-2L's and as a ratio.

    Args:
        name: The robot (``--robot``).
        quick: Fewer repeats.
    """
    settings = QUICK if quick else FULL
    start = time.perf_counter()
    reference_name = "hrp2l"
    figures: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix="walker-bench-") as tmp:
        for robot_name in dict.fromkeys((name, reference_name)):
            robot = RobotModel(robot=robot_name)
            forward = scenario_for_robot(load_scenario(FORWARD), robot)
            _progress(f"{robot_name}: regeneration")
            regen = bench_regeneration(robot, forward, settings.regeneration_walks)
            _progress(f"{robot_name}: closed loop (forward.toml)")
            directory = Path(tmp) / robot_name
            directory.mkdir()
            loop = bench_closed_loop(robot, forward, settings.closed_loop_repeats, directory)
            figures[robot_name] = {
                "mass_kg": robot.total_mass_kg,
                "closed_form_leg_ik": robot.leg is not None,
                "regeneration_ms": regen.regeneration_ms,
                "regeneration_breakdown_ms": regen.breakdown_ms,
                "regeneration_count": regen.count,
                "closed_loop_rtf": loop.closed_loop_rtf,
                "closed_loop_fell": loop.fell,
            }
    mine, reference = figures[name], figures[reference_name]
    out = {
        "robot": name,
        **mine,
        "hrp2l_regeneration_ms": reference["regeneration_ms"],
        "hrp2l_closed_loop_rtf": reference["closed_loop_rtf"],
        "rtf_vs_hrp2l": mine["closed_loop_rtf"] / reference["closed_loop_rtf"],
        "quick": quick,
        "machine": machine_info(),
        "bench_wall_s": time.perf_counter() - start,
    }
    return _finite(out)


ROBOT_TARGETS = {
    "regeneration_ms": Target("<= 20 ms (median)", high=20.0),
    "rtf_vs_hrp2l": Target(">= 0.7", low=0.7),
}


def format_robot_table(result: dict[str, Any]) -> str:
    """:func:`run_robot_bench`'s figures as a text table."""
    rows = [("figure", "value", "target", "")]
    for name in ("mass_kg", "regeneration_ms", "hrp2l_regeneration_ms", "closed_loop_rtf",
                 "hrp2l_closed_loop_rtf", "rtf_vs_hrp2l"):  # fmt: skip
        target = ROBOT_TARGETS.get(name)
        met = target.met(result[name]) if target is not None else None
        mark = {True: "ok", False: "MISSED", None: ""}[met]
        rows.append((name, _format(result[name]), target.text if target else "", mark))
        if name == "regeneration_ms":
            for part, value in result["regeneration_breakdown_ms"].items():
                rows.append((f"  {part}", _format(value), "", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [f"robot: {result['robot']}"]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    m = result["machine"]
    lines.append(
        f"{m['date_utc']}  {m['processor']}, {m['cpu_count']} CPUs, Python {m['python']}, "
        f"MuJoCo {m['mujoco']}  ({result['bench_wall_s']:.0f} s)"
    )
    return "\n".join(lines)


def main_bench(args: argparse.Namespace) -> int:
    """``walker bench [--json] [--quick] [--robot NAME]``: print the figures; exit 0."""
    robot = getattr(args, "robot", None)
    if robot is not None and robot != "hrp2l":
        find_description(robot)  # an unknown name: one line listing the robots
        result = run_robot_bench(robot, quick=bool(args.quick))
        text = format_robot_table(result)
    else:
        result = run_bench(quick=bool(args.quick))
        text = format_table(result)
    if args.json:
        json.dump(result, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
        sys.stdout.flush()
    else:
        print(text)
    return EXIT_OK
