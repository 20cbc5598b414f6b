"""A walking pattern over one horizon: the cart-table CoM that realises the ZMP.

The new pattern must start where the executing one is: sample 0 is "now" with the CoM
:math:`x_0` known, and sample 1 must equal the executing pattern's next sample
:math:`x_1^{old}`, so that position, discrete velocity and the ZMP at sample 0 are all
continuous. The tridiagonal solve fixes only :math:`x_0` (a Dirichlet row) and the
terminal velocity; the second start condition is met by adding a bounded ZMP
adjustment :math:`\\alpha\\,\\varphi(t)` near the start,

.. math::

    \\varphi(t) = \\frac{t}{\\tau} e^{1 - t/\\tau},

with :math:`\\alpha` (one per axis) solved in closed form from one extra tridiagonal
solve. It is the price of the divergent part of the motion: a change of the future
footsteps has to be paid for by moving the ZMP now (docs/method.md, "The start adjustment").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from walker.planning import cart_table
from walker.planning.config import WalkConfig
from walker.planning.schedule import SampledSchedule, Schedule

ADJUSTMENT_TAU_S = 0.1


@dataclass(frozen=True)
class Pattern:
    """One horizon of the walking pattern, sampled every ``dt_s`` from ``t[0]``.

    Attributes:
        schedule: The phases and footsteps of the horizon.
        sampled: The sampled reference ZMP, sole poses and support codes.
        com: Cart (CoM) position x, y; shape (N, 2). The pelvis follows it.
        zmp_planned: ZMP the pattern realises: reference plus start adjustment; (N, 2).
        adjustment_xy: Coefficient alpha of the start adjustment per axis, m.
        solve_ms: Wall time of the cart-table solve.
        com_before: CoM one sample before ``t[0]`` (from the executing pattern), so that
            accelerations at sample 0 are central differences too; shape (2,).
        correction: ZMP error of each multi-body correction iteration (filled by the
            corrector; empty when uncorrected).
        generator: Which generator made it: ``"cart_table"`` or ``"lip"``
            (:mod:`walker.planning.lip`, which meets both start conditions exactly and
            leaves ``adjustment_xy`` zero).
        foot_modifications_m: One (dx, dy) per ``schedule.steps``: how far the LIP
            generator moved that foot place from the planned one (:math:`p^* - p`);
            empty for the cart-table generator, which places the ZMP where planned.
        pelvis_drop_m: How far the pelvis comes down below its walking height at each
            sample where a leg would stretch beyond its reach, shape (N,), m
            (:mod:`walker.control.leg_stretch`, set by the multi-body correction);
            ``None``: nowhere.
    """

    schedule: Schedule
    sampled: SampledSchedule
    com: np.ndarray
    zmp_planned: np.ndarray
    adjustment_xy: np.ndarray
    solve_ms: float
    com_before: np.ndarray
    correction: tuple[dict, ...] = field(default=())
    generator: str = "cart_table"
    foot_modifications_m: tuple[tuple[float, float], ...] = ()
    pelvis_drop_m: np.ndarray | None = None

    @property
    def t(self) -> np.ndarray:
        """Sample times, shape (N,)."""
        return self.sampled.t

    @property
    def dt_s(self) -> float:
        """Sampling period."""
        return float(self.t[1] - self.t[0])

    def index(self, t_s: float) -> int:
        """Sample index of time ``t_s``, clamped to the horizon."""
        i = int(round((t_s - self.t[0]) / self.dt_s))
        return min(max(i, 0), len(self.t) - 1)

    def com_velocity(self) -> np.ndarray:
        """CoM velocity by central differences, shape (N, 2)."""
        return np.gradient(self.com, self.dt_s, axis=0)

    @property
    def zmp_adjustment(self) -> np.ndarray:
        """The start adjustment alone, zmp_planned - zmp_reference, shape (N, 2)."""
        return self.zmp_planned - self.sampled.zmp_reference


def adjustment_shape(n: int, dt_s: float, tau_s: float = ADJUSTMENT_TAU_S) -> np.ndarray:
    """:math:`\\varphi(t_i)` for samples i = 0..n-1; zero at i = 0, peak 1 at tau."""
    t = dt_s * np.arange(n)
    return (t / tau_s) * np.exp(1.0 - t / tau_s)


@dataclass(frozen=True)
class StartConstrainedSolver:
    """Solves the cart-table system with x_0 given and x_1 matched by the adjustment.

    The unknowns are samples 1..N-1 (a Dirichlet row at the start, zero terminal
    velocity at the end). Both axes are solved together.
    """

    config: WalkConfig
    n: int
    phi: np.ndarray
    factor: cart_table.TridiagonalFactor
    response: np.ndarray  # A^-1 phi[1:], shape (n - 1,)

    @classmethod
    def create(cls, config: WalkConfig, n: int) -> StartConstrainedSolver:
        """Factor once for a horizon of ``n`` samples."""
        a, b = cart_table.coefficients(config.z_c_m, config.dt_s, config.gravity_m_s2)
        factor = cart_table.factorize(n - 1, a, b, "position", "velocity")
        phi = adjustment_shape(n, config.dt_s)
        response = factor.solve(phi[1:].copy())
        return cls(config, n, phi, factor, response)

    def solve(
        self, zmp: np.ndarray, x0: np.ndarray, x1: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """CoM samples 0..N-1 realising ``zmp[1:] + alpha * phi[1:]`` with x_1 = ``x1``.

        Args:
            zmp: Target ZMP samples 0..N-1, shape (N, 2); sample 0 is not used.
            x0: CoM at sample 0, shape (2,).
            x1: Required CoM at sample 1, shape (2,).

        Returns:
            (com of shape (N, 2), alpha of shape (2,)).
        """
        a = self.factor.a
        rhs = cart_table.boundary_rhs(zmp[1:], a, self.config.dt_s, "position", "velocity", x0, 0.0)
        free = self.factor.solve(rhs)
        alpha = (x1 - free[0]) / self.response[0]
        com = np.empty((self.n, 2))
        com[0] = x0
        com[1:] = free + self.response[:, None] * alpha[None, :]
        return com, alpha


def solve_pattern(
    schedule: Schedule,
    sampled: SampledSchedule,
    config: WalkConfig,
    com_now: np.ndarray,
    com_next: np.ndarray,
    com_before: np.ndarray | None = None,
) -> tuple[Pattern, StartConstrainedSolver]:
    """The CoM pattern of a horizon, continuous with the executing one.

    Args:
        schedule: Phases of the horizon.
        sampled: Its sampling (``sample_schedule``).
        config: Walk configuration.
        com_now: CoM x, y at sample 0.
        com_next: CoM x, y that sample 1 must have (the executing pattern's next sample;
            equal to ``com_now`` when starting from rest).
        com_before: CoM one sample before now; ``None`` means at rest (``com_now``).

    Returns:
        The pattern and the factored solver (reused by the multi-body correction).
    """
    start = time.perf_counter()
    solver = StartConstrainedSolver.create(config, len(sampled.t))
    com, alpha = solver.solve(sampled.zmp_reference, np.asarray(com_now), np.asarray(com_next))
    zmp_planned = sampled.zmp_reference + solver.phi[:, None] * alpha[None, :]
    solve_ms = 1e3 * (time.perf_counter() - start)
    before = np.array(com_now if com_before is None else com_before, dtype=float)
    return Pattern(schedule, sampled, com, zmp_planned, alpha, solve_ms, before), solver


def apply_correction(
    pattern: Pattern, solver: StartConstrainedSolver, zmp_multibody: np.ndarray
) -> Pattern:
    """One multi-body correction step, :math:`x := x - A^{-1}(p^* - p_d)`.

    The change keeps x_0 and x_1 (so the pattern stays continuous with the executing
    one); the start adjustment that this needs is added to ``zmp_planned``.

    Args:
        pattern: The pattern whose multi-body ZMP was evaluated.
        solver: The factored solver of this horizon.
        zmp_multibody: :math:`p^*`, the multi-body ZMP at every sample, shape (N, 2).

    Returns:
        The corrected pattern.
    """
    error = zmp_multibody - pattern.zmp_planned
    zero = np.zeros(2)
    delta, beta = solver.solve(error, zero, zero)
    return replace(
        pattern,
        com=pattern.com - delta,
        zmp_planned=pattern.zmp_planned - solver.phi[:, None] * beta[None, :],
        adjustment_xy=pattern.adjustment_xy - beta,
    )
