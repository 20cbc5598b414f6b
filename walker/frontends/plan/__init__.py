"""``walker plan``: a scenario's walking pattern generated offline, without physics.

The planner follows the command timeline as the control loop would, jumping from one
regeneration instant to the next, and every new pattern gets the full multi-body
correction; the executed parts are stitched for ``walker plan --plot`` and its figures.

The package: :mod:`.result` (:class:`PlanResult`), :mod:`.regenerations` (the
regeneration instants, the walk configuration, the home stance), :mod:`.reach` (leg
extension, the evaluation height), :mod:`.zmp_error` (planned against multi-body ZMP)
and :mod:`.generate` (:func:`plan_scenario`, :func:`plan_generators`).
"""

from walker.frontends.plan.generate import (
    CART_TABLE_REPEATS,
    PLAN_CORRECTION_ITERATIONS,
    plan_generators,
    plan_scenario,
)
from walker.frontends.plan.reach import (
    REACH_MARGIN_M,
    REACH_STEP_M,
    evaluation_height,
    leg_extension_m,
    reachable_com_height,
)
from walker.frontends.plan.reach import _uncorrected_patterns as _uncorrected_patterns
from walker.frontends.plan.regenerations import (
    generation_ms,
    home_stance,
    offline_regenerations,
    plan_config,
)
from walker.frontends.plan.result import (
    PlanResult,
)
from walker.frontends.plan.zmp_error import (
    walk_span,
    walk_zmp_error,
)

__all__ = [
    "CART_TABLE_REPEATS",
    "PLAN_CORRECTION_ITERATIONS",
    "PlanResult",
    "REACH_MARGIN_M",
    "REACH_STEP_M",
    "evaluation_height",
    "generation_ms",
    "home_stance",
    "leg_extension_m",
    "offline_regenerations",
    "plan_config",
    "plan_generators",
    "plan_scenario",
    "reachable_com_height",
    "walk_span",
    "walk_zmp_error",
]
