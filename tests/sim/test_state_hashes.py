"""Bit-for-bit: walker's own components, chosen through the registry, give the figures
they gave before there was a registry.

``state_hashes.json`` (next to this file) holds, per case, a SHA-256 chained over every
control period's joint positions, CoM and ZMP command (their raw float64 bytes), taken
every :data:`CHECKPOINT_PERIODS` periods, and the final ``qpos``/``qvel``. The hashes are
of raw bytes, so they are exact only with the same MuJoCo, numpy and machine that
recorded them: elsewhere the test skips (the tolerance baselines of
``tests/baselines`` still hold there). Rewrite the file with::

    MUJOCO_GL=egl python tests/sim/test_state_hashes.py --update

only for a change that is meant to change the physics.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import platform
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = Path(__file__).resolve().parent / "state_hashes.json"
CHECKPOINT_PERIODS = 200
CASES: dict[str, tuple[str, dict[str, Any]]] = {
    "forward/on": ("forward", {}),
    "forward/off": ("forward", {"stabilizer": False}),
    "forward/lip": ("forward", {"generator": "lip"}),
    "joystick/on": ("joystick", {}),
    "joystick/off": ("joystick", {"stabilizer": False}),
    "push_swing_side/on": ("push_swing_side", {}),
    "push_swing_side/off": ("push_swing_side", {"stabilizer": False}),
}


def environment() -> dict[str, str]:
    """What the raw hashes depend on."""
    import mujoco
    import numpy as np

    return {
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }


def state_hashes(case: str) -> dict[str, Any]:
    """Run one case and hash its periods."""
    from walker.control.episode import run_episode
    from walker.frontends.run import episode_for, simulation_for
    from walker.model import RobotModel
    from walker.scenario import command_at, load_scenario, with_overrides

    name, options = CASES[case]
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    if "generator" in options:
        walk = dataclasses.replace(scenario.walk, generator=options["generator"])
        scenario = with_overrides(scenario, walk=walk)
    robot = RobotModel()
    sim = simulation_for(scenario, robot, options.get("stabilizer"))
    episode = episode_for(scenario, sim)
    digest = hashlib.sha256()
    checkpoints: list[str] = []

    class _Hasher:
        periods = 0

        def command(self, t_s: float, command: object) -> None: ...

        def push(self, t_s: float, push: object) -> None: ...

        def end(self, end: object) -> None: ...

        def period(self, record: Any) -> None:
            for value in (record.q_rad, record.p_world_com, record.zmp_command_xy):
                digest.update(value.astype("<f8").tobytes())
            self.periods += 1
            if self.periods % CHECKPOINT_PERIODS == 0:
                checkpoints.append(digest.hexdigest()[:16])

    hasher = _Hasher()
    episode.recorders.append(hasher)
    end = run_episode(episode, lambda t: command_at(scenario, t), scenario.duration_s)
    final = hashlib.sha256(sim.data.qpos.tobytes() + sim.data.qvel.tobytes()).hexdigest()
    return {
        "periods": hasher.periods,
        "end_reason": end.reason.value,
        "checkpoints": checkpoints,
        "final_state": final[:32],
    }


def _recorded() -> dict[str, Any]:
    return json.loads(FIXTURE.read_text()) if FIXTURE.exists() else {}


@pytest.mark.parametrize("case", list(CASES))
def test_state_hashes_are_unchanged(case: str) -> None:
    recorded = _recorded()
    if recorded.get("environment") != environment():
        pytest.skip(f"hashes recorded under {recorded.get('environment')}, not here")
    expected = recorded["cases"][case]
    got = state_hashes(case)
    if got != expected:
        pairs = zip(got["checkpoints"], expected["checkpoints"], strict=False)
        first = next((i for i, (a, b) in enumerate(pairs) if a != b), None)
        where = "the end" if first is None else f"period {(first + 1) * CHECKPOINT_PERIODS}"
        pytest.fail(f"{case}: the state differs from the recorded one by {where}: {got}")


if __name__ == "__main__":
    if "--update" not in sys.argv:
        sys.exit("usage: python tests/sim/test_state_hashes.py --update")
    sys.path.insert(0, str(ROOT))
    out = {"environment": environment(), "cases": {c: state_hashes(c) for c in CASES}}
    FIXTURE.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {FIXTURE}")
