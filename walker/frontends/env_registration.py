"""Registers walker's gymnasium environments (called on ``import walker``)."""

from __future__ import annotations

import gymnasium

ENV_ID = "walker/HRP2LWalk-v0"
MAX_EPISODE_STEPS = 1000
"""TimeLimit of ``walker/HRP2LWalk-v0`` in env steps: 100 s at the default 0.1 s period."""


def register_envs() -> None:
    """Register ``walker/HRP2LWalk-v0``; a second call does nothing."""
    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=ENV_ID,
        entry_point="walker.frontends.env:HRP2LWalkEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
