"""Pattern solve, multi-body correction step, and online regeneration (no corrector)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from walker.metrics import log_support_polygon, signed_distance_inside
from walker.planning import cart_table
from walker.planning.config import WalkConfig
from walker.planning.footsteps import (
    StepLimits,
    WalkParameters,
    plan_footsteps,
    stance_footsteps,
)
from walker.planning.online import OnlinePlanner
from walker.planning.pattern import (
    ADJUSTMENT_TAU_S,
    Pattern,
    adjustment_shape,
    apply_correction,
    solve_pattern,
)
from walker.planning.schedule import (
    SUPPORT_DOUBLE,
    SUPPORT_LEFT,
    SUPPORT_RIGHT,
    build_schedule,
    midpoint,
    sample_schedule,
)

CONFIG = WalkConfig(com_height_m=0.74)
SOLE_SIZE_M = (0.24, 0.14)  # models/hrp2l/README.md (unit tests do not load the model)
ROUND_OFF_M = 1e-9
POSITION_JUMP_M = 1e-6
VELOCITY_JUMP_M_S = 1e-4
POLYGON_TOLERANCE_M = 1e-3
DEG = math.pi / 180.0


def cart_zmp(pattern: Pattern) -> np.ndarray:
    """The cart-table ZMP of the pattern's CoM at samples 0..N-1 (zero end velocity)."""
    return cart_table.zmp_of_com(
        pattern.com, CONFIG.com_height_m, CONFIG.dt_s, before=pattern.com_before
    )


def standing_to_walking_pattern(com_now: np.ndarray, com_next: np.ndarray) -> Pattern:
    left, right = stance_footsteps(width_m=0.16)
    steps = plan_footsteps(right, [WalkParameters(0.2, 0.16)] * 3, StepLimits())
    schedule = build_schedule(0.0, left, right, None, midpoint(left, right), steps, CONFIG)
    sampled = sample_schedule(schedule, CONFIG)
    pattern, _ = solve_pattern(schedule, sampled, CONFIG, com_now, com_next)
    return pattern


def test_adjustment_shape_is_zero_at_the_start_and_peaks_at_tau() -> None:
    phi = adjustment_shape(200, CONFIG.dt_s)
    assert phi[0] == 0.0
    i_peak = int(np.argmax(phi))
    assert i_peak * CONFIG.dt_s == pytest.approx(ADJUSTMENT_TAU_S, abs=1e-12)
    assert phi[i_peak] == pytest.approx(1.0, abs=1e-12)
    t_last = 199 * CONFIG.dt_s
    expected = (t_last / ADJUSTMENT_TAU_S) * math.exp(1.0 - t_last / ADJUSTMENT_TAU_S)
    assert phi[-1] == pytest.approx(expected, rel=1e-12)
    assert phi[-1] < 2e-3  # it decays: ~10 e^{-9} after 1 s


def test_solve_pattern_starts_at_x0_x1_and_realises_the_planned_zmp() -> None:
    com_now = np.array([0.01, -0.005])
    com_next = com_now + CONFIG.dt_s * np.array([0.02, 0.03])  # moving at (2, 3) cm/s
    pattern = standing_to_walking_pattern(com_now, com_next)
    assert pattern.com[0] == pytest.approx(com_now, abs=ROUND_OFF_M)
    assert pattern.com[1] == pytest.approx(com_next, abs=ROUND_OFF_M)
    # Every row from sample 1 on is the ZMP equation with the adjusted ZMP.
    residual = cart_zmp(pattern)[1:] - pattern.zmp_planned[1:]
    assert np.max(np.abs(residual)) < ROUND_OFF_M
    # The adjustment is alpha * phi(t), and it vanishes at the far end of the horizon.
    phi = adjustment_shape(len(pattern.t), CONFIG.dt_s)
    expected = phi[:, None] * pattern.adjustment_xy[None, :]
    assert np.max(np.abs(pattern.zmp_adjustment - expected)) < 1e-12
    assert np.max(np.abs(pattern.zmp_adjustment[-100:])) < 1e-6


