"""Every use of another library's private names, in one place.

The control loop's hot paths call a few private names of mink and numpy, which give
the same numbers as the public calls without their per-call overhead:

* **numpy**: ``numpy.linalg._umath_linalg.solve1``, the gufunc behind
  :func:`numpy.linalg.solve`, without its argument checks and ``errstate``
  (:func:`solve_vector`, used by the torque feedforward);
* **mink**: its compiled Lie-group operations (``mink.configuration._native``), the
  frame tables of ``mink.constants`` (``FRAME_TO_JAC_FUNC``, ``FRAME_TO_POS_ATTR``,
  ``FRAME_TO_XMAT_ATTR``), ``Configuration._resolve_frame_id``,
  ``FrameTask._weighted_residual`` and ``ConfigurationLimit._ball_qposadr``, with which
  :class:`~walker.control.ik.LoopIk` assembles mink's own QP without rebuilding its
  constant parts.

Each has a public fallback, so an upgrade that moves a name makes the loop slower, not
wrong. :func:`missing` says which fast paths fell back; ``tests/unit/test_fast_paths.py``
fails loudly when any did, so that an upgrade that costs the loop its speed is noticed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

try:  # the gufunc behind np.linalg.solve, without its argument checks and errstate
    from numpy.linalg._umath_linalg import solve1 as _solve1
except ImportError:  # pragma: no cover - another numpy layout
    _solve1 = None  # type: ignore[assignment,misc]

try:
    from mink import constants as _mink_constants
    from mink.configuration import _native as mink_native
except ImportError:  # pragma: no cover - another mink layout
    _mink_constants = None  # type: ignore[assignment]
    mink_native = None  # type: ignore[assignment]

__all__ = ["frame_rows", "missing", "mink_direct_qp", "mink_native", "solve_vector", "weighted"]


def solve_vector(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:math:`A^{-1} b` for a square ``A`` (n, n) and ``b`` (n,), as :func:`np.linalg.solve`.

    Raises:
        numpy.linalg.LinAlgError: ``A`` is singular (from the public fallback).
    """
    x = _solve1(A, b, signature="dd->d") if _solve1 is not None else None
    if x is None or not np.isfinite(x).all():
        # np.linalg.solve's own result, or its LinAlgError for a singular A.
        x = np.linalg.solve(A, b)
    return x


def mink_direct_qp(limit: Any) -> bool:
    """Whether :class:`~walker.control.ik.LoopIk` can assemble mink's QP itself for a
    configuration limit: hinge limits only (no ball joints), mink's compiled Lie-group
    operations and frame tables present."""
    return (
        limit.projection_matrix is not None
        and len(getattr(limit, "_ball_qposadr", (None,))) == 0
        and mink_native is not None
        and _mink_constants is not None
    )


def frame_rows(
    configuration: Any, frame_name: Any, frame_type: Any
) -> tuple[int, Callable, Any, Any]:
    """A task frame's id, its MuJoCo Jacobian function, and its position and rotation
    rows of ``configuration.data`` (views, updated by every forward pass)."""
    assert _mink_constants is not None
    frame_id = configuration._resolve_frame_id(frame_name, frame_type)
    data = configuration.data
    return (
        frame_id,
        _mink_constants.FRAME_TO_JAC_FUNC[frame_type],
        getattr(data, _mink_constants.FRAME_TO_POS_ATTR[frame_type])[frame_id],
        getattr(data, _mink_constants.FRAME_TO_XMAT_ATTR[frame_type])[frame_id],
    )


def weighted(task: Any, error: np.ndarray, jacobian: np.ndarray) -> tuple[Any, Any, float]:
    """``task._weighted_residual``: the task's cost-weighted Jacobian, error and its
    Levenberg-Marquardt damping."""
    return task._weighted_residual(error, jacobian)  # type: ignore[no-any-return]


def missing() -> list[str]:
    """The fast paths that this installation lacks (empty: every one is taken)."""
    out = []
    if _solve1 is None:
        out.append("numpy.linalg._umath_linalg.solve1")
    if mink_native is None:
        out.append("mink.configuration._native")
    if _mink_constants is None:
        out.append("mink.constants")
    else:
        for name in ("FRAME_TO_JAC_FUNC", "FRAME_TO_POS_ATTR", "FRAME_TO_XMAT_ATTR"):
            if not hasattr(_mink_constants, name):
                out.append(f"mink.constants.{name}")
    import mink

    if not hasattr(mink.Configuration, "_resolve_frame_id"):
        out.append("mink.Configuration._resolve_frame_id")
    if not hasattr(mink.FrameTask, "_weighted_residual"):
        out.append("mink.FrameTask._weighted_residual")
    return out
