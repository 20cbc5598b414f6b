"""The book's first generator: 3D-LIP walk primitives and modified foot placement.

Kajita et al., *Introduction to Humanoid Robotics*, §4.3.4–4.3.6 (the Fig. 4.25
algorithm that walked HRP-2L). With :math:`T_c = \\sqrt{z_c/g}` the pendulum is
:math:`\\ddot x = (x - p)/T_c^2`, x and y alike. For a ZMP that moves linearly,
:math:`p(t) = p_0 + \\dot p\\, t` (constant in single support, a ramp from foot to foot in
double support), :math:`x_p = p(t)` is a particular solution, so the motion is exact:

.. math::

    x(t) = p(t) + (x_0 - p_0)\\cosh\\frac{t}{T_c}
           + T_c(\\dot x_0 - \\dot p)\\sinh\\frac{t}{T_c}, \\qquad
    \\dot x(t) = \\dot p + \\frac{x_0 - p_0}{T_c}\\sinh\\frac{t}{T_c}
           + (\\dot x_0 - \\dot p)\\cosh\\frac{t}{T_c}.

One step is a double support of :math:`T_{dbl}` (the ZMP ramps from the last support
foot q to the new one p) and a single support of :math:`T_{sup}` on p. Its end state is
affine in p, :math:`x_f = x_f^0 + G p`, :math:`\\dot x_f = \\dot x_f^0 + H p`, so the foot
place :math:`p^*` that minimises :math:`a(x_d - x_f)^2 + b(\\dot x_d - \\dot x_f)^2` is

.. math::

    p^* = \\frac{aG(x_d - x_f^0) + bH(\\dot x_d - \\dot x_f^0)}{aG^2 + bH^2}.

With :math:`T_{dbl} = 0`, :math:`G = 1 - C`, :math:`H = -S/T_c` and this is the book's
formula (:math:`C = \\cosh(T_{sup}/T_c)`, :math:`S = \\sinh(T_{sup}/T_c)`).

The target :math:`(x_d, \\dot x_d)` is the next foot place plus the walk primitive of the
step after (see :func:`walk_primitive`). The book's primitive, :math:`\\bar x = s_x/2`,
is the periodic orbit of a walk with instantaneous double support; with a ramp of
:math:`T_{dbl}` the periodic orbit has a smaller :math:`\\bar x`, and the book's would
move every foot of a steady walk by about a centimetre. :func:`walk_primitive` therefore
returns the periodic orbit of the walk as it is timed (exactly the book's at
:math:`T_{dbl} = 0`), so a steady walk needs no modification.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from walker.planning.config import WalkConfig
from walker.planning.footsteps import Footstep, Side
from walker.planning.pattern import Pattern
from walker.planning.schedule import build_schedule, sample_schedule


@dataclass(frozen=True)
class LipTiming:
    """Pendulum time constant and step timing.

    Attributes:
        tc_s: :math:`T_c = \\sqrt{z_c/g}`.
        single_support_s: :math:`T_{sup}`.
        double_support_s: :math:`T_{dbl}`, the ZMP ramp between feet (may be 0).
    """

    tc_s: float
    single_support_s: float
    double_support_s: float

    @classmethod
    def from_config(cls, config: WalkConfig) -> LipTiming:
        """The timing of a walk configuration."""
        return cls(1.0 / config.omega, config.single_support_s, config.double_support_s)

    @property
    def c(self) -> float:
        """:math:`C = \\cosh(T_{sup}/T_c)`."""
        return math.cosh(self.single_support_s / self.tc_s)

    @property
    def s(self) -> float:
        """:math:`S = \\sinh(T_{sup}/T_c)`."""
        return math.sinh(self.single_support_s / self.tc_s)


def pendulum_motion(
    position_m: np.ndarray,
    velocity_m_s: np.ndarray,
    zmp_m: np.ndarray,
    zmp_rate_m_s: np.ndarray | float,
    t_s: np.ndarray | float,
    tc_s: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact pendulum motion under the ZMP :math:`p(t) = p_0 + \\dot p\\,t` (module docstring).

    Args:
        position_m: CoM :math:`x_0` at t = 0, shape (k,) (k = 2 for x, y).
        velocity_m_s: CoM velocity :math:`\\dot x_0`, shape (k,).
        zmp_m: ZMP :math:`p_0` at t = 0, shape (k,).
        zmp_rate_m_s: ZMP rate :math:`\\dot p` (0 in single support), scalar or (k,).
        t_s: Time since t = 0, scalar or shape (N,).
        tc_s: :math:`T_c`.

    Returns:
        (position, velocity), shape (k,) for scalar ``t_s``, else (N, k).
    """
    x0 = np.asarray(position_m, dtype=float)
    v0 = np.asarray(velocity_m_s, dtype=float)
    p0 = np.asarray(zmp_m, dtype=float)
    rate = np.asarray(zmp_rate_m_s, dtype=float)
    t = np.asarray(t_s, dtype=float)[..., None]
    ch, sh = np.cosh(t / tc_s), np.sinh(t / tc_s)
    position = p0 + rate * t + (x0 - p0) * ch + tc_s * (v0 - rate) * sh
    velocity = rate + (x0 - p0) * sh / tc_s + (v0 - rate) * ch
    if np.ndim(t_s) == 0:
        shape = np.broadcast_shapes(x0.shape, v0.shape, p0.shape, rate.shape)
        return position.reshape(shape), velocity.reshape(shape)
    return position, velocity


