"""walker's gymnasium environments, registered when this module is imported.

``import walker.envs`` registers ``walker/Walk-v0`` (any robot) and
``walker/HRP2LWalk-v0``; ``gymnasium.make("walker.envs:walker/Walk-v0")`` imports and
makes in one call. ``import walker`` alone does not import gymnasium.

Example::

    import gymnasium as gym
    import walker.envs  # noqa: F401  (registers the ids)

    env = gym.make("walker/Walk-v0", robot="g1")
"""

from walker.frontends.env import HRP2LWalkEnv
from walker.frontends.env_registration import ENV_ID, WALK_ENV_ID, register_envs

WalkEnv = HRP2LWalkEnv
"""The env under a name that fits any robot (``robot="talos"``)."""

register_envs()

__all__ = ["ENV_ID", "WALK_ENV_ID", "HRP2LWalkEnv", "WalkEnv", "register_envs"]
