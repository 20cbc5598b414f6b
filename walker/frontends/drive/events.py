"""The drive's input: timed events from the keyboard, a gamepad or a script.

Every source yields :class:`DriveEvent` records; the drive applies the events a source
returns at the start of a control period, through one code path
(:class:`~walker.frontends.drive.controls.DriveControls`), whichever the source. A
:class:`ScriptedSource` stamps its events with the control period they are applied
at, so a scripted drive is the same drive on every run; the keyboard's and the
gamepad's events are applied at the first period after they arrived.
"""

from __future__ import annotations

import enum
import json
import math
import os
import queue
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

from walker.errors import WalkerError


class EventKind(enum.Enum):
    """What produced an event."""

    KEY = "key"
    """A key press; ``code`` is a GLFW key code, as the viewer's key callback gets it."""
    BUTTON = "button"
    """A gamepad button; ``code`` is its Linux input code (``BTN_SOUTH`` = 304, ...);
    ``value`` 1 pressed, 0 released."""
    AXIS = "axis"
    """A gamepad axis; ``code`` is its Linux input code (``ABS_X`` = 0, ...); ``value``
    the deflection scaled to [-1, 1] (+1: right, or down for a vertical stick)."""


@dataclass(frozen=True)
class DriveEvent:
    """One input event.

    Attributes:
        kind: Key, button or axis.
        code: The key code (GLFW) or the button or axis code (Linux input).
        value: 1.0 for a key press; the button state; the axis deflection in [-1, 1].
        period: The control period it is applied at (``None``: as soon as it is read).
    """

    kind: EventKind
    code: int
    value: float = 1.0
    period: int | None = None


class EventSource(Protocol):
    """Where a drive reads its input from, once a control period."""

    def poll(self, period: int) -> list[DriveEvent]:
        """The events to apply at the start of control period ``period``."""

    def close(self) -> None:
        """Release the device, if any."""


class ScriptedSource:
    """Events given in advance, each applied at its ``period`` (a test's input).

    Args:
        events: The events; every one needs a ``period``.

    Raises:
        ValueError: An event has no period.
    """

    def __init__(self, events: Iterable[DriveEvent]) -> None:
        self.events = sorted(events, key=lambda e: -1 if e.period is None else e.period)
        if any(e.period is None for e in self.events):
            raise ValueError("a scripted event needs the period it is applied at")
        self._next = 0

    def poll(self, period: int) -> list[DriveEvent]:
        """The events stamped at or before ``period`` not returned yet, in order."""
        out = []
        while self._next < len(self.events):
            event = self.events[self._next]
            assert event.period is not None
            if event.period > period:
                break
            out.append(event)
            self._next += 1
        return out

    @property
    def exhausted(self) -> bool:
        """Whether every event was returned."""
        return self._next >= len(self.events)

    @property
    def last_period(self) -> int:
        """The period of the last event (-1 without events)."""
        return max((e.period for e in self.events if e.period is not None), default=-1)

    def close(self) -> None:
        """Nothing to release."""


SCRIPT_MAX_EVENTS = 100_000
"""The most events a drive script holds (an hour of driving is a few thousand)."""
SCRIPT_MAX_PERIOD = 720_000
"""The latest period an event may name: an hour at the 5 ms control period."""
CODE_MAX = {EventKind.KEY: 348, EventKind.BUTTON: 767, EventKind.AXIS: 63}
"""The largest code of each kind: GLFW_KEY_LAST, Linux's KEY_MAX for buttons, ABS_MAX."""


