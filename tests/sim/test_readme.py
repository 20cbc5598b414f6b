"""Every command of the README's quick start and first five minutes (which the docs'
getting-started page includes) runs, and says what the README says it says.

The shell blocks run line by line in an empty folder, with this venv's ``walker`` first
on the PATH, as a new user's shell would after ``source .venv/bin/activate``; the
Python block runs in a fresh interpreter. ``make run`` and ``make test`` are what
``.ci/run`` itself runs, and ``walker drive`` opens the viewer: it runs under Xvfb for a
few seconds and is stopped with Ctrl-C, as a user would close it.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
BEGIN, END = "<!-- getting-started: begin -->", "<!-- getting-started: end -->"
SECTION = README[README.index(BEGIN) : README.index(END)]
BIN = Path(sys.executable).parent


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", SECTION, flags=re.S)


def _commands() -> list[str]:
    lines = [line.split("#")[0].strip() for block in _blocks("sh") for line in block.splitlines()]
    return [line for line in lines if line]


EXPECTED = {
    "walker run forward": r"^forward: PASSED \(end: completed,",
    "walker report logs/forward.mcap --plot logs/forward.png": r"^plot: logs/forward\.png$",
    "walker plan forward --plot logs/plan.png": r"^plot: logs/plan\.png$",
    "walker run forward --robot g1": r"^forward: PASSED \(end: completed,",
}
"""What each command prints (a line of its output), as the README says."""


def test_the_readme_lists_the_commands_this_test_checks() -> None:
    assert _commands() == ["make run", "make test", *EXPECTED, "walker drive"]
    assert len(_blocks("python")) == 1


@pytest.fixture(scope="module")
def shell(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    cwd = tmp_path_factory.mktemp("user")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PATH"] = f"{BIN}:{env.get('PATH', '')}"
    env.setdefault("MUJOCO_GL", "egl")
    return cwd, env


@pytest.mark.parametrize("command", list(EXPECTED))
def test_each_command_prints_what_the_readme_says(
    shell: tuple[Path, dict[str, str]], command: str
) -> None:
    cwd, env = shell
    if "report" in command and not (cwd / "logs" / "forward.mcap").exists():
        subprocess.run(["walker", "run", "forward"], cwd=cwd, env=env, check=True,
                       capture_output=True)  # fmt: skip
    done = subprocess.run(command.split(), cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert re.search(EXPECTED[command], done.stdout, flags=re.M), done.stdout
    for word in command.split():
        if word.endswith((".png", ".mcap")):
            assert (cwd / word).stat().st_size > 10_000


def test_the_gymnasium_loop_runs(shell: tuple[Path, dict[str, str]]) -> None:
    cwd, env = shell
    (code,) = _blocks("python")
    done = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr


def test_make_run_walks_and_says_how_to_put_walker_on_the_path() -> None:
    if Path(sys.prefix).resolve() != (ROOT / ".venv").resolve() or shutil.which("make") is None:
        pytest.skip("make run needs this checkout's .venv as the running interpreter")
    done = subprocess.run(["make", "run"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "forward: PASSED" in done.stdout
    assert "'source .venv/bin/activate' puts 'walker' on your PATH" in done.stdout


def test_walker_drive_opens_the_viewer_and_ctrl_c_closes_it(
    shell: tuple[Path, dict[str, str]],
) -> None:
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run not found (Debian package xvfb; .ci/run installs it)")
    cwd, env = shell
    env = {k: v for k, v in env.items() if k != "MUJOCO_GL"} | {"MUJOCO_GL": "glfw"}
    proc = subprocess.Popen(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "walker", "drive"],
        cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )  # fmt: skip
    log = cwd / "logs" / "drive.mcap"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (log.exists() and log.stat().st_size > 20_000):
        time.sleep(0.5)
    # Ctrl-C to walker alone (xvfb-run, a shell script, would end the X server with it).
    subprocess.run(["pkill", "-INT", "-f", r"^[^ ]*python[^ ]* [^ ]*/bin/walker drive$"],
                   check=False)  # fmt: skip
    out, err = proc.communicate(timeout=60)
    assert log.exists() and log.stat().st_size > 20_000, err
    assert proc.returncode in (0, 130), (proc.returncode, err)
