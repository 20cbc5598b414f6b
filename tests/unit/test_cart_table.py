"""The cart-table tridiagonal solver: residuals, boundary rows and the analytic LIPM solution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.planning import cart_table
from walker.planning.cart_table import Boundary

COM_HEIGHT_M = 0.8  # the book's z_c
GRAVITY_M_S2 = 9.81
DT_S = 0.005
ROUND_OFF_M = 1e-9  # A x - p' and boundary residuals
BOUNDARIES: list[tuple[Boundary, Boundary]] = [
    ("velocity", "velocity"),
    ("velocity", "position"),
    ("position", "velocity"),
    ("position", "position"),
]


def dense_matrix(n: int, start: Boundary, end: Boundary) -> np.ndarray:
    """The cart-table matrix assembled independently of the solver (docs/method.md)."""
    a, b = cart_table.coefficients(COM_HEIGHT_M, DT_S, GRAVITY_M_S2)
    A = np.diag(np.full(n, b)) + np.diag(np.full(n - 1, a), 1) + np.diag(np.full(n - 1, a), -1)
    if start == "velocity":
        A[0, 0] = a + b
    if end == "velocity":
        A[-1, -1] = b + a
    return A


def test_coefficients_match_the_discrete_zmp_equation() -> None:
    a, b = cart_table.coefficients(COM_HEIGHT_M, DT_S, GRAVITY_M_S2)
    expected_a = -COM_HEIGHT_M / (GRAVITY_M_S2 * DT_S**2)
    assert a == pytest.approx(expected_a, rel=1e-15)
    assert b == pytest.approx(1.0 + 2.0 * COM_HEIGHT_M / (GRAVITY_M_S2 * DT_S**2), rel=1e-15)
    # A constant CoM has zero acceleration: its ZMP is the CoM itself (a + b + c = 1).
    assert 2.0 * a + b == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(("start", "end"), BOUNDARIES)
def test_residual_of_the_tridiagonal_system_is_round_off(start: Boundary, end: Boundary) -> None:
    rng = np.random.default_rng(7)
    n = 400
    zmp = rng.uniform(-0.1, 0.1, size=(n, 2))
    start_value = rng.uniform(-0.3, 0.3, size=2)
    end_value = rng.uniform(-0.3, 0.3, size=2)
    com = cart_table.solve_com(
        zmp,
        COM_HEIGHT_M,
        DT_S,
        start=start,
        end=end,
        start_value=start_value,
        end_value=end_value,
    )
    a, _ = cart_table.coefficients(COM_HEIGHT_M, DT_S, GRAVITY_M_S2)
    rhs = cart_table.boundary_rhs(zmp, a, DT_S, start, end, start_value, end_value)
    residual = dense_matrix(n, start, end) @ com - rhs
    assert np.max(np.abs(residual)) < ROUND_OFF_M


@pytest.mark.parametrize(("start", "end"), BOUNDARIES)
def test_boundary_rows_hold_through_the_zmp_equation(start: Boundary, end: Boundary) -> None:
    """With x_0 and x_{N+1} from the boundary conditions, every row is p = a x + b x + c x."""
    rng = np.random.default_rng(11)
    n = 300
    zmp = rng.uniform(-0.1, 0.1, size=n)
    start_value, end_value = 0.25, -0.15
    com = cart_table.solve_com(
        zmp,
        COM_HEIGHT_M,
        DT_S,
        start=start,
        end=end,
        start_value=start_value,
        end_value=end_value,
    )
    # Velocity rows: x_0 = x_1 - v_1 dt and x_{N+1} = x_N + v_N dt; Dirichlet rows: given.
    before = com[0] - start_value * DT_S if start == "velocity" else start_value
    after = com[-1] + end_value * DT_S if end == "velocity" else end_value
    reconstructed = cart_table.zmp_of_com(com, COM_HEIGHT_M, DT_S, before=before, after=after)
    assert np.max(np.abs(reconstructed - zmp)) < ROUND_OFF_M
    if start == "velocity":
        velocity_m_s = (com[0] - before) / DT_S
        assert velocity_m_s == pytest.approx(start_value, abs=1e-9)


def test_two_axes_solve_like_two_separate_solves() -> None:
    rng = np.random.default_rng(3)
    zmp = rng.uniform(-0.1, 0.1, size=(200, 2))
    both = cart_table.solve_com(zmp, COM_HEIGHT_M, DT_S, start_value=np.array([0.1, -0.2]))
    x = cart_table.solve_com(zmp[:, 0], COM_HEIGHT_M, DT_S, start_value=0.1)
    y = cart_table.solve_com(zmp[:, 1], COM_HEIGHT_M, DT_S, start_value=-0.2)
    assert np.max(np.abs(both - np.stack([x, y], axis=1))) < ROUND_OFF_M


def test_constant_zmp_gives_the_com_resting_over_it() -> None:
    zmp = np.full(100, 0.05)
    com = cart_table.solve_com(zmp, COM_HEIGHT_M, DT_S)
    assert np.max(np.abs(com - 0.05)) < ROUND_OFF_M


def test_dirichlet_start_holds() -> None:
    """A position row: x_0 known; the solution continues from it smoothly."""
    n = 200
    x0 = 0.03
    zmp = np.zeros(n)
    com = cart_table.solve_com(zmp, COM_HEIGHT_M, DT_S, start="position", start_value=x0)
    a, b = cart_table.coefficients(COM_HEIGHT_M, DT_S, GRAVITY_M_S2)
    first_row_m = a * x0 + b * com[0] + a * com[1]
    assert abs(first_row_m - zmp[0]) < ROUND_OFF_M
    # The bounded solution decays from x_0 towards the ZMP: x_1 < x_0 and no overshoot.
    assert 0.0 < com[0] < x0
    assert np.all(np.diff(com) <= 0.0)


def test_factorization_is_cached_and_rejects_tiny_systems() -> None:
    a, b = cart_table.coefficients(COM_HEIGHT_M, DT_S, GRAVITY_M_S2)
    assert cart_table.factorize(50, a, b, "velocity", "velocity") is cart_table.factorize(
        50, a, b, "velocity", "velocity"
    )
    with pytest.raises(ValueError, match="at least 2 samples"):
        cart_table.factorize(1, a, b, "velocity", "velocity")


def lipm_step_error(dt_s: float, horizon_s: float = 8.0, step_m: float = 0.1) -> float:
    """Max error against the bounded LIPM solution for a ZMP step d at T/2.

    The bounded solution of x'' = w^2 (x - p) for p = 0 before T/2 and d after is
    x = d/2 e^{w (t - T/2)} before and d - d/2 e^{-w (t - T/2)} after. The sample at
    the jump takes the mean d/2 (the second difference there averages the one-sided
    accelerations; the full value d would make the error first order). Compared within
    1 s of the step, 3 s from the ends, where the end rows' influence is ~e^{-w 3 s}.
    """
    omega = math.sqrt(GRAVITY_M_S2 / COM_HEIGHT_M)
    n = int(round(horizon_s / dt_s))
    t = dt_s * np.arange(1, n + 1)
    t_step = 0.5 * horizon_s
    zmp = np.where(t < t_step, 0.0, step_m)
    zmp[np.isclose(t, t_step)] = 0.5 * step_m
    com = cart_table.solve_com(zmp, COM_HEIGHT_M, dt_s)
    u = t - t_step
    exact = np.where(
        u < 0.0, 0.5 * step_m * np.exp(omega * u), step_m - 0.5 * step_m * np.exp(-omega * u)
    )
    middle = np.abs(u) <= 1.0
    return float(np.max(np.abs(com - exact)[middle]))


def test_error_against_the_lipm_solution_falls_at_second_order() -> None:
    steps_s = (0.02, 0.01, 0.005)
    errors_m = [lipm_step_error(dt) for dt in steps_s]
    orders = [math.log2(errors_m[k] / errors_m[k + 1]) for k in range(2)]
    message = f"errors {errors_m} m at dt {steps_s} s: observed orders {orders}"
    assert all(1.8 <= p <= 2.2 for p in orders), message
    assert errors_m[-1] < 1e-4, message  # 0.1 mm at the control period, for a 0.1 m step
