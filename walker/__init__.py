"""walker: a MuJoCo testbed for closed-loop ZMP-based biped walking."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("walker")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

from walker.frontends.env_registration import register_envs  # noqa: E402

register_envs()
