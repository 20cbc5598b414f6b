"""walker: a MuJoCo testbed for closed-loop ZMP-based biped walking.

``import walker`` is light: it imports neither MuJoCo nor gymnasium. The gymnasium
environments register with ``import walker.envs``.
"""

__version__ = "0.2.0"
"""walker's version, the one place it is written (``pyproject.toml`` reads it)."""
