"""A drive's commands and pushes, written as a scenario that ``walker run`` replays.

:class:`DriveRecorder` is an :class:`~walker.control.episode.EpisodeRecorder`: the
episode tells it of every command change and push at the control period where it
took effect, and it writes them as ``[[command]]`` and ``[[push]]`` entries beside
the drive's ``[walk]`` and ``[stabilizer]`` tables (see ``scenarios/README.md``).

``walker run`` applies a command from the first control period whose start time is at
or after its ``t_s`` (:func:`walker.scenario.command_at`), on a clock that adds up
physics steps and so drifts from ``k * dt`` by round-off. A command is therefore
stamped with :func:`period_stamp`: the shortest decimal in ``(t_{k-1}, t_k]``, the
drive's own two period start times, which maps to period ``k`` on the replay's
identical clock. A push acts from the period whose start is within 1 ns of its
``t_s`` (:meth:`walker.control.episode.Push.active`): the drive creates it already
stamped, so drive and replay hold the same push. Replayed, the drive's states come
back to round-off (``tests/sim/test_drive.py``).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from decimal import ROUND_FLOOR, Decimal
from pathlib import Path
from typing import TYPE_CHECKING, Any

import walker
from walker.control.episode import Push
from walker.control.records import ControlPeriod, EpisodeEnd
from walker.planning.footsteps import WalkParameters
from walker.scenario_toml import table_lines, toml_value

if TYPE_CHECKING:
    import mujoco

PUSH_STAMP_DIGITS = 6
"""Decimals of a drive push's ``t_s`` (Push.active allows 1 ns either way)."""


def decimals_of(dt_s: float) -> int:
    """The decimals that write ``dt_s`` exactly (3 for 0.005)."""
    for digits in range(0, 10):
        if abs(round(dt_s, digits) - dt_s) < 1e-12:
            return digits
    return 9


def period_stamp(t_previous_s: float, t_s: float, digits: int) -> float:
    """The shortest decimal, with at least ``digits`` decimals, in ``(t_previous_s, t_s]``.

    ``t_s`` rounded down at ``digits`` decimals when that is past ``t_previous_s``
    (``1.235`` for a clock at 1.2350000000000003, but ``1.234`` for one at
    1.2349999999999999), otherwise at more decimals, and ``t_s`` itself at worst.
    """
    exact = Decimal(t_s)
    for d in range(digits, 17):
        value = float(exact.quantize(Decimal(1).scaleb(-d), rounding=ROUND_FLOOR))
        if t_previous_s < value <= t_s:
            return value + 0.0
    return t_s


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}{'es' if noun.endswith('sh') else 's'}"


@dataclass(frozen=True)
class RecordedCommand:
    """A command of the drive, where it took effect.

    Attributes:
        t_s: Its stamp (see :func:`period_stamp`), s.
        period: The control period it took effect at.
        params: The command.
    """

    t_s: float
    period: int
    params: WalkParameters


@dataclass(frozen=True)
class RecordedPush:
    """A push of the drive.

    Attributes:
        period: The control period it started at.
        push: The push (stamped when it was made).
    """

    period: int
    push: Push


@dataclass(frozen=True)
class DriveOrigin:
    """What the drive ran with, for the scenario file.

    Attributes:
        name: The scenario's name (``name = ...``).
        source: The scenario file the drive started from, or ``None`` (defaults).
        seed: Its seed.
        walk: Its ``[walk]`` table as read from the file (keys a user set, only).
        stabilizer: Its ``[stabilizer]`` table likewise.
        robot: The robot driven (the record names it, so that it replays on it).
        terrain: Its ``[terrain]`` table as read (the ground driven on, so that the
            record replays on it), or ``None`` for the flat floor.
    """

    name: str
    source: str | None
    seed: int = 0
    walk: dict[str, Any] | None = None
    stabilizer: dict[str, Any] | None = None
    robot: str = "hrp2l"
    terrain: dict[str, Any] | None = None


