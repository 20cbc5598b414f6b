"""The pattern generator's interface: a horizon of CoM motion from footsteps.

At every regeneration (every touchdown, and when a walk starts from standing) the
online planner (:class:`~walker.planning.online.OnlinePlanner`) has landed the step,
planned up to three new footsteps from the newest command, and asks the generator for
the new horizon: ``(old pattern's state at t, new steps) -> new pattern``. The new
pattern must start where the executing one is: its CoM at sample 0 is
``request.com_now_xy`` and at sample 1 ``request.com_next_xy`` (so that position and
velocity stay continuous), sampled every ``config.dt_s`` from ``request.t_s``.

Frames and units: ground-plane points in the world frame, m; times in s; footstep
headings in rad. The generator is pure numpy: it must not import MuJoCo (the
multi-body correction, which needs it, is handed in as ``context.corrector``).

Call order: the factory is called once per planner (once per simulation reset); then
:meth:`GeneratorComponent.solve` once per regeneration, in time order, the first at
``t_s = 0`` with no steps (standing).

**The factory** (entry point group ``walker.generators``) is called as
``factory(params, context)`` with a :class:`GeneratorContext`; ``params`` comes from the
scenario's ``[walk.<generator>]`` table through the factory's ``Params`` (see
:mod:`walker.components.stabilizer`), ``None`` without one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from walker.planning.config import WalkConfig
from walker.planning.footsteps import Footstep, Side, StepLimits
from walker.planning.pattern import Pattern, StartConstrainedSolver

Corrector = Callable[[Pattern, StartConstrainedSolver], Pattern]
"""The multi-body ZMP correction of a cart-table pattern (needs the solver to re-solve)."""


@dataclass(frozen=True)
class GeneratorContext:
    """What a generator knows when it is built.

    Attributes:
        config: The walk (timing, geometry, the cart height resolved on the model).
        corrector: The multi-body correction that walker's ``cart_table`` applies to
            every pattern, or ``None`` (planning without a model).
    """

    config: WalkConfig
    corrector: Corrector | None


@dataclass(frozen=True)
class PatternRequest:
    """One regeneration's problem.

    Attributes:
        t_s: The new horizon's start, s.
        left: The left sole on the floor now.
        right: The right sole on the floor now.
        landed: The side that landed last (its sole supports the first new step), or
            ``None`` when standing (the walk starts with the initial double support).
        zmp_now_xy: The executing pattern's ZMP now, shape (2,), m.
        steps: The new footsteps, in order (empty: stand).
        com_now_xy: The CoM at sample 0, shape (2,), m.
        com_next_xy: The CoM at sample 1, shape (2,), m.
        com_before_xy: The CoM one sample before ``t_s``, shape (2,), m; ``None`` at rest.
        limits: The robot's step limits: its soles and their clearance, which every
            swing keeps from the support sole (``None``: the swing is not checked).
        lead_in_s: The first double support's duration, when not the walk's
            ``double_support_s``: the loop lengthens it while the foot that landed is
            still in the air (``[stabilizer] late_touchdown_wait_s``); ``None``
            otherwise. A generator that cannot honour it plans its own.
    """

    t_s: float
    left: Footstep
    right: Footstep
    landed: Side | None
    zmp_now_xy: np.ndarray
    steps: Sequence[Footstep]
    com_now_xy: np.ndarray
    com_next_xy: np.ndarray
    com_before_xy: np.ndarray | None
    limits: StepLimits | None = None
    lead_in_s: float | None = None


@runtime_checkable
class GeneratorComponent(Protocol):
    """A pattern generator."""

    def solve(self, request: PatternRequest) -> Pattern:
        """The new horizon (see the module's start conditions)."""
        ...


GeneratorFactory = Callable[[Any, GeneratorContext], GeneratorComponent]
"""What a generator's entry point names: ``factory(params, context)``."""
