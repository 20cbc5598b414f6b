"""walker drive's input layer without a simulation: keys, sticks, the gamepad, scripts.

The gamepad is a fake device that gives what ``evdev.InputDevice`` gives (``read_one``
returning events with ``type``, ``code`` and ``value``, and ``absinfo`` ranges), so
these tests need neither evdev nor a gamepad.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
import pytest

from walker.frontends.drive import bindings
from walker.frontends.drive.bindings import ABS_RX, ABS_X, ABS_Y, BTN_NORTH, BTN_SOUTH, Action
from walker.frontends.drive.controls import DriveControls, dead_zone, stick_value
from walker.frontends.drive.events import DriveEvent, EventKind, KeyboardSource, ScriptedSource
from walker.frontends.drive.gamepad import EV_ABS, EV_KEY, GamepadSource, axis_fraction
from walker.frontends.drive.screenshot import crop_black, read_xwd
from walker.planning.footsteps import StepLimits, WalkParameters

DT_S = 0.005
K = bindings.KEY_CODES


def key(name: str, period: int | None = None) -> DriveEvent:
    return DriveEvent(EventKind.KEY, K[name], 1.0, period)


@dataclass(frozen=True)
class FakeInputEvent:
    """What ``evdev.InputEvent`` carries (and the drive reads)."""

    type: int
    code: int
    value: int


@dataclass(frozen=True)
class FakeAbsInfo:
    """``evdev.AbsInfo``."""

    value: int
    min: int
    max: int
    fuzz: int = 16
    flat: int = 128
    resolution: int = 0


class FakeGamepad:
    """An Xbox-style pad: sticks 0..65535 (hid-xpad gives -32768..32767 instead)."""

    def __init__(self, events: list[FakeInputEvent], low: int = 0, high: int = 65535) -> None:
        self.events = deque(events)
        self.info = FakeAbsInfo((low + high) // 2, low, high)
        self.closed = False

    def read_one(self) -> FakeInputEvent | None:
        return self.events.popleft() if self.events else None

    def absinfo(self, axis_num: int) -> FakeAbsInfo:
        return self.info

    def close(self) -> None:
        self.closed = True


def test_every_bound_key_is_in_the_help_and_no_key_is_bound_twice() -> None:
    codes = [b.code for b in bindings.KEYS]
    assert len(codes) == len(set(codes))
    text = bindings.help_text()
    for b in (*bindings.KEYS, *bindings.BUTTONS):
        assert b.label in text and b.text in text
    for s in bindings.STICKS:
        assert s.label in text
    # No letter and no digit 0-5: the MuJoCo viewer toggles its flags and groups on those.
    for code in codes:
        assert not (65 <= code <= 90 or 48 <= code <= 53), code
    assert K["ENTER"] in codes and 259 not in codes  # Backspace resets the viewer's data


def test_keys_step_the_command_within_the_reach() -> None:
    limits = StepLimits()
    controls = DriveControls(limits, DT_S)
    assert controls.command() is None  # stand until the first walk
    controls.handle(key("ENTER"))
    assert controls.command() == WalkParameters(0.0, 0.16, 0.0)
    for _ in range(20):
        controls.handle(key("UP"))
        controls.handle(key("LEFT"))
        controls.handle(key("PAGE_UP"))
    command = controls.command()
    assert command is not None
    assert command.sx_m == limits.sx_max_m and command.sy_m == limits.sy_max_m
    assert command.stheta_rad == math.radians(30.0)
    for _ in range(40):
        controls.handle(key("DOWN"))
    assert controls.sx_m == limits.sx_min_m
    controls.handle(key("ENTER"))
    assert controls.command() == WalkParameters(stop=True)
    # Whole quanta, written back as the same short decimals.
    assert controls.sy_m == 0.3 and repr(controls.sx_m) == "-0.2"


def test_dead_zone_and_stick_mapping() -> None:
    assert dead_zone(0.1, 0.15) == 0.0 and dead_zone(-0.15, 0.15) == 0.0
    assert dead_zone(1.0, 0.15) == 1.0 and dead_zone(-1.0, 0.15) == -1.0
    assert dead_zone(0.575, 0.15) == pytest.approx(0.5)
    assert stick_value(0.0, 0.14, 0.16, 0.30) == 0.16
    assert stick_value(1.0, 0.14, 0.16, 0.30) == 0.30
    assert stick_value(-1.0, 0.14, 0.16, 0.30) == pytest.approx(0.14)
    assert stick_value(0.5, -0.2, 0.0, 0.3) == pytest.approx(0.15)


def test_sticks_are_rate_limited_and_keys_take_over() -> None:
    controls = DriveControls(StepLimits(), DT_S)
    controls.handle(key("ENTER"))
    controls.handle(DriveEvent(EventKind.AXIS, ABS_Y, -1.0))  # full forward
    rate = controls.settings.sx_rate_m_s * DT_S
    values = []
    for _ in range(400):
        controls.tick()
        values.append(controls.sx_m)
    steps = np.diff([0.0, *values])
    # At most one quantum a period more than the rate allows (the rounding), reaching 0.3.
    assert steps.max() <= rate + controls.settings.quantum_m + 1e-12
    assert values[-1] == 0.3
    assert values[int(0.1 / rate)] < 0.15  # not there in one jump
    controls.handle(key("DOWN"))  # a key: the sticks no longer drive the command
    controls.tick()
    assert controls.sx_m == 0.25


def test_gamepad_events_map_to_the_command_through_the_same_controls() -> None:
    pad = FakeGamepad(
        [
            FakeInputEvent(EV_KEY, BTN_SOUTH, 1),  # walk
            FakeInputEvent(EV_KEY, BTN_SOUTH, 0),  # release: nothing
            FakeInputEvent(EV_ABS, ABS_Y, 0),  # stick up: forward
            FakeInputEvent(EV_ABS, ABS_RX, 0),  # right stick left: turn left
            FakeInputEvent(EV_ABS, ABS_X, 32768 + 1000),  # inside the dead zone
            FakeInputEvent(0, 0, 0),  # EV_SYN: ignored
            FakeInputEvent(EV_KEY, BTN_NORTH, 1),  # push
        ]
    )
    source = GamepadSource(pad, "fake")
    events = source.poll(0)
    assert [e.kind for e in events] == [EventKind.BUTTON] * 2 + [EventKind.AXIS] * 3 + [
        EventKind.BUTTON
    ]
    assert events[2].value == -1.0 and events[4].value == pytest.approx(1000.5 / 32767.5)
    controls = DriveControls(StepLimits(), DT_S)
    actions = [controls.handle(e) for e in events]
    assert actions == [Action.WALK_TOGGLE, None, None, None, None, Action.PUSH_FORWARD]
    for _ in range(600):
        controls.tick()
    assert controls.walking
    assert (controls.sx_m, controls.sy_m, controls.stheta_deg) == (0.3, 0.16, 30.0)
    assert source.poll(1) == []
    source.close()
    assert pad.closed


def test_an_unplugged_gamepad_stops_reporting() -> None:
    class Unplugged(FakeGamepad):
        def read_one(self) -> FakeInputEvent | None:
            raise OSError(19, "No such device")

    source = GamepadSource(Unplugged([]), "/dev/input/event9")
    assert source.poll(0) == []
    assert source.lost is not None and "No such device" in source.lost


def test_axis_fraction_over_either_range() -> None:
    assert axis_fraction(0, 0, 65535) == -1.0 and axis_fraction(65535, 0, 65535) == 1.0
    assert axis_fraction(-32768, -32768, 32767) == -1.0
    assert abs(axis_fraction(0, -32768, 32767)) < 1e-4


def test_scripted_source_applies_each_event_at_its_period() -> None:
    source = ScriptedSource([key("UP", 5), key("ENTER", 0), key("LEFT", 5)])
    assert [e.code for e in source.poll(0)] == [K["ENTER"]]
    assert source.poll(4) == []
    assert [e.code for e in source.poll(5)] == [K["UP"], K["LEFT"]]
    assert source.exhausted and source.last_period == 5
    with pytest.raises(ValueError):
        ScriptedSource([key("UP")])


def test_keyboard_source_hands_keys_over_from_the_viewer_thread() -> None:
    import threading

    source = KeyboardSource()
    thread = threading.Thread(target=lambda: [source.key_callback(K["UP"]) for _ in range(50)])
    thread.start()
    thread.join()
    events = source.poll(0)
    assert len(events) == 50 and all(e.code == K["UP"] and e.period is None for e in events)
    assert source.poll(1) == []


def _xwd(image: np.ndarray, bits_per_pixel: int) -> bytes:
    """A minimal LSB-first ZPixmap X Window Dump of an RGB image."""
    height, width, _ = image.shape
    size = bits_per_pixel // 8
    header_size = 100 + 8  # the 25 fields and a window name
    fields = [header_size, 7, 2, 24, width, height, 0, 0, 32, 0, 32, bits_per_pixel]
    fields += [width * size, 4, 0xFF0000, 0x00FF00, 0x0000FF, 8, 0, 0, width, height, 0, 0, 0]
    header = np.array(fields, dtype=">u4").tobytes() + b"window\x00\x00"
    value = (image[..., 0].astype(np.uint32) << 16) | (image[..., 1].astype(np.uint32) << 8)
    value |= image[..., 2].astype(np.uint32)
    octets = value.astype("<u4").view(np.uint8).reshape(height, width, 4)[..., :size]
    return header + octets.tobytes()


@pytest.mark.parametrize("bits", [24, 32])
def test_read_xwd_decodes_a_dump(bits: int) -> None:
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    assert np.array_equal(read_xwd(_xwd(image, bits)), image)
    framed = np.zeros((9, 12, 3), dtype=np.uint8)
    framed[1:6, 2:9] = np.maximum(image, 1)
    assert crop_black(framed).shape == (5, 7, 3)


def test_without_a_gamepad_one_line_says_what_was_looked_for(tmp_path) -> None:
    from walker.frontends.drive.gamepad import find_gamepad

    found = find_gamepad(str(tmp_path / "event99"))
    assert found.source is None
    assert "\n" not in found.message
    # Without evdev it says so; with it, it names the device it tried.
    assert "evdev" in found.message or "event99" in found.message


def test_the_quit_key_ends_a_headless_drive_early(tmp_path) -> None:  # noqa: ANN001
    import json

    from walker.cli.main import main

    script = tmp_path / "events.json"
    script.write_text(json.dumps([{"period": 5, "kind": "key", "code": "END"}]))
    log = tmp_path / "drive.mcap"
    assert main(["drive", "--headless", "--script", str(script), "--duration", "60",
                 "--log", str(log)]) == 0  # fmt: skip
    from walker.logs.reader import read_log

    states = read_log(log).states
    assert states and states[-1]["t"] < 1.0  # quit at period 5, not after 60 s


def test_an_unreachable_display_is_one_line_before_any_window(
    tmp_path,
    monkeypatch,
    capsys,  # noqa: ANN001
) -> None:
    from walker.cli.main import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("DISPLAY", ":77")
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["drive"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "DISPLAY=:77: no X server answers there" in err[0]
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists() and not (tmp_path / "logs").exists()
