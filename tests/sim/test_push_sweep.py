"""The push sweep behind the README's push table: a small push is survived, a huge one is not."""

from __future__ import annotations

import pytest

from walker.frontends.push_sweep import survives

pytestmark = pytest.mark.sim


def test_small_push_is_survived_and_huge_push_topples(robot) -> None:
    assert survives(robot, "lateral_walking-y", True, 6.0)
    assert not survives(robot, "lateral_walking-y", True, 120.0)
