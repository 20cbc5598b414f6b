"""The pattern generator's interface, where a plugin looks for it beside the other
stages': it lives in :mod:`walker.planning.generator`, with the planner that calls it."""

from walker.planning.generator import (
    Corrector,
    GeneratorComponent,
    GeneratorContext,
    GeneratorFactory,
    PatternRequest,
)

__all__ = [
    "Corrector",
    "GeneratorComponent",
    "GeneratorContext",
    "GeneratorFactory",
    "PatternRequest",
]
