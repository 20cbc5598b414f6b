"""``walker sweep`` stopped by a signal: every process of the sweep ends, the rows resume.

Each test starts ``walker sweep`` in a subprocess on a four-case sweep written here
(two cases of 1 s, then two of 20 s on two workers), waits until the two short cases
are in the journal and the long ones run, and signals the sweep process alone (not
its group, as a scheduler or a CI timeout would). The processes of the sweep are
found twice: as its descendants, counted before the signal, and by a marker in their
environment, which every process that the sweep starts inherits (the forkserver, the
pool's workers, a local Ray cluster), even one reparented to init or started after
the count.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import pytest

from walker.errors import EXIT_SIGINT, EXIT_SIGTERM
from walker.frontends.sweep import TIMING_COLUMNS, load_sweep, run_sweep

pytestmark = [
    pytest.mark.sim,
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes in /proc"),
]

STOPPED_WITHIN_S = 5.0  # signal to the sweep's exit, and to the last of its processes
START_TIMEOUT_S = 120.0  # until the short cases are in the journal (Ray starts slowly)
SIGNAL_AFTER_ROWS_S = 0.3  # the long cases have started when the signal comes
LONG_CASE_S = 20.0  # simulated; about 2.5 s of wall time, so the signal lands inside
MARKER = "WALKER_SWEEP_TEST_MARKER"
SWEEP = f"""\
description = "Two short and two long walks, for the signal tests."
seed = 11

[base]
name = "walk"
description = "Walk forward at 0.1 m a step."
duration_s = 1.0

[base.walk]
first_swing = "left"

[[base.command]]
t_s = 0.0
sx_m = 0.1

[[axis]]
key = "duration_s"
values = [1.0, 1.0, {LONG_CASE_S}, {LONG_CASE_S}]
"""


# ----------------------------------------------------------------------------- helpers


def _stat(pid: int) -> tuple[str, int, str] | None:
    """``(state, parent pid, start time)`` of a process, or ``None`` once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # the name, in (), may hold spaces
    return fields[0], int(fields[1]), fields[19]


def descendants(root: int) -> dict[int, str]:
    """The descendants of ``root`` now, by pid, with their start times (against reuse)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit() and (stat := _stat(int(entry))) is not None:
            children.setdefault(stat[1], []).append(int(entry))
    found: dict[int, str] = {}
    todo = [root]
    while todo:
        for pid in children.get(todo.pop(), []):
            if (stat := _stat(pid)) is not None:
                found[pid] = stat[2]
                todo.append(pid)
    return found


def alive(processes: dict[int, str]) -> list[int]:
    """Those of ``processes`` still running (a zombie has ended)."""
    return [
        pid
        for pid, start in processes.items()
        if (stat := _stat(pid)) is not None and stat[2] == start and stat[0] != "Z"
    ]


def marked(marker: str) -> list[int]:
    """Running processes whose environment holds ``MARKER=marker``."""
    needle = f"{MARKER}={marker}".encode()
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            environ = Path(f"/proc/{entry}/environ").read_bytes()
        except OSError:
            continue
        stat = _stat(int(entry))
        if needle in environ.split(b"\0") and stat is not None and stat[0] != "Z":
            found.append(int(entry))
    return found


def comparable(out: Path) -> list[dict[str, Any]]:
    """The Parquet rows without the wall times and log paths (NaN as None)."""
    import pyarrow.parquet as pq

    return [
        {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in r.items()
            if k not in TIMING_COLUMNS
        }
        for r in pq.read_table(out / "rows.parquet").to_pylist()
    ]


def journal_rows(out: Path) -> int:
    path = out / "rows.jsonl"
    return len(path.read_text().splitlines()) if path.exists() else 0


def sweep_cli(sweep: Path, out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "walker.cli", "sweep", str(sweep), "--out", str(out),
            "--workers", "2", *args]  # fmt: skip


class Stopped(NamedTuple):
    """A sweep that was signalled, once it exited.

    Attributes:
        returncode: Its exit code.
        stderr: What it wrote to stderr.
        before: Its descendants just before the signal, by pid, with start times.
        signalled_at: ``time.monotonic()`` when the signal was sent.
        exited_s: Seconds from the signal to its exit.
    """

    returncode: int
    stderr: str
    before: dict[int, str]
    signalled_at: float
    exited_s: float


def signal_the_sweep(
    command: list[str], out: Path, signum: int, env: dict[str, str], tmp_path: Path
) -> Stopped:
    """Start the sweep, signal it once its short cases are in the journal, let it exit.

    Its output goes to files, not pipes: a process that it left behind would hold a
    pipe open, and the exit would look later than it was.
    """
    stderr_path = tmp_path / f"stderr-{signum}.txt"
    with open(stderr_path, "w") as stderr, open(os.devnull, "w") as stdout:
        proc = subprocess.Popen(command, stdout=stdout, stderr=stderr, text=True, env=env)
    try:
        start = time.monotonic()
        while journal_rows(out) < 2 and proc.poll() is None:
            assert time.monotonic() - start < START_TIMEOUT_S, "the short cases never ended"
            time.sleep(0.05)
        time.sleep(SIGNAL_AFTER_ROWS_S)
        assert proc.poll() is None, "the sweep ended before the signal"
        before = descendants(proc.pid)
        signalled_at = time.monotonic()
        os.kill(proc.pid, signum)  # the sweep process alone, not its group
        proc.wait(timeout=30.0)
        exited_s = time.monotonic() - signalled_at
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return Stopped(proc.returncode, stderr_path.read_text(), before, signalled_at, exited_s)


def assert_all_gone(before: dict[int, str], marker: str, since: float) -> None:
    """Every process of the sweep ends within STOPPED_WITHIN_S of ``since``."""
    while (alive(before) or marked(marker)) and time.monotonic() - since < STOPPED_WITHIN_S:
        time.sleep(0.05)
    assert not alive(before), f"left running: {alive(before)} of {sorted(before)}"
    assert not marked(marker), f"left running: {marked(marker)}"


def assert_one_line(stderr: str, name: str, kept: int, out: Path) -> None:
    """The sweep's only message: the signal, the rows kept and how to resume."""
    assert "Traceback" not in stderr
    messages = [line for line in stderr.splitlines() if line.startswith("walker:")]
    assert messages == [
        f"walker: sweep stopped by {name}: {kept} of 4 cases kept in {out / 'rows.jsonl'}; "
        "--resume runs the rest"
    ], stderr


