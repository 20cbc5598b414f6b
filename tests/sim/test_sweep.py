"""``walker sweep``: the same rows whatever the workers or backend, errors and resume.

Every sweep here is tiny: ``scenarios/sweeps/smoke.toml`` (4 cases of 2.5 s) or a
two-case file written by the test.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from walker.frontends.random_joystick import RandomJoystick, random_commands
from walker.frontends.sweep import (
    TIMING_COLUMNS,
    Sweep,
    case_seed,
    load_sweep,
    push_tolerance,
    run_sweep,
)
from walker.planning.footsteps import StepLimits
from walker.scenario import load_scenario, parse_scenario

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
SWEEPS = ROOT / "scenarios" / "sweeps"
SMOKE = SWEEPS / "smoke.toml"


def comparable(out: Path) -> list[dict[str, Any]]:
    """The Parquet rows without the wall times and log paths (NaN as None)."""
    import pyarrow.parquet as pq

    rows = pq.read_table(out / "rows.parquet").to_pylist()
    return [
        {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in r.items()
            if k not in TIMING_COLUMNS
        }
        for r in rows
    ]


@pytest.fixture(scope="module")
def smoke() -> Sweep:
    return load_sweep(SMOKE)


@pytest.fixture(scope="module")
def serial(smoke: Sweep, tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    out = tmp_path_factory.mktemp("serial")
    code, summary = run_sweep(smoke, out, workers=1, progress=False)
    assert code == 0, summary
    return comparable(out)


def test_sweep_cases_and_seeds(smoke: Sweep) -> None:
    assert len(smoke.cases) == 4
    assert [c.seed for c in smoke.cases] == [case_seed(7, i) for i in range(4)]
    first = parse_scenario(smoke.cases[0].text)
    assert first.stabilizer.enabled and first.seed == smoke.cases[0].seed
    # push[0].impulse_ns = 2 N s over the base push's 0.1 s, along +x.
    assert first.pushes[0].force_n == pytest.approx((20.0, 0.0, 0.0))
    assert first.pushes[0].impulse_ns == pytest.approx(2.0)
    assert not parse_scenario(smoke.cases[3].text).stabilizer.enabled


def test_two_workers_give_the_same_rows(
    smoke: Sweep, serial: list[dict[str, Any]], tmp_path: Path
) -> None:
    code, summary = run_sweep(smoke, tmp_path, workers=2, progress=False)
    assert code == 0
    assert comparable(tmp_path) == serial
    assert len(serial) == 4 and all(r["end_reason"] == "completed" for r in serial)
    assert summary["push_tolerance"][0]["survived_up_to_ns"] == 4.0
    assert (tmp_path / "summary.png").stat().st_size > 0


def test_ray_backend_gives_the_same_rows(
    smoke: Sweep, serial: list[dict[str, Any]], tmp_path: Path
) -> None:
    pytest.importorskip("ray")
    code, _ = run_sweep(smoke, tmp_path, workers=2, backend="ray", progress=False)
    assert code == 0
    assert comparable(tmp_path) == serial


def test_resume_after_an_interruption_gives_the_same_rows(
    smoke: Sweep, serial: list[dict[str, Any]], tmp_path: Path
) -> None:
    # An interrupted sweep keeps the rows it finished: here the first two cases.
    code, summary = run_sweep(smoke, tmp_path, workers=2, limit=2, progress=False)
    # --limit leaves the rest on purpose: the exit code is the run cases' verdict.
    assert summary["finished"] == 2 and code == (0 if summary["failed"] == 0 else 1)
    code, summary = run_sweep(smoke, tmp_path, workers=2, resume=True, progress=False)
    assert code == 0 and summary["finished"] == 4
    assert comparable(tmp_path) == serial
    assert len((tmp_path / "rows.jsonl").read_text().splitlines()) == 4


def test_a_raising_case_is_an_error_row(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    sweep_file = tmp_path / "bad_case.toml"
    pushed = (ROOT / "scenarios" / "push_forward.toml").as_posix()
    # Each value is a valid scenario on its own; the body is looked up in the model only
    # when the case runs.
    sweep_file.write_text(
        f'base = "{pushed}"\nseed = 3\n[set]\n"duration_s" = 4.0\n'
        '[[axis]]\nkey = "push[0].body"\nvalues = ["pelvis", "torso"]\n'
    )
    code, summary = run_sweep(load_sweep(sweep_file), tmp_path / "out", workers=2)
    assert code == 1
    assert summary["finished"] == 2 and summary["errors"] == 1
    rows = comparable(tmp_path / "out")
    assert rows[0]["end_reason"] == "completed" and rows[0]["error"] is None
    assert rows[1]["end_reason"] == "error" and "push[0].body" in rows[1]["error"]
    assert "case 1 (seed" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('base = "../forward.toml"\n[[axis]]\nkey = "walk.single_suport_s"\nvalues = [1]\n',
         "unknown key"),
        ('base = "../forward.toml"\n[[axis]]\nkey = "push[0].t_s"\nvalues = [1.0]\n',
         "push[0].t_s: the base has 0"),
        ('base = "../forward.toml"\n[[axis]]\nkey = "terrain.feature[0].rise_m"\n'
         'values = [0.1]\n', "the base has 0 [[terrain.feature]]"),
        ('base = "../missing.toml"\n', "no scenario file"),
        ('base = "../forward.toml"\n[[axis]]\nkey = "walk.single_support_s"\n'
         'values = [0.7, -1.0]\n', "axis[0].values[1]: walk.single_support_s = -1.0 gives"),
        ('base = "../forward.toml"\n[[axis]]\nkey = "walk.single_support_s"\n'
         'values = ["fast"]\n', "axis[0].values[0]: walk.single_support_s = 'fast'"),
        ('base = "../forward.toml"\n[[axis]]\nkey = "seed"\nvalues = [true]\n',
         "axis[0].values[0]: seed = True gives seed"),
        ('base = "../push_forward.toml"\n[[axis]]\nkey = "push[0].direction_deg"\n'
         'values = ["left"]\n', "axis[0].values[0]: push[0].direction_deg = 'left'"),
        ('base = "../push_forward.toml"\n[[axis]]\nkey = "push[0].impulse_ns"\n'
         'values = [true]\n', "axis[0].values[0]: push[0].impulse_ns = True"),
        ('base = "../forward.toml"\n[random_joystick]\nruns = 1000000000\n',
         "random_joystick.runs: 1000000000 cases; a sweep holds at most 100000"),
        ('base = "../forward.toml"\n[random_joystick]\ninterval_s = [1e-6, 1e-6]\n',
         "random_joystick.interval_s"),
        ("base = [\n", "invalid TOML"),
    ],
)  # fmt: skip
def test_a_bad_sweep_file_exits_2_in_one_line(tmp_path: Path, text: str, message: str) -> None:
    sweeps = tmp_path / "sweeps"
    sweeps.mkdir()
    for name in ("forward", "push_forward"):
        (tmp_path / f"{name}.toml").write_text((ROOT / "scenarios" / f"{name}.toml").read_text())
    (sweeps / "bad.toml").write_text(text)
    proc = subprocess.run(
        [sys.executable, "-m", "walker.cli", "sweep", str(sweeps / "bad.toml"),
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("walker: error:") and message in lines[0]


def test_ray_missing_exits_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    from walker.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert main(["sweep", str(SMOKE), "--backend", "ray"]) == 2
    assert "pip install 'walker[ray]'" in capsys.readouterr().err


def test_export_case_is_a_standalone_scenario(smoke: Sweep, tmp_path: Path) -> None:
    from walker.cli import main

    assert main(["sweep", str(SMOKE), "--out", str(tmp_path), "--export-case", "3"]) == 0
    scenario = load_scenario(tmp_path / "case-0003.toml")
    assert scenario.seed == smoke.cases[3].seed and not scenario.stabilizer.enabled


def test_random_joystick_covers_the_envelope_and_repeats() -> None:
    joystick = RandomJoystick(duration_s=600.0)
    a = random_commands(joystick, np.random.default_rng(5))
    assert a == random_commands(joystick, np.random.default_rng(5))
    assert a != random_commands(joystick, np.random.default_rng(6))
    limits = StepLimits()
    moves = [e.params for e in a if not e.params.stop]
    assert 0 < len(a) - len(moves) < len(a) / 4
    assert min(p.sx_m for p in moves) < limits.sx_min_m + 0.05
    assert max(p.sx_m for p in moves) > limits.sx_max_m - 0.05
    assert max(abs(p.stheta_rad) for p in moves) > limits.stheta_max_rad - 0.1
    assert all(0.8 - 1e-9 <= b.t_s - e.t_s <= 2.4 + 1e-9 for e, b in zip(a, a[1:], strict=False))


def test_shipped_sweeps_load() -> None:
    table = load_sweep(SWEEPS / "push_table.toml")
    assert len(table.cases) == 36 * 4 * 2
    push = parse_scenario(table.cases[-1].text).pushes[0]  # 270 deg, open loop, 80 N s
    assert push.force_n == pytest.approx((0.0, -800.0, 0.0), abs=1e-6)
    campaign = load_sweep(SWEEPS / "random_joystick.toml")
    assert len(campaign.cases) == 100
    scenario = parse_scenario(campaign.cases[99].text)
    assert scenario.duration_s == 30.0 and len(scenario.commands) > 10


@pytest.mark.parametrize(
    ("name", "key", "field", "scale"),
    [
        ("terrain_slope", "angle_deg", "angle_rad", math.pi / 180.0),
        ("terrain_stairs", "rise_m", "rise_m", 1.0),
        ("terrain_step", "rise_m", "rise_m", 1.0),
        ("terrain_step_up", "rise_m", "rise_m", 1.0),
        ("terrain_friction", "mu", "mu", 1.0),
    ],
)  # fmt: skip
def test_terrain_sweeps_vary_their_feature(name: str, key: str, field: str, scale: float) -> None:
    sweep = load_sweep(SWEEPS / f"{name}.toml")
    _, values = sweep.axes[0]
    assert len(sweep.cases) == 2 * len(values)
    seen = []
    for case in sweep.cases:
        scenario = parse_scenario(case.text)
        (feature,) = scenario.terrain.features
        seen.append((round(getattr(feature, field) / scale, 9), scenario.stabilizer.enabled))
    assert sorted(seen) == sorted((v, on) for v in values for on in (True, False))


@pytest.mark.parametrize(("name", "cell_m"), [("terrain_rough", 0.04), ("terrain_rough_wide", 0.3)])
def test_the_rough_sweeps_vary_amplitude_and_seed(name: str, cell_m: float) -> None:
    sweep = load_sweep(SWEEPS / f"{name}.toml")
    assert len(sweep.cases) == 6 * 9 * 2
    seen = set()
    for case in sweep.cases:
        (patch,) = parse_scenario(case.text).terrain.features
        seen.add((patch.amplitude_m, patch.seed))
        assert patch.cell_m == cell_m
    assert len(seen) == 6 * 9


def test_a_terrain_key_the_feature_lacks_is_refused(tmp_path: Path) -> None:
    from walker.errors import ScenarioError

    text = (SWEEPS / "terrain_slope.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("feature[0].angle_deg", "feature[0].rise_m"))
    with pytest.raises(ScenarioError, match="a 'slope' feature has: kind, start_x_m"):
        load_sweep(bad)


def test_push_tolerance_is_the_first_failure_minus_one_step(smoke: Sweep) -> None:
    # Survival is not monotone near the limit: 2 fell, 4 survived -> survived up to none.
    rows = [
        {"case": 0, "end_reason": "completed", "fell": False},
        {"case": 1, "end_reason": "completed", "fell": False},
        {"case": 2, "end_reason": "fall", "fell": True},
        {"case": 3, "end_reason": "completed", "fell": False},
    ]
    by_loop = {t["stabilizer.enabled"]: t for t in push_tolerance(rows, smoke)}
    assert by_loop[True]["survived_up_to_ns"] == 4.0
    assert by_loop[False]["survived_up_to_ns"] is None
    assert by_loop[False]["first_failure_ns"] == 2.0
