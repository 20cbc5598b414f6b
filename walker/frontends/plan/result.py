"""The offline pattern of a scenario, as ``walker plan`` returns it: :class:`PlanResult`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from walker.frontends.results import json_number


@dataclass(frozen=True)
class PlanResult:
    """The offline pattern of a scenario's command timeline (``walker plan``).

    Attributes:
        scenario: The scenario's name.
        duration_s: Planned time span, s.
        dt_s: Sampling period of the pattern, s.
        com_height_m: Cart height z_c, m.
        steps: Footsteps that landed before ``duration_s``.
        solve_ms: Median wall time of the cart-table CoM solve per regeneration, ms.
        regeneration_ms: Median wall time of a full three-step regeneration, multi-body
            correction included, ms (NaN when the scenario never plans three steps).
        cart_table_3steps_us: Median wall time of the CoM solve alone for a three-step
            horizon, µs.
        correction: ZMP error per correction iteration (0 = uncorrected) of the first
            three-step regeneration while walking.
        correction_all: ``{t, steps, correction}`` of every regeneration.
        footsteps: The landed footsteps, ``{side, x, y, yaw, t_touchdown}``.
        stance: The initial left and right soles, ``{side, x, y, yaw}``.
        adjustment_max_mm: Largest start adjustment of the ZMP over the executed parts.
        samples: The executed parts of the regenerations, stitched: arrays ``t`` (N,),
            ``zmp_reference``, ``zmp_planned``, ``zmp_planned_before`` (the uncorrected
            pattern's), ``com`` (cart), ``zmp_multibody_before`` and
            ``zmp_multibody_after`` (the multi-body ZMP of the uncorrected and the
            corrected pattern), all (N, 2), ``left_foot`` and ``right_foot`` (N, 4: x,
            y, z, yaw) and ``support`` (N,: 0 double, 1 left, 2 right).
        generator: ``"cart_table"`` (multi-body corrected) or ``"lip"`` (uncorrected).
        book: The walk is the book's example parameters (:data:`BOOK_CONFIG`), not the
            scenario's.
        evaluation_com_height_m: CoM height of the multi-body evaluation (the pelvis
            follows the CoM there); below ``com_height_m`` where the legs do not reach.
        zmp_error: Planned against multi-body ZMP over the walk (first lift-off to last
            touchdown), mm: ``before_rms_mm``, ``before_max_mm`` (uncorrected pattern)
            and ``after_rms_mm``, ``after_max_mm`` (corrected; NaN for the LIP).
        modification_max_mm: Largest foot-place modification p* − p of a landed step
            (0 for the cart-table generator), mm.
        modification_median_mm: Its median over the landed steps, mm.
        generation_ms: Median wall time of a three-step regeneration made by this
            generator while walking (``Regeneration.total_ms``: for the cart-table, with
            its :data:`PLAN_CORRECTION_ITERATIONS` corrections and a final evaluation).
        leg_extension_mm: Largest excess of a hip-ankle distance over thigh + shank
            along the evaluated patterns (:func:`leg_extension_m`); positive: the IK
            stretched a leg straight there, so the multi-body motion misses the pattern.
    """

    scenario: str
    duration_s: float
    dt_s: float
    com_height_m: float
    steps: int
    solve_ms: float
    regeneration_ms: float
    cart_table_3steps_us: float
    correction: tuple[dict[str, float], ...]
    correction_all: tuple[dict[str, Any], ...]
    footsteps: tuple[dict[str, Any], ...]
    stance: tuple[dict[str, Any], ...]
    adjustment_max_mm: float
    samples: dict[str, np.ndarray]
    generator: str = "cart_table"
    book: bool = False
    evaluation_com_height_m: float = math.nan
    zmp_error: dict[str, float] = field(default_factory=dict)
    modification_max_mm: float = 0.0
    modification_median_mm: float = 0.0
    generation_ms: float = math.nan
    leg_extension_mm: float = math.nan

    def as_dict(self, samples: bool = True) -> dict[str, Any]:
        """Plain JSON-ready values (arrays as lists, NaN as ``None``).

        Args:
            samples: Include the stitched samples (the bulk of the output).
        """
        out: dict[str, Any] = {}
        for name in (
            "scenario", "duration_s", "dt_s", "com_height_m", "steps", "solve_ms",
            "regeneration_ms", "cart_table_3steps_us", "adjustment_max_mm", "generator",
            "book", "evaluation_com_height_m", "modification_max_mm",
            "modification_median_mm", "generation_ms", "leg_extension_mm",
        ):  # fmt: skip
            out[name] = json_number(getattr(self, name))
        out["zmp_error"] = {k: json_number(v) for k, v in self.zmp_error.items()}
        out["correction"] = [dict(c) for c in self.correction]
        out["correction_all"] = [dict(c) for c in self.correction_all]
        out["footsteps"] = [dict(s) for s in self.footsteps]
        out["stance"] = [dict(s) for s in self.stance]
        if samples:
            out["samples"] = {k: v.tolist() for k, v in self.samples.items()}
        return out
