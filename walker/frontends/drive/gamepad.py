"""A gamepad as a drive's event source, over the Linux input device (``evdev``).

``evdev`` is an optional extra (``pip install 'walker[gamepad]'``) and is imported
only when a gamepad is asked for. :class:`GamepadSource` needs no more of a device
than ``read_one()`` (the next pending event, or ``None``) and ``absinfo(code)`` (the
axis' ``min`` and ``max``), which is all the tests' fake device offers.

Sticks are reported as :attr:`~walker.frontends.drive.events.EventKind.AXIS` events
scaled to [-1, 1] over the axis' range; buttons as
:attr:`~walker.frontends.drive.events.EventKind.BUTTON` events with the key state
(1 pressed, 0 released, 2 auto-repeat).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from walker.frontends.drive.bindings import ABS_X, BTN_SOUTH
from walker.frontends.drive.events import DriveEvent, EventKind

EV_KEY = 1
"""Linux input event type of a key or button."""
EV_ABS = 3
"""Linux input event type of an absolute axis."""


class InputDevice(Protocol):
    """What the source reads of an ``evdev.InputDevice``."""

    def read_one(self) -> Any:
        """The next pending event (``type``, ``code``, ``value``), or ``None``."""

    def absinfo(self, axis_num: int) -> Any:
        """The axis' ``AbsInfo`` (``min``, ``max``, ...)."""


def axis_fraction(value: int, low: int, high: int) -> float:
    """A raw axis value as a deflection in [-1, 1]: -1 at ``low``, +1 at ``high``."""
    if high <= low:
        return 0.0
    half = 0.5 * (high - low)
    return max(-1.0, min(1.0, (value - low - half) / half))


class GamepadSource:
    """Events from a gamepad.

    Args:
        device: An opened ``evdev.InputDevice`` (or anything with its ``read_one`` and
            ``absinfo``).
        name: How messages name it (its path).
    """

    def __init__(self, device: InputDevice, name: str = "gamepad") -> None:
        self.device = device
        self.name = name
        self._ranges: dict[int, tuple[int, int]] = {}
        self.lost: str | None = None
        """Why the device stopped answering (unplugged), or ``None``."""

    def _range(self, code: int) -> tuple[int, int]:
        if code not in self._ranges:
            info = self.device.absinfo(code)
            self._ranges[code] = (int(info.min), int(info.max))
        return self._ranges[code]

    def poll(self, period: int) -> list[DriveEvent]:
        """Every pending button and axis event, in the order the device gave them."""
        out: list[DriveEvent] = []
        while self.lost is None:
            try:
                event = self.device.read_one()
            except OSError as exc:  # unplugged: the drive goes on from the keyboard
                self.lost = f"{self.name}: the gamepad went away ({exc.strerror or exc})"
                break
            if event is None:
                return out
            if event.type == EV_KEY:
                out.append(DriveEvent(EventKind.BUTTON, int(event.code), float(event.value)))
            elif event.type == EV_ABS:
                low, high = self._range(int(event.code))
                value = axis_fraction(int(event.value), low, high)
                out.append(DriveEvent(EventKind.AXIS, int(event.code), value))
        return out

    def close(self) -> None:
        """Close the device, if it can be."""
        close = getattr(self.device, "close", None)
        if callable(close):
            close()


@dataclass(frozen=True)
class GamepadSearch:
    """What looking for a gamepad found.

    Attributes:
        source: The gamepad, or ``None``.
        message: One line: which device was opened, or which were looked at.
    """

    source: GamepadSource | None
    message: str


def _is_gamepad(capabilities: dict[int, Sequence[Any]]) -> bool:
    axes = [c[0] if isinstance(c, tuple) else c for c in capabilities.get(EV_ABS, ())]
    return ABS_X in axes and BTN_SOUTH in capabilities.get(EV_KEY, ())


def find_gamepad(device: str = "auto") -> GamepadSearch:
    """Open a gamepad: the device path given, or with ``"auto"`` the first input device
    with a stick (``ABS_X``) and a south button (``BTN_SOUTH``).

    Returns:
        The search: without ``evdev`` or a device, no source and a line saying what was
        looked for (the drive goes on with the keyboard).
    """
    try:
        import evdev
    except ImportError:
        return GamepadSearch(
            None, "no gamepad: evdev is not installed (pip install 'walker[gamepad]')"
        )
    paths = [device] if device != "auto" else sorted(evdev.list_devices())
    looked = []
    for path in paths:
        try:
            candidate = evdev.InputDevice(path)
        except OSError as exc:
            looked.append(f"{path} ({exc.strerror or exc})")
            continue
        if device != "auto" or _is_gamepad(candidate.capabilities()):
            return GamepadSearch(
                GamepadSource(candidate, path), f"gamepad: {candidate.name} ({path})"
            )
        looked.append(f"{path} ({candidate.name}: no stick and south button)")
        candidate.close()
    where = ", ".join(looked) if looked else "no /dev/input/event* devices"
    return GamepadSearch(None, f"no gamepad found; looked at {where}")