def step_end_state(
    position_m: np.ndarray,
    velocity_m_s: np.ndarray,
    zmp_from_m: np.ndarray,
    foot_m: np.ndarray,
    timing: LipTiming,
) -> tuple[np.ndarray, np.ndarray]:
    """State at the end of one step: ramp q → p over T_dbl, then single support on p.

    Args:
        position_m: CoM at the start of the double support, shape (k,).
        velocity_m_s: CoM velocity there, shape (k,).
        zmp_from_m: q, the ZMP at the start of the double support, shape (k,).
        foot_m: p, the foot place of the single support, shape (k,).
        timing: Pendulum timing.

    Returns:
        (position, velocity) at the end of the single support, shape (k,).
    """
    x = np.asarray(position_m, dtype=float)
    v = np.asarray(velocity_m_s, dtype=float)
    foot = np.asarray(foot_m, dtype=float)
    if timing.double_support_s > 0.0:
        rate = (foot - np.asarray(zmp_from_m, dtype=float)) / timing.double_support_s
        x, v = pendulum_motion(x, v, zmp_from_m, rate, timing.double_support_s, timing.tc_s)
    return pendulum_motion(x, v, foot, 0.0, timing.single_support_s, timing.tc_s)


def walk_primitive(step_m: np.ndarray, timing: LipTiming) -> tuple[np.ndarray, np.ndarray]:
    """End state of the periodic walk about the support foot, in the next heading frame.

    ``step_m`` = (s_x, ±s_y) is the next foot's place relative to the support foot in
    the frame of the next foot's heading. With :math:`C_d = \\cosh(T_{dbl}/T_c)`,
    :math:`S_d = \\sinh(T_{dbl}/T_c)` and :math:`\\kappa = T_c S_d/T_{dbl}` (1 at
    :math:`T_{dbl} = 0`), the orbit that ends every single support in the same state
    relative to its foot (x) or in the mirrored one (y) is

    .. math::

        \\bar x = \\frac{\\kappa\\, s_x}{1 + C_d + S_d (C + 1)/S}, \\quad
        \\bar v_x = \\frac{C + 1}{T_c S}\\bar x, \\qquad
        \\bar y = \\frac{\\pm\\kappa\\, s_y}{1 + C_d + S_d (C - 1)/S}, \\quad
        \\bar v_y = \\frac{C - 1}{T_c S}\\bar y,

    which is the book's :math:`\\bar x = s_x/2`, :math:`\\bar y = \\pm s_y/2` when
    :math:`T_{dbl} = 0`. A stopping step (s_x = 0) gives :math:`\\bar x = \\bar v_x = 0`:
    the CoM comes to rest over the foot along the heading.

    Args:
        step_m: (s_x, ±s_y), shape (2,).
        timing: Pendulum timing.

    Returns:
        (position, velocity) of the primitive, shape (2,) each, heading frame.
    """
    tc, c, s, td = timing.tc_s, timing.c, timing.s, timing.double_support_s
    cd, sd = math.cosh(td / tc), math.sinh(td / tc)
    kappa = tc * sd / td if td > 0.0 else 1.0
    gain = np.array([(c + 1.0) / (tc * s), (c - 1.0) / (tc * s)])
    scale = kappa / (1.0 + cd + sd * gain * tc)
    position = scale * np.asarray(step_m, dtype=float)
    return position, gain * position


