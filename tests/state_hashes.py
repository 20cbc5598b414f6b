"""Per-period state hashes of a few scenarios, and the float path they depend on.

A hash is a SHA-256 chained over every control period's joint positions, CoM and ZMP
command (their raw float64 bytes), cut every :data:`CHECKPOINT_PERIODS` periods, and the
final ``qpos``/``qvel``. Raw bytes are exact only on one float path: the same MuJoCo,
numpy, scipy, mink and QP solver, the same CPU features and BLAS kernel. So:

* ``tests/sim/test_determinism.py`` (in the suite) runs each case twice in one process
  and once in each of two fresh processes, and asserts the hashes are identical;
* recorded hashes never leave the machine that wrote them: ``make hashes`` records them
  with :func:`fingerprint` into ``build/state_hashes.json`` (not committed), and ``make
  hashes-check`` compares a fresh run with them, refusing when the fingerprint differs.
  That is the before/after check of a change that must not move the physics.

Usage::

    python -m tests.state_hashes record [FILE]   # default build/state_hashes.json
    python -m tests.state_hashes check [FILE]    # exit 1 on a difference
    python -m tests.state_hashes case NAME       # one case's hashes as JSON
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import importlib.metadata
import json
import platform
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_FILE = ROOT / "build" / "state_hashes.json"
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
FLOAT_PATH_PACKAGES = ("mujoco", "numpy", "scipy", "mink", "daqp", "qpsolvers")


def _cpu() -> dict[str, str]:
    """The CPU's model name and a digest of its feature flags (Linux), else platform's."""
    model, flags = platform.processor(), ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and not model:
                model = value.strip()
            elif key.strip() == "flags" and not flags:
                flags = " ".join(sorted(value.split()))
    except OSError:
        pass
    digest = hashlib.sha256(flags.encode()).hexdigest()[:16] if flags else ""
    return {"cpu": model or "unknown", "cpu_flags": digest}


def _numpy_float_path() -> dict[str, str]:
    """numpy's BLAS and the SIMD features its kernels dispatch on here."""
    import numpy as np

    out: dict[str, str] = {}
    try:
        config = np.show_config(mode="dicts")
        blas = config["Build Dependencies"]["blas"]
        out["blas"] = f"{blas.get('name')} {blas.get('version')}"
        simd = config["SIMD Extensions"]
        out["simd_found"] = ",".join(simd.get("found", []))
    except (KeyError, TypeError, AttributeError):
        out["blas"] = "unknown"
    return out


def fingerprint() -> dict[str, str]:
    """Everything the raw hashes depend on that can be read off this machine."""
    out = {"python": platform.python_version(), "machine": platform.machine()}
    for name in FLOAT_PATH_PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out | _cpu() | _numpy_float_path()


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


def first_difference(got: dict[str, Any], expected: dict[str, Any]) -> str | None:
    """Where two hash records of one case part, or ``None`` when they are equal."""
    if got == expected:
        return None
    pairs = zip(got["checkpoints"], expected["checkpoints"], strict=False)
    first = next((i for i, (a, b) in enumerate(pairs) if a != b), None)
    return "the end" if first is None else f"period {(first + 1) * CHECKPOINT_PERIODS}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.state_hashes")
    parser.add_argument("action", choices=("record", "check", "case"))
    parser.add_argument("target", nargs="?", help="the file (record, check) or the case")
    args = parser.parse_args(argv)
    if args.action == "case":
        if args.target not in CASES:
            parser.error(f"case: one of {', '.join(CASES)}")
        print(json.dumps(state_hashes(args.target)))
        return 0
    path = Path(args.target) if args.target else DEFAULT_FILE
    if args.action == "record":
        out = {"fingerprint": fingerprint(), "cases": {c: state_hashes(c) for c in CASES}}
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(out, indent=1) + "\n")
        print(f"recorded {len(CASES)} cases in {path}")
        return 0
    try:
        recorded = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        print(f"{path}: cannot read recorded hashes ({exc}); run `make hashes` first")
        return 2
    here = fingerprint()
    if recorded.get("fingerprint") != here:
        diff = {
            k: (recorded.get("fingerprint", {}).get(k), v)
            for k, v in here.items()
            if recorded.get("fingerprint", {}).get(k) != v
        }
        print(f"{path}: recorded on another float path, not comparable: {diff}")
        return 2
    bad = 0
    for case, expected in recorded["cases"].items():
        where = first_difference(state_hashes(case), expected)
        print(f"{case:22s} {'identical' if where is None else 'differs from ' + where}")
        bad += where is not None
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
