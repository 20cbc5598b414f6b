"""walker: a MuJoCo testbed for closed-loop ZMP-based biped walking.

``import walker`` is light: it imports neither MuJoCo nor gymnasium. The gymnasium
environments register with ``import walker.envs``.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("walker")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
