"""Fixtures shared by the unit and the simulation tests."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

# MuJoCo picks its GL backend when it is first imported: without a display, offscreen
# rendering needs EGL (Mesa's software renderer on a CPU-only machine). Set it before
# anything imports mujoco, so that no rendering test depends on the caller's shell.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

if TYPE_CHECKING:
    from walker.model import RobotModel


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    """The default scene, compiled once per test session."""
    from walker.model import RobotModel  # imported here: unit tests need no MuJoCo

    return RobotModel()
