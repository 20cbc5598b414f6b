"""Registers walker's gymnasium environments (called on ``import walker.envs``)."""

from __future__ import annotations

import gymnasium

ENV_ID = "walker/HRP2LWalk-v0"
WALK_ENV_ID = "walker/Walk-v0"
"""Any robot: ``gym.make("walker/Walk-v0", robot="talos")``."""
MAX_EPISODE_STEPS = 1000
"""TimeLimit of ``walker/HRP2LWalk-v0`` in env steps: 100 s at the default 0.1 s period."""


def register_envs() -> None:
    """Register ``walker/HRP2LWalk-v0`` and ``walker/Walk-v0``; a second call does nothing."""
    for env_id in (ENV_ID, WALK_ENV_ID):
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="walker.frontends.env:HRP2LWalkEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )
