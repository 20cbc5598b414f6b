"""What each key and gamepad control does in ``walker drive``: the one table.

``walker drive --help`` and the viewer's on-screen help both print
:func:`help_rows`, so the two never disagree with what the code does.

Keys avoid the MuJoCo viewer's own shortcuts: every letter toggles a rendering flag,
the digits 0-5 geom groups, Backspace resets the viewer's data (it would break the
drive's clock), and Tab, F1-F7, ``[``, ``]``, ``-`` and ``=`` are taken too. Key codes
are GLFW's, as the viewer's key callback receives them; button and axis codes are the
Linux input event codes (``linux/input-event-codes.h``) that ``evdev`` reports.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Action(enum.Enum):
    """What an input does."""

    SX_UP = "longer step forward (sx up)"
    SX_DOWN = "shorter step, then backward (sx down)"
    STHETA_LEFT = "turn left (stheta up)"
    STHETA_RIGHT = "turn right (stheta down)"
    SY_WIDER = "wider stance (sy up)"
    SY_NARROWER = "narrower stance (sy down)"
    WALK_TOGGLE = "walk / stop (stop closes the feet and stands)"
    PUSH_FORWARD = "push the pelvis forward (along its heading)"
    PUSH_LEFT = "push the pelvis to its left"
    PUSH_RIGHT = "push the pelvis to its right"
    PAUSE = "pause / resume the simulation"
    RESET = "reset to standing (a new take: new log and record files)"
    HELP = "show / hide this help"
    QUIT = "quit: end the drive and close the viewer (the log and record are kept)"


KEY_CODES: dict[str, int] = {
    "UP": 265,
    "DOWN": 264,
    "LEFT": 263,
    "RIGHT": 262,
    "PAGE_UP": 266,
    "PAGE_DOWN": 267,
    "ENTER": 257,
    "SPACE": 32,
    "HOME": 268,
    "7": 55,
    "8": 56,
    "9": 57,
    "F8": 297,
    "END": 269,
}
"""GLFW key codes of the keys the drive uses, by name."""


@dataclass(frozen=True)
class Binding:
    """One control and what it does.

    Attributes:
        code: The GLFW key code, or the Linux button or axis code.
        label: How the help names it (``"Up"``, ``"A (BTN_SOUTH)"``).
        action: What it does (for an axis: ``None``, see ``meaning``).
        meaning: The help's text; the action's by default.
    """

    code: int
    label: str
    action: Action | None = None
    meaning: str = ""

    @property
    def text(self) -> str:
        """The help's description."""
        return self.meaning or (self.action.value if self.action is not None else "")


KEYS: tuple[Binding, ...] = (
    Binding(KEY_CODES["UP"], "Up", Action.SX_UP),
    Binding(KEY_CODES["DOWN"], "Down", Action.SX_DOWN),
    Binding(KEY_CODES["LEFT"], "Left", Action.STHETA_LEFT),
    Binding(KEY_CODES["RIGHT"], "Right", Action.STHETA_RIGHT),
    Binding(KEY_CODES["PAGE_UP"], "Page Up", Action.SY_WIDER),
    Binding(KEY_CODES["PAGE_DOWN"], "Page Down", Action.SY_NARROWER),
    Binding(KEY_CODES["ENTER"], "Enter", Action.WALK_TOGGLE),
    Binding(KEY_CODES["8"], "8", Action.PUSH_FORWARD),
    Binding(KEY_CODES["7"], "7", Action.PUSH_LEFT),
    Binding(KEY_CODES["9"], "9", Action.PUSH_RIGHT),
    Binding(KEY_CODES["SPACE"], "Space", Action.PAUSE),
    Binding(KEY_CODES["HOME"], "Home", Action.RESET),
    Binding(KEY_CODES["F8"], "F8", Action.HELP),
    Binding(KEY_CODES["END"], "End", Action.QUIT),
)
"""The keyboard, in the order the help lists it."""

BTN_SOUTH, BTN_EAST, BTN_NORTH, BTN_WEST = 304, 305, 307, 308
BTN_TL, BTN_TR, BTN_SELECT, BTN_START = 310, 311, 314, 315
ABS_X, ABS_Y, ABS_RX, ABS_RY = 0, 1, 3, 4

BUTTONS: tuple[Binding, ...] = (
    Binding(BTN_SOUTH, "A (BTN_SOUTH)", Action.WALK_TOGGLE),
    Binding(BTN_NORTH, "Y (BTN_NORTH)", Action.PUSH_FORWARD),
    Binding(BTN_TL, "LB (BTN_TL)", Action.PUSH_LEFT),
    Binding(BTN_TR, "RB (BTN_TR)", Action.PUSH_RIGHT),
    Binding(BTN_START, "Start (BTN_START)", Action.PAUSE),
    Binding(BTN_SELECT, "Back (BTN_SELECT)", Action.RESET),
)
"""The gamepad's buttons (an Xbox-style layout), acting on press."""


class Axis(enum.Enum):
    """A command component a stick drives."""

    SX = "sx"
    SY = "sy"
    STHETA = "stheta"


@dataclass(frozen=True)
class AxisBinding:
    """One stick axis and the command component it sets.

    Attributes:
        code: The Linux axis code.
        label: How the help names it.
        axis: The component.
        sign: +1 or -1: which way of the stick raises the component (stick up reads
            negative on Linux, and forward should be up; left should turn left).
        meaning: The help's text.
    """

    code: int
    label: str
    axis: Axis
    sign: float
    meaning: str


STICKS: tuple[AxisBinding, ...] = (
    AxisBinding(ABS_Y, "left stick y (ABS_Y)", Axis.SX, -1.0,
                "sx: up forward to 0.30 m, down backward to -0.20 m"),
    AxisBinding(ABS_X, "left stick x (ABS_X)", Axis.SY, 1.0,
                "sy: right wider to 0.30 m, left narrower to 0.14 m"),
    AxisBinding(ABS_RX, "right stick x (ABS_RX)", Axis.STHETA, -1.0,
                "stheta: left turns left, right turns right, to 30 deg"),
)  # fmt: skip
"""The gamepad's sticks."""


def key_action(code: int) -> Action | None:
    """The action of a GLFW key code, or ``None`` for a key the drive does not use."""
    return _KEY_ACTIONS.get(code)


def button_action(code: int) -> Action | None:
    """The action of a Linux button code, or ``None``."""
    return _BUTTON_ACTIONS.get(code)


def stick(code: int) -> AxisBinding | None:
    """The stick binding of a Linux axis code, or ``None``."""
    return _STICKS.get(code)


_KEY_ACTIONS = {b.code: b.action for b in KEYS}
_BUTTON_ACTIONS = {b.code: b.action for b in BUTTONS}
_STICKS = {b.code: b for b in STICKS}


def help_rows(gamepad: bool = True) -> list[tuple[str, str]]:
    """The controls as (control, what it does) rows: the keyboard, then the gamepad."""
    rows = [(b.label, b.text) for b in KEYS]
    if gamepad:
        rows += [(b.label, b.text) for b in BUTTONS]
        rows += [(b.label, b.meaning) for b in STICKS]
    return rows


def help_text(gamepad: bool = True) -> str:
    """The controls as aligned lines under a heading per device (for ``--help``)."""
    keys = [(b.label, b.text) for b in KEYS]
    pad = [(b.label, b.text) for b in BUTTONS] + [(b.label, b.meaning) for b in STICKS]
    width = max(len(label) for label, _ in keys + pad)
    lines = ["  keyboard:", *(f"    {label.ljust(width)}  {text}" for label, text in keys)]
    if gamepad:
        lines.append("  gamepad (--gamepad):")
        lines += [f"    {label.ljust(width)}  {text}" for label, text in pad]
    return "\n".join(lines)
