"""The cart-table CoM solver as a tridiagonal system (Nishiwaki et al.).

Sampling the ZMP equation :math:`p = x - (z_c/g)\\,\\ddot x` with period
:math:`\\Delta t` and :math:`\\ddot x_i \\approx (x_{i-1} - 2x_i + x_{i+1})/\\Delta t^2` gives

.. math::

    p_i = a x_{i-1} + b x_i + c x_{i+1}, \\qquad
    a = c = -\\frac{z_c}{g\\Delta t^2}, \\quad b = 1 + \\frac{2 z_c}{g\\Delta t^2}.

The end rows take the boundary conditions: a velocity row replaces
:math:`x_0 = x_1 - v_1\\Delta t` (diagonal ``a + b``, right side ``p_1 + a v_1 \\Delta t``)
and :math:`x_{N+1} = x_N + v_N \\Delta t` (diagonal ``b + c``, right side
``p_N - c v_N \\Delta t``); a Dirichlet row moves a known :math:`a x_0` to the right side.
The system is solved in O(N) with LAPACK's tridiagonal LU (``?gttrf``/``?gttrs``),
factored once per (N, boundary kind) and reused for every right-hand side.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
from scipy.linalg import lapack

from walker.planning.config import DEFAULT_GRAVITY_M_S2

Boundary = Literal["velocity", "position"]


def coefficients(com_height_m: float, dt_s: float, gravity_m_s2: float) -> tuple[float, float]:
    """The off-diagonal ``a`` (= ``c``) and diagonal ``b`` of the ZMP equation rows."""
    a = -com_height_m / (gravity_m_s2 * dt_s * dt_s)
    return a, 1.0 - 2.0 * a


@dataclass(frozen=True)
class TridiagonalFactor:
    """LU factors of a cart-table matrix, from LAPACK ``dgttrf``."""

    n: int
    a: float
    b: float
    start: Boundary
    end: Boundary
    dl: np.ndarray
    d: np.ndarray
    du: np.ndarray
    du2: np.ndarray
    ipiv: np.ndarray

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``A x = rhs`` for one or several right-hand sides (shape (N,) or (N, k))."""
        x, info = lapack.dgttrs(self.dl, self.d, self.du, self.du2, self.ipiv, rhs)
        if info != 0:
            raise np.linalg.LinAlgError(f"dgttrs failed with info={info}")
        return x


def matrix_bands(
    n: int, a: float, b: float, start: Boundary, end: Boundary
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sub-diagonal, diagonal and super-diagonal of the N x N cart-table matrix."""
    d = np.full(n, b)
    if start == "velocity":
        d[0] = a + b
    if end == "velocity":
        d[-1] = b + a
    off = np.full(n - 1, a)
    return off.copy(), d, off.copy()


@lru_cache(maxsize=64)
def factorize(n: int, a: float, b: float, start: Boundary, end: Boundary) -> TridiagonalFactor:
    """Factor the cart-table matrix once; cached by size, coefficients and boundaries."""
    if n < 2:
        raise ValueError(f"the cart-table system needs at least 2 samples, got {n}")
    dl, d, du = matrix_bands(n, a, b, start, end)
    dl, d, du, du2, ipiv, info = lapack.dgttrf(dl, d, du)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgttrf failed with info={info}")
    return TridiagonalFactor(n, a, b, start, end, dl, d, du, du2, ipiv)


def boundary_rhs(
    zmp: np.ndarray,
    a: float,
    dt_s: float,
    start: Boundary,
    end: Boundary,
    start_value: np.ndarray | float,
    end_value: np.ndarray | float,
) -> np.ndarray:
    """The right-hand side p' with the boundary terms folded into its end rows.

    Args:
        zmp: Target ZMP samples p_1..p_N, shape (N,) or (N, k).
        a: Off-diagonal coefficient (a = c).
        dt_s: Sampling period.
        start: ``"velocity"`` (value is v_1) or ``"position"`` (value is x_0).
        end: ``"velocity"`` (value is v_N) or ``"position"`` (value is x_{N+1}).
        start_value: Initial velocity or position, scalar or shape (k,).
        end_value: Terminal velocity or position, scalar or shape (k,).

    Returns:
        p' with the same shape as ``zmp``.
    """
    rhs = np.array(zmp, dtype=float, copy=True)
    if start == "velocity":
        rhs[0] += a * np.asarray(start_value) * dt_s
    else:
        rhs[0] -= a * np.asarray(start_value)
    if end == "velocity":
        rhs[-1] -= a * np.asarray(end_value) * dt_s
    else:
        rhs[-1] -= a * np.asarray(end_value)
    return rhs


def solve_com(
    zmp: np.ndarray,
    com_height_m: float,
    dt_s: float,
    *,
    gravity_m_s2: float = DEFAULT_GRAVITY_M_S2,
    start: Boundary = "velocity",
    end: Boundary = "velocity",
    start_value: np.ndarray | float = 0.0,
    end_value: np.ndarray | float = 0.0,
) -> np.ndarray:
    """CoM samples x_1..x_N that realise the target ZMP samples p_1..p_N.

    Args:
        zmp: Target ZMP, shape (N,) or (N, 2) to solve x and y together.
        com_height_m: Cart height z_c.
        dt_s: Sampling period.
        gravity_m_s2: Gravity.
        start: Boundary condition at the first sample.
        end: Boundary condition at the last sample.
        start_value: v_1 (velocity) or x_0 (position).
        end_value: v_N (velocity) or x_{N+1} (position).

    Returns:
        The CoM samples, the same shape as ``zmp``.
    """
    zmp = np.asarray(zmp, dtype=float)
    a, b = coefficients(com_height_m, dt_s, gravity_m_s2)
    factor = factorize(zmp.shape[0], a, b, start, end)
    return factor.solve(boundary_rhs(zmp, a, dt_s, start, end, start_value, end_value))


def zmp_of_com(
    com: np.ndarray,
    com_height_m: float,
    dt_s: float,
    *,
    gravity_m_s2: float = DEFAULT_GRAVITY_M_S2,
    before: np.ndarray | float | None = None,
    after: np.ndarray | float | None = None,
) -> np.ndarray:
    """The cart-table ZMP of sampled CoM motion, :math:`p_i = a x_{i-1} + b x_i + c x_{i+1}`.

    Args:
        com: CoM samples x_1..x_N, shape (N,) or (N, k).
        com_height_m: Cart height z_c.
        dt_s: Sampling period.
        gravity_m_s2: Gravity.
        before: x_0; defaults to x_1 (zero velocity at the start).
        after: x_{N+1}; defaults to x_N (zero velocity at the end).

    Returns:
        ZMP samples, the shape of ``com``.
    """
    com = np.asarray(com, dtype=float)
    a, b = coefficients(com_height_m, dt_s, gravity_m_s2)
    x0 = com[0] if before is None else before
    xn = com[-1] if after is None else after
    padded = np.concatenate(
        [
            np.asarray(x0)[None] * np.ones_like(com[:1]),
            com,
            np.asarray(xn)[None] * np.ones_like(com[:1]),
        ]
    )
    return a * padded[:-2] + b * padded[1:-1] + a * padded[2:]