def test_one_correction_step_removes_a_linear_model_error() -> None:
    """If p* = cart-table ZMP + a bias, x := x - A^-1 (p* - p_d) removes it in one step."""
    pattern = standing_to_walking_pattern(np.zeros(2), np.zeros(2))
    schedule, sampled = pattern.schedule, pattern.sampled
    _, solver = solve_pattern(schedule, sampled, CONFIG, np.zeros(2), np.zeros(2))
    bias = np.array([0.012, -0.004]) + 0.01 * np.sin(pattern.t)[:, None]

    def multibody(p: Pattern) -> np.ndarray:
        return cart_zmp(p) + bias

    corrected = apply_correction(pattern, solver, multibody(pattern))
    assert corrected.com[:2] == pytest.approx(pattern.com[:2], abs=ROUND_OFF_M)
    error = multibody(corrected)[1:] - corrected.zmp_planned[1:]
    assert np.max(np.abs(error)) < 1e-8
    assert np.max(np.abs(multibody(pattern) - pattern.zmp_planned)) > 0.01  # it was there


@dataclass
class Switch:
    """The executing pattern, the switch index in it, and the new pattern."""

    t_s: float
    old: Pattern
    k: int
    new: Pattern


def drive(planner: OnlinePlanner, command_of, duration_s: float) -> list[Switch]:
    """Run the planner's clock every dt, regenerating when due."""
    switches: list[Switch] = []
    dt = CONFIG.dt_s
    start = int(round(planner.pattern.t[0] / dt))
    for i in range(start, start + int(round(duration_s / dt))):
        t = i * dt
        command = command_of(planner, t)
        if planner.due(t, command):
            old = planner.pattern
            planner.regenerate(t, command)
            switches.append(Switch(t, old, old.index(t), planner.pattern))
    return switches


def check_continuity(switches: list[Switch]) -> None:
    dt = CONFIG.dt_s
    for sw in switches:
        old, k, new = sw.old, sw.k, sw.new
        before_old = old.com[k - 1] if k > 0 else old.com_before
        jump_m = max(
            np.max(np.abs(new.com[0] - old.com[k])), np.max(np.abs(new.com[1] - old.com[k + 1]))
        )
        assert jump_m <= POSITION_JUMP_M, f"t = {sw.t_s:.3f} s: CoM jumps {jump_m:.3g} m"
        v_old = (old.com[k + 1] - before_old) / (2.0 * dt)
        v_new = (new.com[1] - new.com_before) / (2.0 * dt)
        jump_m_s = float(np.max(np.abs(v_new - v_old)))
        assert jump_m_s <= VELOCITY_JUMP_M_S, f"t = {sw.t_s:.3f} s: velocity jumps {jump_m_s:.3g}"
        # The ZMP at the switch is continuous too: the old plan's, and the new CoM's.
        assert new.zmp_planned[0] == pytest.approx(old.zmp_planned[k], abs=ROUND_OFF_M)
        assert cart_zmp(new)[0] == pytest.approx(old.zmp_planned[k], abs=1e-6)


def worst_polygon_margin(switches: list[Switch], until_s: float) -> tuple[float, float]:
    """Smallest signed distance of the planned ZMP to the planned support polygon over the
    executed samples (each pattern up to the next switch), and when it happens."""
    worst, when = math.inf, math.nan
    ends = [sw.t_s for sw in switches[1:]] + [until_s]
    for sw, t_end in zip(switches, ends, strict=True):
        p = sw.new
        s = p.sampled
        for i in range(p.index(t_end)):
            code = int(s.support[i])
            contact = {
                "left": code in (SUPPORT_DOUBLE, SUPPORT_LEFT),
                "right": code in (SUPPORT_DOUBLE, SUPPORT_RIGHT),
            }
            feet = {
                "left": {"pos": s.left_foot[i, :3], "yaw": s.left_foot[i, 3]},
                "right": {"pos": s.right_foot[i, :3], "yaw": s.right_foot[i, 3]},
            }
            polygon = log_support_polygon(feet, contact, SOLE_SIZE_M)
            d = signed_distance_inside(p.zmp_planned[i], polygon)
            if d < worst:
                worst, when = d, float(p.t[i])
    return worst, when


COMMANDS = [
    WalkParameters(0.1, 0.16, 0.0),
    WalkParameters(0.25, 0.16, 15.0 * DEG),
    WalkParameters(0.0, 0.22, -15.0 * DEG),
    WalkParameters(-0.1, 0.22, 0.0),
    WalkParameters(0.25, 0.16, -15.0 * DEG),
    WalkParameters(0.1, 0.22, 15.0 * DEG),
]


def changing_command(planner: OnlinePlanner, t_s: float) -> WalkParameters:
    """A new command every two steps, then a stop."""
    index = planner.steps_taken // 2
    return COMMANDS[index] if index < len(COMMANDS) else WalkParameters(stop=True)


def new_planner() -> OnlinePlanner:
    left, right = stance_footsteps(width_m=0.16)
    return OnlinePlanner(CONFIG, StepLimits(), left, right, np.zeros(2))


def test_regeneration_is_continuous_and_the_zmp_stays_in_the_support_polygon() -> None:
    planner = new_planner()
    duration_s = 1.0 + 2 * len(COMMANDS) * CONFIG.step_s + 2.0
    switches = drive(planner, changing_command, duration_s)
    walking = [sw for sw in switches if sw.new.schedule.steps]
    assert len(walking) >= 2 * len(COMMANDS)
    # The command is read at a touchdown before that step lands (steps_taken is one
    # behind), so each command runs for the two steps after it, the stop at 13 steps
    # plans the closing 14th.
    assert planner.steps_taken == 2 * len(COMMANDS) + 2
    assert not planner.walking
    check_continuity(switches)
    worst_m, when_s = worst_polygon_margin(switches, until_s=duration_s)
    largest_adjustment_mm = 1e3 * max(
        float(np.max(np.linalg.norm(sw.new.zmp_adjustment, axis=1))) for sw in switches
    )
    report = (
        f"largest start adjustment |zmp_adjustment| = {largest_adjustment_mm:.1f} mm; "
        f"smallest ZMP margin in the planned support polygon = {1e3 * worst_m:.1f} mm "
        f"at t = {when_s:.3f} s"
    )
    print(report)
    assert worst_m >= -POLYGON_TOLERANCE_M, report


def test_stop_and_go() -> None:
    planner = new_planner()
    go = WalkParameters(0.2, 0.16, 10.0 * DEG)
    state = {"go": True, "stop_after_steps": 4}

    def command(p: OnlinePlanner, t_s: float) -> WalkParameters:
        if state["go"] and p.steps_taken >= state["stop_after_steps"]:
            state["go"] = False
        return go if state["go"] else WalkParameters(stop=True)

    switches = drive(planner, command, 1.0 + 6 * CONFIG.step_s + 1.5)
    assert not planner.walking
    assert planner.next_touchdown_s is None
    # The stop is read at the fifth touchdown (steps_taken is 4 before it lands): the
    # sixth step closes the feet.
    assert planner.steps_taken == 6
    gap = planner.left.xy - planner.right.xy
    assert float(np.hypot(*gap)) == pytest.approx(planner.limits.stance_width_m, abs=1e-12)
    assert planner.left.yaw_rad == pytest.approx(planner.right.yaw_rad, abs=1e-12)
    assert not planner.future_steps(WalkParameters(stop=True))
    # Standing: the CoM comes to rest between the feet.
    t_now = switches[-1].t_s
    p = planner.pattern
    k = p.index(t_now + 1.0)
    assert np.linalg.norm(p.com_velocity()[k]) < 1e-3
    assert p.com[-1] == pytest.approx(midpoint(planner.left, planner.right), abs=1e-3)

    # Go again: the next command starts a walk at once, continuous with the standing plan.
    state.update(go=True, stop_after_steps=1000)
    more = drive(planner, command, 2.0 + 3 * CONFIG.step_s)
    assert more and more[0].new.schedule.steps
    assert planner.walking
    assert planner.steps_taken >= 8
    check_continuity(switches + more)
    worst_m, _ = worst_polygon_margin(switches + more, until_s=float(more[-1].t_s))
    assert worst_m >= -POLYGON_TOLERANCE_M
