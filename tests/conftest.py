"""Fixtures shared by the unit and the simulation tests."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from walker.model import RobotModel


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    """The default scene, compiled once per test session."""
    from walker.model import RobotModel  # imported here: unit tests need no MuJoCo

    return RobotModel()
