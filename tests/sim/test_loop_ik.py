"""The loop's direct DAQP path gives the velocity that ``mink.solve_ik`` gives."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from walker.control.ik import DAMPING, LoopIk, _se3
from walker.model import SIDES, RobotModel

pytestmark = pytest.mark.sim


def test_direct_daqp_matches_mink_solve_ik(robot: RobotModel) -> None:
    ik = LoopIk(robot, iterations=1)
    assert ik._direct
    rng = np.random.default_rng(7)
    data = ik.configuration.data
    home = ik.configuration.q.copy()
    for _ in range(50):
        q = home.copy()
        q[robot.joint_qpos] += rng.uniform(-0.2, 0.2, len(robot.joint_qpos))
        ik.configuration.update(q)
        pelvis = data.xpos[robot.pelvis_body] + rng.uniform(-0.03, 0.03, 3)
        ik.pelvis_task.set_target(_se3(pelvis, rng.uniform(-0.2, 0.2)))
        for side in SIDES:
            sole = data.site_xpos[robot.sole_site[side]] + rng.uniform(-0.03, 0.03, 3)
            ik.sole_tasks[side].set_target(_se3(sole, rng.uniform(-0.2, 0.2)))
        expected = mink.solve_ik(
            ik.configuration, ik.tasks, 0.005, "daqp", damping=DAMPING, limits=ik.limits
        )
        np.testing.assert_array_equal(ik._solve_daqp(0.005, DAMPING), expected)
