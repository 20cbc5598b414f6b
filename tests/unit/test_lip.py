"""The book's 3D-LIP generator: analytic pendulum, primitives, foot placement, regeneration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from walker.errors import ConfigError, UnknownComponentError
from walker.planning import cart_table
from walker.planning.book_walk import BOOK_COMMAND, BOOK_CONFIG, lip_walk_example
from walker.planning.config import WalkConfig
from walker.planning.footsteps import StepLimits, WalkParameters, stance_footsteps
from walker.planning.lip import (
    LipTiming,
    capture_stop,
    modified_foot_place,
    pendulum_motion,
    rotation,
    step_end_state,
    walk_primitive,
)
from walker.planning.online import OnlinePlanner
from walker.planning.pattern import Pattern

TIMING = LipTiming.from_config(BOOK_CONFIG)  # z_c = 0.8 m, T_sup = 0.7 s, T_dbl = 0.1 s
NO_DOUBLE = LipTiming(TIMING.tc_s, 0.7, 0.0)
INTEGRATION_M = 1e-8
INTEGRATION_M_S = 1e-7
ROUND_OFF_M = 1e-10
POSITION_JUMP_M = 1e-9
VELOCITY_JUMP_M_S = 1e-6
# The cart-table (three-sample) ZMP of the analytic samples at a touchdown, where the ZMP
# rate jumps from 0 to the ramp's (<= 0.4 m / 0.1 s): O(dt * rate jump) ~ 2 mm, not a jump.
DISCRETE_ZMP_AT_KINK_M = 5e-3
DEG = math.pi / 180.0


def integrate(x0, v0, p0, rate, duration_s, tc_s, t_eval):
    """Reference: the pendulum integrated numerically (one axis)."""

    def f(t, s):
        return [s[1], (s[0] - (p0 + rate * t)) / tc_s**2]

    sol = solve_ivp(f, (0.0, duration_s), [x0, v0], t_eval=t_eval, rtol=1e-12, atol=1e-14)
    return sol.y[0], sol.y[1]


@pytest.mark.parametrize(
    ("p0", "rate", "duration_s"),
    [
        (np.array([0.05, -0.1]), np.zeros(2), TIMING.single_support_s),  # single support
        (np.array([0.05, -0.1]), np.array([3.0, 2.0]), TIMING.double_support_s),  # ramp
        (np.array([0.0, 0.1]), np.array([-0.4, 0.2]), 0.5),  # slow ramp
    ],
)
def test_pendulum_motion_matches_numerical_integration(p0, rate, duration_s) -> None:
    x0, v0 = np.array([-0.12, 0.02]), np.array([0.5, -0.15])
    t = np.linspace(0.0, duration_s, 41)
    x, v = pendulum_motion(x0, v0, p0, rate, t, TIMING.tc_s)
    assert x.shape == v.shape == (41, 2)
    for axis in range(2):
        xr, vr = integrate(x0[axis], v0[axis], p0[axis], rate[axis], duration_s, TIMING.tc_s, t)
        assert np.max(np.abs(x[:, axis] - xr)) < INTEGRATION_M
        assert np.max(np.abs(v[:, axis] - vr)) < INTEGRATION_M_S
    # The ZMP of the motion is the input: p = x - T_c^2 xdd, with xdd from the pendulum.
    x_end, v_end = pendulum_motion(x0, v0, p0, rate, duration_s, TIMING.tc_s)
    assert x_end == pytest.approx(x[-1], abs=ROUND_OFF_M)
    assert v_end == pytest.approx(v[-1], abs=ROUND_OFF_M)


def test_primitive_is_the_books_without_double_support() -> None:
    c, s, tc = NO_DOUBLE.c, NO_DOUBLE.s, NO_DOUBLE.tc_s
    position, velocity = walk_primitive(np.array([0.3, -0.2]), NO_DOUBLE)
    assert position == pytest.approx([0.15, -0.1], abs=ROUND_OFF_M)
    assert velocity == pytest.approx(
        [(c + 1) / (tc * s) * 0.15, (c - 1) / (tc * s) * -0.1], abs=ROUND_OFF_M
    )


@pytest.mark.parametrize("timing", [TIMING, NO_DOUBLE])
def test_walk_primitive_is_symmetric_and_periodic(timing: LipTiming) -> None:
    """Start on the primitive: single supports mirror, and the next end is the primitive."""
    step = np.array([0.3, -0.2])  # left support, right foot next; then alternating
    end_rel, end_vel = walk_primitive(step, timing)
    q, p = np.zeros(2), step
    x, v = q + end_rel, end_vel
    if timing.double_support_s > 0:
        rate = (p - q) / timing.double_support_s
        x, v = pendulum_motion(x, v, q, rate, timing.double_support_s, timing.tc_s)
    start_rel = x - p
    next_rel, next_vel = walk_primitive(np.array([0.3, 0.2]), timing)
    # Sagittal: starts mirrored behind the foot with the same velocity; lateral: starts
    # where it ends, with the velocity reversed.
    assert start_rel == pytest.approx([-next_rel[0], next_rel[1]], abs=ROUND_OFF_M)
    assert v == pytest.approx([next_vel[0], -next_vel[1]], abs=ROUND_OFF_M)
    x_end, v_end = step_end_state(q + end_rel, end_vel, q, p, timing)
    assert x_end == pytest.approx(p + next_rel, abs=ROUND_OFF_M)
    assert v_end == pytest.approx(next_vel, abs=ROUND_OFF_M)


def cost(p, x, v, q, xd, vd, timing, a, b, follows):
    xf, vf = step_end_state(x, v, q, p, timing)
    target = p + xd if follows else xd
    return a * (target - xf) ** 2 + b * (vd - vf) ** 2


@pytest.mark.parametrize("follows", [False, True])
@pytest.mark.parametrize("timing", [TIMING, NO_DOUBLE])
def test_modified_foot_place_minimises_the_weighted_cost(follows, timing) -> None:
    x, v, q = np.array([0.02, 0.03]), np.array([0.45, -0.2]), np.array([0.0, 0.1])
    xd = np.array([0.12, -0.08]) if follows else np.array([0.45, -0.15])
    vd = np.array([0.5, -0.1])
    a, b = 10.0, 1.0
    best = modified_foot_place(x, v, q, xd, vd, timing, a, b, target_follows_foot=follows)
    grid = np.linspace(-0.5, 1.0, 150_001)  # 10 µm apart
    for axis in range(2):
        costs = cost(grid, x[axis], v[axis], q[axis], xd[axis], vd[axis], timing, a, b, follows)
        assert best[axis] == pytest.approx(grid[int(np.argmin(costs))], abs=2e-5)
        at_best = cost(best[axis], x[axis], v[axis], q[axis], xd[axis], vd[axis], timing, a, b,
                       follows)  # fmt: skip
        assert at_best <= costs.min() + 1e-12


def test_modified_foot_place_is_the_books_formula_without_double_support() -> None:
    c, s, tc = NO_DOUBLE.c, NO_DOUBLE.s, NO_DOUBLE.tc_s
    a, b = 10.0, 1.0
    xi, vi, xd, vd = 0.03, 0.4, 0.5, 0.55
    d = a * (c - 1) ** 2 + b * (s / tc) ** 2
    book = -a * (c - 1) / d * (xd - c * xi - tc * s * vi) - b * s / (tc * d) * (
        vd - s / tc * xi - c * vi
    )
    ours = modified_foot_place(
        np.array([xi]), np.array([vi]), np.zeros(1), np.array([xd]), np.array([vd]),
        NO_DOUBLE, a, b,
    )  # fmt: skip
    assert ours[0] == pytest.approx(book, abs=ROUND_OFF_M)


@pytest.mark.parametrize("follows", [False, True])
def test_no_modification_when_starting_on_the_primitive(follows) -> None:
    step, after = np.array([0.3, -0.2]), np.array([0.3, 0.2])
    q, p = np.zeros(2), step
    end_rel, end_vel = walk_primitive(step, TIMING)
    target_rel, target_vel = walk_primitive(after, TIMING)
    target = target_rel if follows else p + target_rel
    best = modified_foot_place(
        q + end_rel, end_vel, q, target, target_vel, TIMING, 10.0, 1.0,
        target_follows_foot=follows,
    )  # fmt: skip
    assert best == pytest.approx(p, abs=ROUND_OFF_M)


def test_capture_stop_leaves_only_the_convergent_mode() -> None:
    x, v, p0 = np.array([0.12, -0.08]), np.array([0.5, -0.25]), np.zeros(2)
    q = capture_stop(x, v, p0, TIMING.double_support_s, TIMING.tc_s)
    rate = (q - p0) / TIMING.double_support_s
    xe, ve = pendulum_motion(x, v, p0, rate, TIMING.double_support_s, TIMING.tc_s)
    assert xe + TIMING.tc_s * ve == pytest.approx(q, abs=ROUND_OFF_M)
    x_late, v_late = pendulum_motion(xe, ve, q, 0.0, 3.0, TIMING.tc_s)
    decay = math.exp(-3.0 / TIMING.tc_s)
    assert np.abs(x_late - q) == pytest.approx(np.abs(xe - q) * decay, abs=1e-9)
    assert np.max(np.abs(v_late)) < 1e-4


def test_config_validates_the_generator_and_weights() -> None:
    assert WalkConfig().generator == "cart_table"
    with pytest.raises(ConfigError, match="generator"):
        WalkConfig(generator="")
    # Any other name is a plugin's: the planner builds only walker's own by itself.
    left, right = stance_footsteps(0.19)
    with pytest.raises(UnknownComponentError, match="'preview' is not walker's own"):
        OnlinePlanner(WalkConfig(generator="preview"), StepLimits(), left, right, np.zeros(2))
    with pytest.raises(ConfigError, match="lip_weight_velocity"):
        WalkConfig(lip_weight_velocity=-1.0)
    with pytest.raises(ConfigError, match="both be zero"):
        WalkConfig(lip_weight_position=0.0, lip_weight_velocity=0.0)


COMMANDS = [
    WalkParameters(0.2, 0.2, 0.0),
    WalkParameters(0.25, 0.2, 20.0 * DEG),  # a turn
    WalkParameters(0.1, 0.24, -15.0 * DEG),
    WalkParameters(0.3, 0.2, 0.0),
]


def drive(planner: OnlinePlanner, duration_s: float):
    switches = []
    dt = planner.config.dt_s
    for i in range(int(round(duration_s / dt))):
        t = i * dt
        index = planner.steps_taken // 2
        command = COMMANDS[index] if index < len(COMMANDS) else WalkParameters(stop=True)
        if planner.due(t, command):
            old = planner.pattern
            planner.regenerate(t, command)
            switches.append((t, old, old.index(t), planner.pattern))
    return switches


def lip_planner(corrector=None) -> OnlinePlanner:
    left, right = stance_footsteps(width_m=0.2)
    return OnlinePlanner(
        BOOK_CONFIG, StepLimits(stance_width_m=0.2), left, right, np.zeros(2),
        corrector=corrector,
    )  # fmt: skip


def test_regeneration_with_the_lip_generator_is_continuous() -> None:
    calls: list[Pattern] = []
    planner = lip_planner(corrector=lambda p, s: calls.append(p) or p)
    duration_s = 1.0 + (2 * len(COMMANDS) + 3) * BOOK_CONFIG.step_s + 2.0
    switches = drive(planner, duration_s)
    assert not calls  # the LIP generator is the book's uncorrected one
    assert not planner.walking and planner.steps_taken == 2 * len(COMMANDS) + 2
    lip_patterns = [new for _, _, _, new in switches if new.generator == "lip"]
    assert len(lip_patterns) >= 2 * len(COMMANDS) - 2
    dt = BOOK_CONFIG.dt_s
    for t, old, k, new in switches:
        assert np.max(np.abs(new.com[0] - old.com[k])) <= POSITION_JUMP_M, t
        assert np.max(np.abs(new.com[1] - old.com[k + 1])) <= POSITION_JUMP_M, t
        before = old.com[k - 1] if k > 0 else old.com_before
        assert new.com_before == pytest.approx(before, abs=ROUND_OFF_M)
        v_old = (old.com[k + 1] - before) / (2 * dt)
        v_new = (new.com[1] - new.com_before) / (2 * dt)
        assert np.max(np.abs(v_new - v_old)) <= VELOCITY_JUMP_M_S, t
        assert new.zmp_planned[0] == pytest.approx(old.zmp_planned[k], abs=ROUND_OFF_M)
        zmp0 = cart_table.zmp_of_com(
            new.com[:3], BOOK_CONFIG.com_height_m, dt, before=new.com_before
        )[0]
        assert zmp0 == pytest.approx(old.zmp_planned[k], abs=DISCRETE_ZMP_AT_KINK_M), t
    for p in lip_patterns:
        assert len(p.foot_modifications_m) == len(p.schedule.steps)
        assert not np.any(p.zmp_adjustment)
        for planned in p.schedule.steps:  # the swing lands on the modified place
            i = p.index(planned.t_touchdown_s)
            sole = p.sampled.left_foot if planned.step.side == "left" else p.sampled.right_foot
            assert sole[i, :2] == pytest.approx(planned.step.xy, abs=ROUND_OFF_M)
        # The horizon ends at rest over its capture stop, within the last foot's sole.
        last = p.schedule.steps[-1].step
        rel = rotation(last.yaw_rad).T @ (p.zmp_planned[-1] - last.xy)
        assert abs(rel[0]) < 0.12 and abs(rel[1]) < 0.07
        assert np.linalg.norm(p.com_velocity()[-1]) < 0.02


def test_book_example_is_steady_after_a_few_steps() -> None:
    walk = lip_walk_example(steps=10)
    mods_mm = 1e3 * np.linalg.norm(walk.modification_xy_m, axis=1)
    print("foot modifications of the landed steps, mm:", np.round(mods_mm, 1).tolist())
    # The first LIP step corrects the cart-table start; then the walk is on the primitive.
    assert np.max(mods_mm) < 50.0
    assert np.max(mods_mm[3:9]) < 0.1
    # The step before the closing one is moved to stop the CoM over it (x-bar = 0).
    assert 5.0 < mods_mm[9] < 50.0
    steps = walk.landed_xy_m
    gaps = np.diff(steps, axis=0)
    assert gaps[3:8, 0] == pytest.approx(BOOK_COMMAND.sx_m, abs=1e-4)
    assert np.abs(gaps[3:8, 1]) == pytest.approx(BOOK_COMMAND.sy_m, abs=1e-4)
    # Periodic: the CoM relative to the landed foot is the same at every touchdown, to
    # 10 µm from the fifth (the start's error decays geometrically, ~20x per step).
    touchdowns = [r for r in walk.regenerations if r.landed is not None][4:9]
    rel = np.array(
        [walk.com[int(round(r.t_s / BOOK_CONFIG.dt_s))] - r.landed.xy for r in touchdowns]
    )
    assert np.abs(rel[:, 0]) == pytest.approx(np.abs(rel[0, 0]), abs=1e-5)
    assert np.abs(rel[:, 1]) == pytest.approx(np.abs(rel[0, 1]), abs=1e-5)
    # Bounded CoM, within the feet laterally, and at rest between the feet at the end.
    assert np.max(np.abs(walk.com[:, 1])) < 0.1
    assert np.linalg.norm(walk.com[-1] - walk.com[-2]) / BOOK_CONFIG.dt_s < 1e-3
    left, right = steps[-1], steps[-2]
    assert walk.com[-1] == pytest.approx(0.5 * (left + right), abs=2e-3)