def rotation(yaw_rad: float) -> np.ndarray:
    """:math:`R(\\theta)`, shape (2, 2)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s], [s, c]])


def primitive_in_world(
    planned_foot: np.ndarray, next_foot: Footstep, timing: LipTiming
) -> tuple[np.ndarray, np.ndarray]:
    """The walk primitive of the step to ``next_foot``, rotated into the world frame.

    Args:
        planned_foot: The planned place of the support foot, from which the walk
            parameters (s_x, ±s_y) of ``next_foot`` are read, shape (2,).
        next_foot: The planned step after it; its heading rotates the primitive.
        timing: Pendulum timing.

    Returns:
        (position relative to the foot place, velocity), shape (2,) each.
    """
    r = rotation(next_foot.yaw_rad)
    position, velocity = walk_primitive(r.T @ (next_foot.xy - planned_foot), timing)
    return r @ position, r @ velocity


def modified_foot_place(
    position_m: np.ndarray,
    velocity_m_s: np.ndarray,
    zmp_from_m: np.ndarray,
    target_position_m: np.ndarray,
    target_velocity_m_s: np.ndarray,
    timing: LipTiming,
    weight_position: float,
    weight_velocity: float,
    *,
    target_follows_foot: bool = False,
) -> np.ndarray:
    """The foot place :math:`p^*` that best reaches the target (module docstring).

    Both forms minimise :math:`a(x_d - x_f)^2 + b(\\dot x_d - \\dot x_f)^2`, one axis at a
    time, with :math:`x_f = x_f^0 + Gp`, :math:`\\dot x_f = \\dot x_f^0 + Hp`:

    - the book's (default): :math:`x_d` is fixed (planned place plus primitive);
    - ``target_follows_foot``: :math:`x_d = p + \\bar x`, the primitive about the foot
      place being chosen. ``target_position_m`` is then :math:`\\bar x` alone, and

    .. math::

        p^* = \\frac{a(1 - G)(x_f^0 - \\bar x) + bH(\\dot x_d - \\dot x_f^0)}
                     {a(1 - G)^2 + bH^2}.

    The second is the consistent one when each step is planned from where the foot
    before it actually landed (walker's online planner): with the book's fixed target
    the modification of one foot re-enters the next target and the foot places
    oscillate with a growing amplitude.

    Args:
        position_m: CoM at the start of the step's double support, shape (k,).
        velocity_m_s: CoM velocity there, shape (k,).
        zmp_from_m: ZMP at the start of the double support (the last support), (k,).
        target_position_m: :math:`x_d`, or :math:`\\bar x` with ``target_follows_foot``.
        target_velocity_m_s: :math:`\\dot x_d`, shape (k,).
        timing: Pendulum timing.
        weight_position: a.
        weight_velocity: b.
        target_follows_foot: Whether the target moves with the foot place.

    Returns:
        :math:`p^*`, shape (k,).
    """
    zero = np.zeros_like(np.asarray(position_m, dtype=float))
    x_free, v_free = step_end_state(position_m, velocity_m_s, zmp_from_m, zero, timing)
    g, h = step_end_state(zero, zero, zero, zero + 1.0, timing)
    # Residuals alpha + beta p (position) and gamma + delta p (velocity), least squares.
    alpha = np.asarray(target_position_m) - x_free
    beta = (1.0 if target_follows_foot else 0.0) - g
    gamma, delta = np.asarray(target_velocity_m_s) - v_free, -h
    a, b = weight_position, weight_velocity
    return -(a * alpha * beta + b * gamma * delta) / (a * beta * beta + b * delta * delta)


def capture_stop(
    position_m: np.ndarray,
    velocity_m_s: np.ndarray,
    zmp_from_m: np.ndarray,
    duration_s: float,
    tc_s: float,
) -> np.ndarray:
    """The ZMP q at which a ramp from ``zmp_from_m`` over ``duration_s`` captures the CoM.

    The divergent component :math:`\\xi = x + T_c \\dot x` obeys
    :math:`\\dot\\xi = (\\xi - p)/T_c`. With the ZMP ramping linearly to q, its value at
    the end of the ramp is affine in q; q is chosen so that it equals q,

    .. math::

        \\xi(T) = \\xi^0(T) + k\\,q = q \\quad\\Rightarrow\\quad q = \\frac{\\xi^0(T)}{1 - k}.

    Holding the ZMP at q afterwards, only the convergent mode is left:
    :math:`x - q \\propto e^{-t/T_c}`, the CoM comes to rest over q.

    Args:
        position_m: CoM at the start of the ramp, shape (k,).
        velocity_m_s: CoM velocity there, shape (k,).
        zmp_from_m: ZMP at the start of the ramp, shape (k,).
        duration_s: Ramp duration T.
        tc_s: :math:`T_c`.

    Returns:
        q, shape (k,).
    """
    p0 = np.asarray(zmp_from_m, dtype=float)

    def xi_end(q: np.ndarray) -> np.ndarray:
        rate = (q - p0) / duration_s
        x, v = pendulum_motion(position_m, velocity_m_s, p0, rate, duration_s, tc_s)
        return x + tc_s * v

    xi_at_zero = xi_end(np.zeros_like(p0))
    k = xi_end(np.ones_like(p0)) - xi_at_zero
    return xi_at_zero / (1.0 - k)


def uses_pendulum(landed: Side | None, steps: list[Footstep]) -> bool:
    """Whether a horizon is generated by the pendulum (else by the cart-table solve).

    The pendulum needs a walking state and at least one foot place it may modify: a
    foot on the floor supports the first step, so it takes two planned steps. Starting
    from standing and a stop announced one step ahead are transitions, which the
    cart-table solve generates (it previews the ZMP shift that the pendulum cannot).
    """
    return landed is not None and len(steps) >= 2


def solve_lip_pattern(
    t0_s: float,
    left: Footstep,
    right: Footstep,
    landed: Side,
    zmp_now: np.ndarray,
    steps: list[Footstep],
    config: WalkConfig,
    com_now: np.ndarray,
    com_next: np.ndarray,
    com_before: np.ndarray | None = None,
) -> Pattern:
    """A walking horizon from the pendulum with modified foot places.

    Every step but the last supports a single support after it; its place is moved to
    :math:`p^*` for the target of the step after it. The planned steps chain from the
    modified places (each keeps its displacement from the one before, as the next
    regeneration would plan it from the landed foot). The horizon starts exactly at the
    executing state: the initial velocity is the one whose pendulum motion under the
    first ramp reaches ``com_next`` at sample 1. After the last touchdown the ZMP ramps
    over ``double_support_s`` to the capture stop q (:func:`capture_stop`) and holds
    there, so the CoM comes to rest over q, between the last two feet (not at their
    midpoint: the next standing horizon, a cart-table one, moves it there). The
    pattern's reference ZMP is the pendulum's own (linear ramps, not the schedule's C1
    blend), so ``zmp_adjustment`` is zero.

    Args:
        t0_s: Now, a touchdown: the start of the horizon's first double support.
        left: Left sole pose.
        right: Right sole pose.
        landed: The foot that has just landed; it supports the first step.
        zmp_now: ZMP now (the executing pattern's), shape (2,).
        steps: At least two planned footsteps, feet alternating.
        config: Walk configuration (``lip_weight_*`` are a and b).
        com_now: CoM at sample 0, shape (2,).
        com_next: CoM that sample 1 must have, shape (2,).
        com_before: CoM one sample before now; ``None`` means at rest.

    Returns:
        The pattern; its schedule's footsteps are the modified places.
    """
    start = time.perf_counter()
    timing = LipTiming.from_config(config)
    tc, dt = timing.tc_s, config.dt_s
    zmp_now = np.asarray(zmp_now, dtype=float)
    x0 = np.asarray(com_now, dtype=float)
    support_xy = (left if landed == "left" else right).xy
    rate = (support_xy - zmp_now) / config.double_support_s
    # Solve x(dt) = com_next for the initial velocity: sample 1 is then continuous.
    reach = np.asarray(com_next) - zmp_now - rate * dt - (x0 - zmp_now) * math.cosh(dt / tc)
    v0 = rate + reach / (tc * math.sinh(dt / tc))

    x, v, q = x0, v0, zmp_now
    shift = np.zeros(2)
    modified: list[Footstep] = []
    modifications: list[tuple[float, float]] = []
    for k, step in enumerate(steps):
        x, v = step_end_state(x, v, q, support_xy, timing)  # at the touchdown of step k
        q = support_xy
        place = step.xy + shift
        best = place
        if k + 1 < len(steps):
            offset, target_v = primitive_in_world(step.xy, steps[k + 1], timing)
            best = modified_foot_place(
                x, v, q, offset, target_v, timing,
                config.lip_weight_position, config.lip_weight_velocity,
                target_follows_foot=True,
            )  # fmt: skip
        shift = shift + best - place
        modified.append(Footstep(step.side, float(best[0]), float(best[1]), step.yaw_rad))
        modifications.append((float(best[0] - place[0]), float(best[1] - place[1])))
        support_xy = best

    schedule = build_schedule(t0_s, left, right, landed, zmp_now, modified, config)
    sampled = sample_schedule(schedule, config)
    n = len(sampled.t)
    com = np.empty((n, 2))
    zmp = np.empty((n, 2))
    last_single = max(i for i, ph in enumerate(schedule.phases) if ph.kind == "single")
    x, v = x0, v0
    for phase in schedule.phases[: last_single + 1]:
        i0 = config.samples(phase.t_start_s - t0_s)
        i1 = config.samples(phase.t_end_s - t0_s)
        duration = phase.t_end_s - phase.t_start_s
        rate = (phase.zmp_end_xy - phase.zmp_start_xy) / duration
        tau = sampled.t[i0:i1] - phase.t_start_s
        com[i0:i1] = pendulum_motion(x, v, phase.zmp_start_xy, rate, tau, tc)[0]
        zmp[i0:i1] = phase.zmp_start_xy + tau[:, None] * rate
        x, v = pendulum_motion(x, v, phase.zmp_start_xy, rate, duration, tc)

    # The stop: ramp from the last support to the capture stop q, then hold q.
    j = config.samples(schedule.phases[last_single].t_end_s - t0_s)
    p0 = schedule.phases[last_single].zmp_end_xy
    # Ramp as fast as any change of support: the divergent component runs away from a
    # slow ramp (over stop_transition_s the capture stop lands beyond the feet).
    ramp_s = config.double_support_s
    q = capture_stop(x, v, p0, ramp_s, tc)
    rate = (q - p0) / ramp_s
    tau = sampled.t[j:] - sampled.t[j]
    ramp = tau <= ramp_s
    com[j:][ramp] = pendulum_motion(x, v, p0, rate, tau[ramp], tc)[0]
    zmp[j:][ramp] = p0 + tau[ramp, None] * rate
    x, v = pendulum_motion(x, v, p0, rate, ramp_s, tc)
    held = tau[~ramp] - ramp_s
    com[j:][~ramp] = pendulum_motion(x, v, q, 0.0, held, tc)[0]
    zmp[j:][~ramp] = q
    sampled = replace(sampled, zmp_reference=zmp.copy())
    before = np.array(com_now if com_before is None else com_before, dtype=float)
    solve_ms = 1e3 * (time.perf_counter() - start)
    return Pattern(
        schedule, sampled, com, zmp, np.zeros(2), solve_ms, before,
        generator="lip", foot_modifications_m=tuple(modifications),
    )  # fmt: skip