class DriveRecorder:
    """Collects a drive's commands and pushes and writes them as a scenario.

    Args:
        origin: The drive's scenario settings.
        data: The simulation's data (its clock gives the exact period start times).
        dt_s: The control period, s.
    """

    def __init__(self, origin: DriveOrigin, data: mujoco.MjData, dt_s: float) -> None:
        self.origin = origin
        self._data = data
        self.dt_s = dt_s
        self._digits = decimals_of(dt_s)
        self.commands: list[RecordedCommand] = []
        self.pushes: list[RecordedPush] = []
        self.periods = 0
        self.ending: EpisodeEnd | None = None
        self._t_start_s = float(data.time)  # the start of the next period
        self._t_previous_s = -math.inf  # the start of the last period stepped

    # ------------------------------------------------------------------ EpisodeRecorder
    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """Keep a command (``None``, the stand before the first walk, needs no entry)."""
        if command is None:
            return
        stamp = period_stamp(self._t_previous_s, t_s, self._digits)
        self.commands.append(RecordedCommand(stamp, self.periods, command))

    def push(self, t_s: float, push: Push) -> None:
        """Keep a push."""
        self.pushes.append(RecordedPush(self.periods, push))

    def period(self, record: ControlPeriod) -> None:
        """Count the period, and note the exact start of the next."""
        self.periods += 1
        self._t_previous_s, self._t_start_s = self._t_start_s, float(self._data.time)

    def end(self, end: EpisodeEnd) -> None:
        """Note how the drive ended."""
        self.ending = end

    # ------------------------------------------------------------------ the file
    @property
    def duration_s(self) -> float:
        """The periods stepped, as simulated time (one period at least), s."""
        return round(max(self.periods, 1) * self.dt_s, 9)

    def text(self, metrics: dict[str, float] | None = None) -> str:
        """The scenario, as TOML.

        Args:
            metrics: The drive's run metrics (``walker report``'s), written as comments
                under ``[expect]`` beside limits a user may add; ``None``: none.
        """
        o = self.origin
        end = self.ending
        how = "still running" if end is None else f"ended: {end.reason.value} at {end.t_s:.3f} s"
        description = (
            f"A live drive (walker drive{' ' + o.source if o.source else ''}): "
            f"{_count(len(self.commands), 'command')}, {_count(len(self.pushes), 'push')}, {how}."
        )
        lines = [
            f"# Recorded by walker drive (walker {walker.__version__}) on "
            f"{time.strftime('%Y-%m-%d %H:%M:%S')}; replay with: walker run THIS_FILE",
            "# Each command and push takes effect at the control period noted beside it;",
            "# t_s is that period's start, in the fewest decimals that walker run maps to it.",
            f"name = {toml_value(o.name)}",
            f"description = {toml_value(description)}",
            f"duration_s = {toml_value(self.duration_s)}",
            f"seed = {o.seed}",
            f"robot = {toml_value(o.robot)}",
        ]
        for table, values in (("walk", o.walk), ("stabilizer", o.stabilizer)):
            lines += table_lines(table, dict(values or {}))  # a component's table nested
        if o.terrain:
            lines += table_lines("terrain", o.terrain)  # [[terrain.feature]] entries
        lines += ["", "[expect]", "no_fall = true", *self._expect_comments(metrics)]
        for c in self.commands:
            lines += ["", f"[[command]]  # period {c.period}, t = {c.period * self.dt_s:.3f} s"]
            lines.append(f"t_s = {toml_value(c.t_s)}")
            p = c.params
            if p.stop:
                lines.append("stop = true")
            else:
                lines.append(f"sx_m = {toml_value(p.sx_m)}")
                lines.append(f"sy_m = {toml_value(p.sy_m)}")
                lines.append(f"stheta_deg = {toml_value(round(math.degrees(p.stheta_rad), 9))}")
        for r in self.pushes:
            push = r.push
            lines += [
                "",
                f"[[push]]  # period {r.period}, {push.impulse_ns:.1f} N s",
                f"body = {toml_value(push.body)}",
                f"force_n = {toml_value([float(f) for f in push.force_n])}",
                f"t_s = {toml_value(push.t_s)}",
                f"duration_s = {toml_value(push.duration_s)}",
            ]
        return "\n".join(lines) + "\n"

    def _expect_comments(self, metrics: dict[str, float] | None) -> list[str]:
        out = []
        end = self.ending
        if end is not None and end.fell:
            out += [
                f"# The drive fell at {end.t_s:.3f} s ({end.detail}): walker run fails on",
                "# no_fall (exit 1) until the robot survives this drive.",
            ]
        if metrics:
            figures = ", ".join(
                f"{k} {v:.1f}" for k, v in metrics.items() if v is not None and math.isfinite(v)
            )
            out += [
                f"# Measured in this drive: {figures}.",
                "# Limits to add or tighten, for example:",
            ]
            for key, bound in (
                ("zmp_error_rms_mm", "max"), ("zmp_error_max_mm", "max"),
                ("zmp_margin_min_mm", "min"),
            ):  # fmt: skip
                value = metrics.get(key)
                if value is not None and math.isfinite(value):
                    slack = 0.2 * abs(value)
                    limit = (
                        math.ceil(value + slack) if bound == "max" else math.floor(value - slack)
                    )
                    out.append(f"# {key}_{bound} = {float(limit)}")
        return out

    def write(self, path: str | os.PathLike[str], metrics: dict[str, float] | None = None) -> Path:
        """Write the scenario to ``path`` (through a temporary file: never half written)."""
        path = Path(path)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(self.text(metrics), encoding="utf-8")
        os.replace(tmp, path)
        return path
