"""Small-vector helpers for the control loop's hot path."""

from __future__ import annotations

import math

import numpy as np


def norm(v: np.ndarray) -> float:
    """``float(np.linalg.norm(v))`` of a 1-D float64 array, bit for bit.

    For a real vector with no ``ord`` or ``axis``, numpy computes ``sqrt(v.dot(v))``;
    this is that, without the argument handling (0.7 against 2.0 us on a 3-vector).
    """
    return math.sqrt(v.dot(v))