def load_script(path: str | os.PathLike[str]) -> ScriptedSource:
    """A scripted source from a JSON file: a list of ``{"period", "kind", "code", "value"}``.

    ``period`` is an integer control period in [0, :data:`SCRIPT_MAX_PERIOD`]; ``kind``
    is ``"key"``, ``"button"`` or ``"axis"``; ``code`` an integer in [0,
    :data:`CODE_MAX`] of its kind, or for keys a name from
    :data:`walker.frontends.drive.bindings.KEY_CODES` (``"UP"``, ``"ENTER"``);
    ``value`` (default 1) a finite number, within [-1, 1] for an axis.

    Raises:
        WalkerError: The file is missing or malformed (bad input, exit 2), naming the
            entry and the key: ``events.json: [3].period: ...``.
    """
    from walker.frontends.drive.bindings import KEY_CODES

    try:
        with open(path, encoding="utf-8") as f:
            entries = json.load(f)
    except (OSError, UnicodeDecodeError) as exc:
        raise WalkerError(f"{path}: cannot read the drive script ({exc})") from exc
    except (ValueError, RecursionError) as exc:
        raise WalkerError(f"{path}: not a drive script: invalid JSON ({exc})") from exc
    if not isinstance(entries, list):
        raise WalkerError(f"{path}: not a drive script: expected a JSON array of events")
    if len(entries) > SCRIPT_MAX_EVENTS:
        raise WalkerError(f"{path}: {len(entries)} events; a script holds at most "
                          f"{SCRIPT_MAX_EVENTS}")  # fmt: skip

    def bad(i: int, key: str, message: str) -> WalkerError:
        return WalkerError(f"{path}: [{i}].{key}: {message}")

    events = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise WalkerError(f"{path}: [{i}]: an event is an object with period, kind, code")
        unknown = sorted(set(entry) - {"period", "kind", "code", "value"})
        if unknown:
            raise bad(i, unknown[0], "unknown key; allowed: period, kind, code, value")
        for key in ("period", "kind", "code"):
            if key not in entry:
                raise bad(i, key, "missing")
        period = entry["period"]
        if not _is_int(period) or not 0 <= period <= SCRIPT_MAX_PERIOD:
            raise bad(
                i, "period", f"must be an integer in [0, {SCRIPT_MAX_PERIOD}], got {period!r}"
            )
        try:
            kind = EventKind(entry["kind"])
        except (ValueError, TypeError):
            raise bad(i, "kind", f"must be key, button or axis, got {entry['kind']!r}") from None
        code = entry["code"]
        if kind is EventKind.KEY and isinstance(code, str):
            if code.upper() not in KEY_CODES:
                raise bad(i, "code", f"no key {code!r}; known: {', '.join(KEY_CODES)}")
            code = KEY_CODES[code.upper()]
        if not _is_int(code) or not 0 <= code <= CODE_MAX[kind]:
            raise bad(i, "code", f"must be an integer in [0, {CODE_MAX[kind]}], got {code!r}")
        value = entry.get("value", 1.0)
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise bad(i, "value", f"must be a finite number, got {value!r}")
        if kind is EventKind.AXIS and not -1.0 <= value <= 1.0:
            raise bad(i, "value", f"an axis deflection is in [-1, 1], got {value!r}")
        events.append(DriveEvent(kind, int(code), float(value), int(period)))
    return ScriptedSource(events)


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


class KeyboardSource:
    """Key presses from the viewer's key callback, which runs on the viewer's thread.

    :meth:`key_callback` is handed to ``mujoco.viewer.launch_passive``; it only puts
    the key into a thread-safe queue, and :meth:`poll` takes it out on the loop's
    thread, so the loop's state is never touched from two threads.
    """

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[int] = queue.SimpleQueue()

    def key_callback(self, keycode: int) -> None:
        """The viewer's key callback: queue the GLFW key code."""
        self._queue.put(int(keycode))

    def poll(self, period: int) -> list[DriveEvent]:
        """The keys pressed since the last poll, in order."""
        out = []
        while True:
            try:
                out.append(DriveEvent(EventKind.KEY, self._queue.get_nowait()))
            except queue.Empty:
                return out

    def close(self) -> None:
        """Nothing to release."""


class CombinedSource:
    """Several sources read as one (the keyboard and a gamepad), in the order given."""

    def __init__(self, sources: Sequence[EventSource]) -> None:
        self.sources = tuple(sources)

    def poll(self, period: int) -> list[DriveEvent]:
        """Every source's events, source by source."""
        return [event for source in self.sources for event in source.poll(period)]

    def close(self) -> None:
        """Close every source."""
        for source in self.sources:
            source.close()
