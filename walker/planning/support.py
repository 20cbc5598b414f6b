"""Which soles a walk stands on: the schedule's support codes as a named type."""

from __future__ import annotations

import enum

from walker.planning.footsteps import Side


class SupportPhase(enum.IntEnum):
    """Which soles the plan stands on; the values are the schedule's support codes."""

    DOUBLE = 0
    LEFT = 1
    RIGHT = 2

    @property
    def label(self) -> str:
        """``"double"``, ``"left"`` or ``"right"`` (the log's ``support`` field)."""
        return _LABELS[self]

    def supports(self, side: Side) -> bool:
        """Whether the plan has ``side`` on the ground in this phase."""
        return self is SupportPhase.DOUBLE or _LABELS[self] == side


# Read every control period: made once rather than from the member's name each time.
_LABELS = {phase: phase.name.lower() for phase in SupportPhase}
