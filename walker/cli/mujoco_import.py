"""Importing MuJoCo late, after ``MUJOCO_GL`` is chosen, with a one-line error."""

from __future__ import annotations

import os
import sys

from walker.errors import WalkerError


def default_gl_for_video() -> None:
    """Offscreen rendering on a headless Linux machine: EGL unless told otherwise.

    MuJoCo reads ``MUJOCO_GL`` when it is imported, so this runs before any import of
    it. Set ``MUJOCO_GL=osmesa`` for software rendering where EGL is missing.
    """
    if sys.platform.startswith("linux") and not os.environ.get("MUJOCO_GL"):
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ["MUJOCO_GL"] = "egl"


def import_mujoco() -> None:
    """Import MuJoCo, turning a broken ``MUJOCO_GL`` backend into a one-line error.

    MuJoCo loads its GL backend on import: ``MUJOCO_GL=osmesa`` without libOSMesa, for
    example, fails inside PyOpenGL before any walker code runs.
    """
    try:
        import mujoco  # noqa: F401
    except Exception as exc:
        gl = os.environ.get("MUJOCO_GL")
        backend = f" with MUJOCO_GL={gl}" if gl else ""
        raise WalkerError(f"cannot import MuJoCo{backend}: {type(exc).__name__}: {exc}") from exc
