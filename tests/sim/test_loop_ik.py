"""The loop's direct DAQP path gives the velocity that ``mink.solve_ik`` gives."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest

from walker.control.ik import DAMPING, SWING_ORIENTATION_COST, LoopIk, _se3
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


def test_the_ik_iterates_again_until_it_holds_a_far_target(robot: RobotModel) -> None:
    """A swing target 15 cm and 17 deg away in one period: one warm-started iteration is
    tens of millimetres off; the extra iterations bring it under 5 mm."""
    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    pelvis = data.xpos[robot.pelvis_body].copy()
    soles = {s: np.array([*data.site_xpos[robot.sole_site[s]], 0.0]) for s in SIDES}
    soles["left"] = soles["left"] + np.array([0.15, 0.0, 0.08, 0.3])
    errors = {}
    for extra in (0, 8):
        ik = LoopIk(robot, iterations=1, max_extra_iterations=extra)
        ik.reset(data.qpos)
        result = ik.solve(pelvis, 0.0, soles, 0.005)
        errors[extra] = result.error_m
        assert result.iterations == 1 + ik.extra_iterations
    assert errors[0] > 0.02  # one iteration loses the target
    assert errors[8] < 0.005  # held within 5 mm


def test_an_unreachable_swing_orientation_stays_in_the_swing_sole(robot: RobotModel) -> None:
    """The left sole lifted 0.25 m and pitched toe-up by 0.5 rad: the ankle stops at its
    75 degree limit and the sole cannot be laid as asked. With every task weighed alike
    the least squares moves the pelvis 25 mm off its target to make up for it; with
    the swing sole's orientation softer (the default) the pelvis stays within 5 mm."""
    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    pelvis = data.xpos[robot.pelvis_body].copy()
    soles = {s: np.array([*data.site_xpos[robot.sole_site[s]], 0.0, 0.0, 0.0]) for s in SIDES}
    soles["left"] = soles["left"] + np.array([0.05, 0.0, 0.25, 0.0, 0.0, -0.5])
    off_mm = {}
    for cost in (1.0, SWING_ORIENTATION_COST):
        ik = LoopIk(robot, iterations=1, swing_orientation_cost=cost)
        ik.reset(data.qpos)
        ik.set_support({"left": False, "right": True})
        for _ in range(200):  # converged
            ik.solve(pelvis, 0.0, soles, 0.005)
        d = ik.configuration.data
        ankle = ik.configuration.q[robot.joint_qpos][robot.ankle_index["left"][0]]
        assert ankle == pytest.approx(np.radians(-75.0), abs=1e-3)  # at its limit
        off_mm[cost] = 1e3 * float(np.linalg.norm(d.xpos[robot.pelvis_body] - pelvis))
        sole = d.site_xpos[robot.sole_site["right"]]
        assert np.linalg.norm(sole - soles["right"][:3]) < 1e-4  # the support holds
    assert off_mm[1.0] > 15.0 and off_mm[SWING_ORIENTATION_COST] < 5.0, off_mm


def test_a_failed_qp_keeps_the_last_solution_and_is_counted(
    robot: RobotModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    """DAQP giving up (exit flag <= 0) does not end the run: that iteration keeps the
    configuration as it was, the next ones solve again, and the failure is counted."""
    import walker.control.ik as ik_module

    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    pelvis = data.xpos[robot.pelvis_body].copy()
    soles = {s: np.array([*data.site_xpos[robot.sole_site[s]], 0.0]) for s in SIDES}
    soles["left"] = soles["left"] + np.array([0.02, 0.0, 0.03, 0.0])
    ik = LoopIk(robot, iterations=1, max_extra_iterations=0)
    ik.reset(data.qpos)
    before = ik.configuration.q.copy()
    real_solve = ik_module.daqp.solve
    monkeypatch.setattr(ik_module.daqp, "solve", lambda *a: (None, None, -1, None))
    failed = ik.solve(pelvis, 0.0, soles, 0.005)
    assert ik.failed_solves == 1
    np.testing.assert_array_equal(ik.configuration.q, before)
    assert failed.error_m > 0.02  # the target is where it was asked, not reached
    monkeypatch.setattr(ik_module.daqp, "solve", real_solve)
    held = ik.solve(pelvis, 0.0, soles, 0.005)
    assert ik.failed_solves == 1 and held.error_m < failed.error_m
