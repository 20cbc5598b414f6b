"""walker's own pattern generators as components (:mod:`walker.planning.generator`).

* ``cart_table``: Nishiwaki's tridiagonal solve of the cart-table ZMP equation
  (:func:`~walker.planning.pattern.solve_pattern`), with the multi-body correction;
* ``lip``: the book's 3D-LIP generator with walk primitives and modified foot placement
  (:mod:`walker.planning.lip`), uncorrected; the transitions it cannot make (a start
  from standing, a stop announced one step ahead) fall back to the uncorrected
  cart-table solve.
"""

from __future__ import annotations

from typing import Any

from walker.planning import lip
from walker.planning.generator import GeneratorContext, GeneratorFactory, PatternRequest
from walker.planning.pattern import Pattern, solve_pattern
from walker.planning.schedule import build_schedule, sample_schedule


class CartTableGenerator:
    """The cart-table generator (``cart_table``).

    Args:
        params: Unused (its parameters are the ``[walk]`` table's).
        context: The walk and the multi-body corrector.
    """

    def __init__(self, params: Any, context: GeneratorContext) -> None:
        self.config = context.config
        self.corrector = context.corrector

    def solve(self, request: PatternRequest) -> Pattern:
        """The tridiagonal solve of the request's horizon, then the correction."""
        r = request
        schedule = build_schedule(
            r.t_s,
            r.left,
            r.right,
            r.landed,
            r.zmp_now_xy,
            list(r.steps),
            self.config,
            r.lead_in_s,
        )
        sampled = sample_schedule(schedule, self.config, r.limits)
        pattern, solver = solve_pattern(
            schedule, sampled, self.config, r.com_now_xy, r.com_next_xy, r.com_before_xy
        )
        if self.corrector is not None:
            pattern = self.corrector(pattern, solver)
        return pattern


class LipGenerator:
    """The book's 3D-LIP generator (``lip``), weights ``walk.lip_weight_*``.

    Args:
        params: Unused (its weights are the ``[walk]`` table's).
        context: The walk (its corrector is not applied).
    """

    def __init__(self, params: Any, context: GeneratorContext) -> None:
        self.config = context.config
        self.transitions = CartTableGenerator(None, GeneratorContext(context.config, None))

    def solve(self, request: PatternRequest) -> Pattern:
        """The pendulum's horizon, or the uncorrected cart-table one for transitions
        and for a lengthened first double support (the pendulum's primitives assume the
        walk's own)."""
        r = request
        landed = r.landed if r.lead_in_s is None else None
        if landed is not None and lip.uses_pendulum(landed, list(r.steps)):
            return lip.solve_lip_pattern(
                r.t_s, r.left, r.right, landed, r.zmp_now_xy, list(r.steps), self.config,
                r.com_now_xy, r.com_next_xy, r.com_before_xy,
            )  # fmt: skip
        return self.transitions.solve(r)


BUILTIN: dict[str, GeneratorFactory] = {"cart_table": CartTableGenerator, "lip": LipGenerator}
"""walker's own generators by name: what the planner uses when no factory is handed in
(the registry, :data:`walker.components.GENERATORS`, lists the same under these names)."""