# ------------------------------------------------------------------------------- tests


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("sweep") / "signals.toml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def uninterrupted(sweep_file: Path, tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    out = tmp_path_factory.mktemp("uninterrupted")
    code, summary = run_sweep(load_sweep(sweep_file), out, workers=2, progress=False)
    assert code == 0, summary
    return comparable(out)


@pytest.fixture
def marker() -> Iterator[str]:
    """A fresh marker for a sweep's environment; whatever holds it at the end is killed,
    so that a failing test leaves no process behind."""
    marker = uuid.uuid4().hex
    yield marker
    for pid in marked(marker):
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)


def marked_env(marker: str, tmp_path: Path | None) -> dict[str, str]:
    """The environment of a sweep: the marker, and TMPDIR below ``tmp_path``."""
    env = {**os.environ, MARKER: marker}
    if tmp_path is not None:  # Ray's socket paths would grow too long below it
        (tmp_path / "tmp").mkdir()
        env["TMPDIR"] = str(tmp_path / "tmp")
    return env


def resume(sweep_file: Path, out: Path, env: dict[str, str]) -> None:
    resumed = subprocess.run(sweep_cli(sweep_file, out, "--resume"), capture_output=True,
                             text=True, timeout=120, env=env)  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert journal_rows(out) == 4


@pytest.mark.parametrize(
    ("signum", "exit_code"),
    [(signal.SIGTERM, EXIT_SIGTERM), (signal.SIGINT, EXIT_SIGINT)],
    ids=["SIGTERM", "SIGINT"],
)
def test_a_signal_stops_every_worker_and_the_sweep_resumes(
    sweep_file: Path,
    uninterrupted: list[dict],
    tmp_path: Path,
    marker: str,
    signum: int,
    exit_code: int,
) -> None:
    out = tmp_path / "out"
    env = marked_env(marker, tmp_path)
    stopped = signal_the_sweep(sweep_cli(sweep_file, out), out, signum, env, tmp_path)
    # The forkserver, its two workers and the resource tracker.
    assert len(stopped.before) >= 3, stopped.before
    assert_all_gone(stopped.before, marker, stopped.signalled_at)
    assert stopped.returncode == exit_code, stopped.stderr
    assert stopped.exited_s < STOPPED_WITHIN_S
    assert_one_line(stopped.stderr, signal.Signals(signum).name, 2, out)
    assert journal_rows(out) == 2  # the long cases were cut short: not kept
    assert list((tmp_path / "tmp").iterdir()) == []  # no temporary log left
    resume(sweep_file, out, env)
    assert comparable(out) == uninterrupted


def test_the_workers_stop_when_the_sweep_is_killed(
    sweep_file: Path, tmp_path: Path, marker: str
) -> None:
    # SIGKILL leaves the sweep no time to stop them: the workers see it go and stop.
    out = tmp_path / "out"
    env = marked_env(marker, tmp_path)
    stopped = signal_the_sweep(sweep_cli(sweep_file, out), out, signal.SIGKILL, env, tmp_path)
    assert len(stopped.before) >= 3, stopped.before
    assert_all_gone(stopped.before, marker, stopped.signalled_at)


def test_sigterm_stops_a_local_ray_cluster(
    sweep_file: Path, uninterrupted: list[dict], tmp_path: Path, marker: str
) -> None:
    pytest.importorskip("ray")
    out = tmp_path / "out"
    env = marked_env(marker, None)
    command = sweep_cli(sweep_file, out, "--backend", "ray")
    stopped = signal_the_sweep(command, out, signal.SIGTERM, env, tmp_path)
    # GCS, raylet, their agents and monitors, and the two task workers.
    assert len(stopped.before) >= 4, stopped.before
    assert_all_gone(stopped.before, marker, stopped.signalled_at)
    assert stopped.returncode == EXIT_SIGTERM, stopped.stderr
    assert stopped.exited_s < STOPPED_WITHIN_S
    assert_one_line(stopped.stderr, "SIGTERM", 2, out)
    # The rows do not depend on the backend (test_sweep.py): resume on the pool, which
    # starts in a second where Ray takes ten.
    resume(sweep_file, out, env)
    assert comparable(out) == uninterrupted
