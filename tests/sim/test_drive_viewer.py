"""walker drive in the real MuJoCo viewer, under Xvfb: a scripted drive of a few seconds,
a screenshot, and a check that the robot and the overlay are on it.

Needs Debian's ``xvfb`` (``xvfb-run``), ``x11-apps`` (``xwd``, for the screenshot) and
``libgl1-mesa-dri`` (software GL); ``.ci/run`` installs them, and without them the test
skips, saying which is missing.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.sim

ROOT = Path(__file__).parents[2]
DRIVE_S = 6.0
"""Wall-clock time of the drive, s."""


def _missing() -> str | None:
    for tool, package in (("xvfb-run", "xvfb"), ("xwd", "x11-apps")):
        if shutil.which(tool) is None:
            return f"{tool} not found (Debian package {package}; .ci/run installs it)"
    return None


def test_the_viewer_draws_the_robot_and_the_overlay(tmp_path: Path) -> None:
    missing = _missing()
    if missing is not None:
        pytest.skip(missing)
    import imageio.v3 as iio

    script = tmp_path / "script.json"
    script.write_text(
        json.dumps(
            [
                {"period": 10, "kind": "key", "code": "ENTER"},
                {"period": 10, "kind": "key", "code": "UP"},
                {"period": 10, "kind": "key", "code": "F8"},  # the help off: see the robot
                {"period": 400, "kind": "key", "code": "8"},
            ]
        )
    )
    shot, record, log = tmp_path / "drive.png", tmp_path / "drive.toml", tmp_path / "drive.mcap"
    env = {**os.environ, "MUJOCO_GL": "glfw", "PYTHONPATH": str(ROOT)}
    env.pop("DISPLAY", None)
    command = [
        "xvfb-run", "-a", "-s", "-screen 0 1280x800x24",
        sys.executable, "-m", "walker.cli", "drive", str(ROOT / "scenarios" / "forward.toml"),
        "--script", str(script), "--duration", str(DRIVE_S), "--screenshot", str(shot),
        "--record", str(record), "--log", str(log),
    ]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=180)
    if done.returncode != 0 and "GLFW" in done.stderr + done.stdout:
        pytest.skip(f"no GL window under Xvfb (libgl1-mesa-dri?): {done.stderr.strip()[-300:]}")
    assert done.returncode == 0, done.stderr
    assert "take 1: closed" in done.stdout

    image = iio.imread(shot)[..., :3].astype(int)
    height, width, _ = image.shape
    assert (height, width) == (533, 853)  # the viewer's window: 2/3 of the screen
    assert image.std() > 20  # not blank
    white = image.min(axis=-1) > 200
    # The status text, top left, over its dark box.
    assert white[: int(0.27 * height), : int(0.4 * width)].sum() > 500
    # The robot, at the centre (the camera tracks the pelvis): pixels that are not the
    # floor's blue, where the same band at the side has none.
    red, blue = image[..., 0], image[..., 2]
    not_floor = blue < red + 15
    band = slice(int(0.3 * height), int(0.85 * height))
    centre = not_floor[band, int(0.42 * width) : int(0.58 * width)].sum()
    side = not_floor[band, int(0.84 * width) :].sum()
    assert centre > 3000 and centre > 10 * side, (centre, side)
    # The drive ran paced, and kept its files.
    from walker.logs.reader import read_log

    states = read_log(log).states
    assert 0.5 * DRIVE_S < states[-1]["t"] <= 1.1 * DRIVE_S
    assert "[[push]]" in record.read_text()
