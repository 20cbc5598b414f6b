"""Random joystick timelines over the whole command envelope, for sweeps.

:func:`random_commands` draws a timeline of :class:`~walker.scenario.CommandEvent`
from a seeded :class:`numpy.random.Generator`: the first command at ``t = 0``, then a
new one after an interval drawn uniformly from ``interval_s``, until ``duration_s``.
Each command is a stop with probability ``stop_probability``, otherwise sx, sy and
stheta are drawn uniformly and independently from their ranges (by default the whole
:class:`~walker.planning.footsteps.StepLimits` envelope: sx -0.2..0.3 m, sy
0.14..0.30 m, stheta +-30 deg). The same seed gives the same timeline on every
machine (NumPy's PCG64 stream is stable across platforms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker.errors import FieldError
from walker.planning.footsteps import StepLimits, WalkParameters
from walker.scenario import CommandEvent

_LIMITS = StepLimits()


INTERVAL_MIN_S = 0.1
"""The shortest time between two random commands, s: the planner reads the newest
command once a step, so faster changes only add events."""


@dataclass(frozen=True)
class RandomJoystick:
    """The ranges a random joystick draws from (the ``[random_joystick]`` table).

    Attributes:
        runs: Runs (cases) per point of the sweep's grid.
        duration_s: Simulated time of each run, s.
        sx_m: (min, max) forward step, m.
        sy_m: (min, max) distance between the feet, m.
        stheta_deg: (min, max) heading change per step, deg.
        stop_probability: Chance that a command is a stop.
        interval_s: (min, max) time between two commands, s.
    """

    runs: int = 1
    duration_s: float = 30.0
    sx_m: tuple[float, float] = (_LIMITS.sx_min_m, _LIMITS.sx_max_m)
    sy_m: tuple[float, float] = (_LIMITS.sy_min_m, _LIMITS.sy_max_m)
    stheta_deg: tuple[float, float] = (
        -math.degrees(_LIMITS.stheta_max_rad),
        math.degrees(_LIMITS.stheta_max_rad),
    )
    stop_probability: float = 0.1
    interval_s: tuple[float, float] = (0.8, 2.4)

    def __post_init__(self) -> None:
        if self.runs < 1:
            raise FieldError("runs", f"got {self.runs}; must be an integer >= 1")
        if not 0.0 < self.duration_s <= 3600.0:
            raise FieldError("duration_s", f"got {self.duration_s:g}; allowed (0, 3600] s")
        if not 0.0 <= self.stop_probability <= 1.0:
            raise FieldError("stop_probability", f"got {self.stop_probability:g}; allowed [0, 1]")
        envelope = {
            "sx_m": (_LIMITS.sx_min_m, _LIMITS.sx_max_m),
            "sy_m": (_LIMITS.sy_min_m, _LIMITS.sy_max_m),
            "stheta_deg": self.__class__.stheta_deg,
        }
        for name, (low, high) in envelope.items():
            lo, hi = getattr(self, name)
            if not low - 1e-12 <= lo <= hi <= high + 1e-12:
                raise FieldError(
                    name, f"got [{lo:g}, {hi:g}]; must be [min, max] within [{low:g}, {high:g}]"
                )
        lo, hi = self.interval_s
        if not INTERVAL_MIN_S <= lo <= hi <= self.duration_s:
            raise FieldError(
                "interval_s",
                f"got [{lo:g}, {hi:g}]; must be [min, max], {INTERVAL_MIN_S:g} <= min <= max "
                "<= duration_s",
            )


def random_commands(joystick: RandomJoystick, rng: np.random.Generator) -> tuple[CommandEvent, ...]:
    """A joystick timeline over ``[0, joystick.duration_s)`` drawn from ``rng``."""
    events = []
    t = 0.0
    while t < joystick.duration_s:
        if rng.random() < joystick.stop_probability:
            params = WalkParameters(stop=True)
        else:
            params = WalkParameters(
                sx_m=float(rng.uniform(*joystick.sx_m)),
                sy_m=float(rng.uniform(*joystick.sy_m)),
                stheta_rad=math.radians(float(rng.uniform(*joystick.stheta_deg))),
            )
        events.append(CommandEvent(round(t, 6), params))
        t = round(t + float(rng.uniform(*joystick.interval_s)), 6)
    return tuple(events)


def command_table(event: CommandEvent) -> dict[str, object]:
    """One ``[[command]]`` entry of a scenario file for an event."""
    p = event.params
    if p.stop:
        return {"t_s": event.t_s, "stop": True}
    return {
        "t_s": event.t_s,
        "sx_m": round(p.sx_m, 6),
        "sy_m": round(p.sy_m, 6),
        "stheta_deg": round(math.degrees(p.stheta_rad), 6),
    }
