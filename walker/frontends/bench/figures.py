"""Every figure of ``walker bench`` measured in one run, and a robot's beside the HRP-2L's."""

from __future__ import annotations

import datetime
import math
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from walker.frontends.bench.envs import bench_env
from walker.frontends.bench.loop import bench_closed_loop
from walker.frontends.bench.memory import bench_memory, shortened_scenario
from walker.frontends.bench.planning import (
    bench_cart_table_3steps,
    bench_cart_table_scaling,
    bench_lip_regeneration,
    bench_regeneration,
)
from walker.frontends.bench.settings import (
    FORWARD,
    FULL,
    HUMANOID_ID,
    QUICK,
    SEED_REGENERATION_MS,
    STAIRS,
    STROLL,
    progress,
)
from walker.frontends.bench.sweep_speedup import bench_sweep_speedup
from walker.model import RobotModel
from walker.retarget import scenario_for_robot
from walker.scenario import load_scenario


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

    progress("regeneration")
    regen = bench_regeneration(robot, forward, settings.regeneration_walks)
    lip_ms, lip_count = bench_lip_regeneration(robot, forward, settings.regeneration_walks)
    stairs_scenario = load_scenario(STAIRS, robot.body_names)
    stairs = bench_regeneration(
        robot.with_terrain(stairs_scenario.terrain), stairs_scenario, settings.regeneration_walks
    )
    progress("cart-table solve")
    cart_us = bench_cart_table_3steps(regen.first_walking, config, settings.cart_table_repeats)
    exponent, scaling_us = bench_cart_table_scaling(config, settings.scaling_repeats)

    with tempfile.TemporaryDirectory(prefix="walker-bench-") as tmp:
        directory = Path(tmp)
        progress("closed loop (forward.toml)")
        loop = bench_closed_loop(robot, forward, settings.closed_loop_repeats, directory)
        if loop.fell:
            notes.append("the forward run did not complete: its real-time factor is partial")
        progress("gymnasium envs")
        env = bench_env("walker/HRP2LWalk-v0", settings.env_steps)
        humanoid = bench_env(HUMANOID_ID, settings.env_steps)
        progress("memory (stroll.toml, child process)")
        stroll = STROLL
        if settings.stroll_duration_s is not None:
            stroll = shortened_scenario(STROLL, settings.stroll_duration_s, directory)
            notes.append(
                f"quick: stroll shortened to {settings.stroll_duration_s:g} s; "
                f"{settings.env_steps} env steps; fewer repeats"
            )
        memory = bench_memory(stroll, directory)
        progress("sweep speedup (1 and 2 workers)")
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
        "stairs_regeneration_ms": stairs.regeneration_ms,
        "stairs_vs_flat_regeneration": stairs.regeneration_ms / regen.regeneration_ms,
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
            progress(f"{robot_name}: regeneration")
            regen = bench_regeneration(robot, forward, settings.regeneration_walks)
            progress(f"{robot_name}: closed loop (forward.toml)")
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
