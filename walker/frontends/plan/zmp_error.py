"""Planned against multi-body ZMP over the walk, first lift-off to last touchdown."""

from __future__ import annotations

import math

import numpy as np

from walker.planning.cart_table import zmp_of_com


def walk_span(support: np.ndarray) -> slice:
    """The samples from the first lift-off to the last touchdown (all when standing)."""
    single = np.flatnonzero(support != 0)
    if not len(single):
        return slice(0, len(support))
    return slice(int(single[0]), int(single[-1]) + 1)


def _error_mm(planned: np.ndarray, multibody: np.ndarray) -> tuple[float, float]:
    error = 1e3 * np.linalg.norm(multibody - planned, axis=1)
    return float(np.sqrt(np.mean(error**2))), float(np.max(error))


def walk_zmp_error(
    samples: dict[str, np.ndarray],
    corrected: bool,
    com_height_m: float,
    evaluation_com_height_m: float,
    dt_s: float,
) -> dict[str, float]:
    """Planned against multi-body ZMP over the walk (:func:`walk_span`), RMS and max, mm.

    ``before_*`` compares the uncorrected pattern's planned ZMP with its multi-body ZMP,
    ``after_*`` the corrected pattern's (NaN when ``corrected`` is false).
    ``height_mismatch_rms_mm`` is the part a cart alone would show when evaluated at
    another height than planned: the cart-table ZMP of the CoM at the evaluation height
    against the one at the cart height (0 when they are equal).
    """
    span = walk_span(samples["support"])
    before = _error_mm(samples["zmp_planned_before"][span], samples["zmp_multibody_before"][span])
    after = (
        _error_mm(samples["zmp_planned"][span], samples["zmp_multibody_after"][span])
        if corrected
        else (math.nan, math.nan)
    )
    com = samples["com"]
    mismatch = _error_mm(
        zmp_of_com(com, com_height_m, dt_s)[span],
        zmp_of_com(com, evaluation_com_height_m, dt_s)[span],
    )
    return {
        "before_rms_mm": before[0],
        "before_max_mm": before[1],
        "after_rms_mm": after[0],
        "after_max_mm": after[1],
        "height_mismatch_rms_mm": mismatch[0],
    }
