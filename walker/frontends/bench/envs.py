"""Steps per second of a gymnasium env with random actions."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from walker.frontends.bench.settings import SEED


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

    from walker.frontends.env_registration import register_envs

    register_envs()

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
