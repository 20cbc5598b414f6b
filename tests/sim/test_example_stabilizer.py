"""The example package ``examples/ankle_zmp_stabilizer`` through walker's own front ends.

The package is a stabilizer written as a user would write one, installed beside walker
(``make`` installs it with the test extra) and found through its ``walker.stabilizers``
entry point. It runs through ``walker run`` (by ``--stabilizer`` and by a scenario's
``[stabilizer] kind``, with its own table), ``walker sweep`` (an axis over
``stabilizer.kind``) and CI baselines of its own
(``examples/ankle_zmp_stabilizer/baselines.json``, the tolerances of
``tests/baselines``; rewrite with ``python tests/sim/test_example_stabilizer.py
--update``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "ankle_zmp_stabilizer"
BASELINES = EXAMPLE / "baselines.json"
SCENARIOS = ("forward", "turn", "joystick", "push_swing_side")
KIND = "ankle_zmp"


def _require_example() -> None:
    from walker.components.registry import STABILIZERS

    if KIND not in STABILIZERS.names():
        pytest.skip(f"pip install -e {EXAMPLE.relative_to(ROOT)} (make does it) to test it")


def _cli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "walker.cli", *args],
        capture_output=True, text=True, timeout=300, cwd=cwd,
    )  # fmt: skip


def figures(name: str, log_dir: Path) -> dict[str, Any]:
    """The baseline figures of one shipped scenario on the example stabilizer."""
    sys.path.insert(0, str(ROOT / "tests"))
    from baselines import figures_of

    from walker.frontends.run import run_scenario
    from walker.model import RobotModel
    from walker.scenario import load_scenario, with_components

    scenario = with_components(load_scenario(ROOT / "scenarios" / f"{name}.toml"), stabilizer=KIND)
    result = run_scenario(scenario, robot=RobotModel(), log_path=log_dir / f"{name}.mcap")
    return figures_of(result)


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_example_stays_within_its_baseline(name: str, tmp_path: Path) -> None:
    _require_example()
    from baselines import compare

    base = json.loads(BASELINES.read_text())[name]
    failures = compare(figures(name, tmp_path), base)
    assert not failures, f"{name} ({KIND}): " + "; ".join(failures)


def test_walker_run_takes_the_kind_and_its_table_from_the_scenario(tmp_path: Path) -> None:
    _require_example()
    text = (ROOT / "scenarios" / "forward.toml").read_text()
    text += f'\n[stabilizer]\nkind = "{KIND}"\n\n[stabilizer.{KIND}]\ndamping_nms = 700.0\n'
    path = tmp_path / "forward_ankle.toml"
    path.write_text(text)
    proc = _cli("run", str(path), "--log", str(tmp_path / "run.mcap"), "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["passed"]
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("damping_nms = 700.0", "damping_nms = -1.0"))
    proc = _cli("run", str(bad), "--log", str(tmp_path / "bad.mcap"))
    assert proc.returncode == 2
    assert f"stabilizer.{KIND}.damping_nms: got -1.0" in proc.stderr


def test_walker_run_takes_the_kind_from_the_command_line(tmp_path: Path) -> None:
    _require_example()
    log = str(tmp_path / "run.mcap")
    forward = str(ROOT / "scenarios" / "forward.toml")
    proc = _cli("run", forward, "--stabilizer", KIND, "--log", log, "--json")
    assert proc.returncode == 0, proc.stderr
    proc = _cli("run", forward, "--stabilizer", "nope", "--log", log)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        f"walker: error: no stabilizer 'nope'; installed: walker, none, {KIND}"
    ]
    assert KIND in _cli("components").stdout


def test_walker_sweep_compares_two_stabilizers(tmp_path: Path) -> None:
    _require_example()
    sweep = tmp_path / "kinds.toml"
    sweep.write_text(
        f'base = "{ROOT / "scenarios" / "forward.toml"}"\n'
        '[set]\n"duration_s" = 3.0\n'
        f'[[axis]]\nkey = "stabilizer.kind"\nvalues = ["walker", "{KIND}"]\n'
    )
    out = tmp_path / "out"
    proc = _cli("sweep", str(sweep), "--workers", "1", "--out", str(out), "--json")
    assert proc.returncode in (0, 1), proc.stderr
    rows = [json.loads(line) for line in (out / "rows.jsonl").read_text().splitlines()]
    assert sorted(r["stabilizer.kind"] for r in rows) == sorted(["walker", KIND])
    assert all(r["error"] is None and not r["fell"] for r in rows), rows
    bad = tmp_path / "bad.toml"
    bad.write_text(sweep.read_text().replace(f'"{KIND}"', '"nope"'))
    proc = _cli("sweep", str(bad), "--out", str(tmp_path / "bad"))
    assert proc.returncode == 2 and "axis[0].values: no stabilizer 'nope'" in proc.stderr


if __name__ == "__main__":
    import tempfile

    if "--update" not in sys.argv:
        sys.exit("usage: python tests/sim/test_example_stabilizer.py --update")
    sys.path.insert(0, str(ROOT))
    with tempfile.TemporaryDirectory() as tmp:
        figs = {name: figures(name, Path(tmp)) for name in SCENARIOS}
    out = {
        name: {k: (round(v, 3) if isinstance(v, float) else v) for k, v in f.items()}
        for name, f in figs.items()
    }
    BASELINES.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {BASELINES}")
