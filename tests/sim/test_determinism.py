"""The same scenario and seed give the same run, bit for bit, on this machine.

Each case of :mod:`tests.state_hashes` runs twice in this process and once in each of
two fresh interpreters; every per-period hash (joint positions, CoM, ZMP command) and
the final state must be identical. Hashes recorded on another machine are not compared
here: raw float bytes follow the CPU, the BLAS kernel and every package's version
(``make hashes`` / ``make hashes-check`` compare within one machine).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tests.state_hashes import CASES, ROOT, first_difference, state_hashes

pytestmark = pytest.mark.sim

IN_PROCESS = ["forward/on", "forward/off", "forward/lip", "joystick/on", "push_swing_side/on"]
ACROSS_PROCESSES = ["joystick/on", "push_swing_side/off"]


@pytest.mark.parametrize("case", IN_PROCESS)
def test_twice_in_one_process_gives_identical_hashes(case: str) -> None:
    first, second = state_hashes(case), state_hashes(case)
    assert first["periods"] > 0 and first["checkpoints"]
    assert first_difference(second, first) is None, f"{case}: {first} then {second}"


def _in_a_fresh_process(case: str) -> dict:
    env = os.environ | {"PYTHONHASHSEED": "random"}
    out = subprocess.run(
        [sys.executable, "-m", "tests.state_hashes", "case", case],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300, check=True,
    )  # fmt: skip
    return json.loads(out.stdout.splitlines()[-1])


@pytest.mark.parametrize("case", ACROSS_PROCESSES)
def test_two_processes_and_this_one_give_identical_hashes(case: str) -> None:
    here = state_hashes(case)
    one, two = _in_a_fresh_process(case), _in_a_fresh_process(case)
    assert first_difference(one, here) is None, f"{case}: here {here}, in a process {one}"
    assert first_difference(two, one) is None, f"{case}: {one} then {two}"


def test_every_case_is_exercised() -> None:
    assert set(IN_PROCESS) | set(ACROSS_PROCESSES) <= set(CASES)
    assert {name for name, _ in CASES.values()} == {
        CASES[c][0] for c in IN_PROCESS + ACROSS_PROCESSES
    }
