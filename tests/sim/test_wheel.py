"""The wheel walks without a checkout.

``python -m build`` makes the wheel from this tree (no build isolation: the locked
setuptools builds it, nothing is downloaded). It is installed into a fresh venv whose
only other packages are this venv's dependencies, seen through a folder that leaves
walker and the example plugin out; the checkout is not on the path, and the commands run
from an empty folder. There, each robot walks a shipped scenario named, not pathed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import walker

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
OURS = ("walker", "__editable__", "ankle_zmp", "walker_ankle")
"""Entries of this venv's site-packages that are walker's or the example plugin's."""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(out),
         str(ROOT)],
        check=True, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    (path,) = out.glob("walker-*.whl")
    return path


@pytest.fixture(scope="module")
def venv(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", str(root)], check=True, timeout=300)
    python = root / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheel)],
        check=True, timeout=300,
    )  # fmt: skip
    deps = root / "deps"
    deps.mkdir()
    for entry in Path(sysconfig.get_paths()["purelib"]).iterdir():
        if not entry.name.lower().startswith(OURS) and not entry.name.endswith(".pth"):
            (deps / entry.name).symlink_to(entry)
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True,
    ).stdout.strip()  # fmt: skip
    (Path(site) / "dependencies.pth").write_text(f"{deps}\n")
    return root


def _run(venv: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env |= {"MUJOCO_GL": "egl", "PATH": f"{venv / 'bin'}:{env.get('PATH', '')}"}
    return subprocess.run(
        [str(venv / "bin" / "walker"), *args],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def test_the_wheel_carries_the_robots_scenarios_and_types(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "walker/py.typed" in names
    for robot in ("hrp2l", "talos", "g1"):
        assert f"walker/data/models/{robot}/robot.toml" in names
    assert "walker/data/models/hrp2l/hrp2l.xml" in names
    shipped = {
        p.relative_to(ROOT / "scenarios").as_posix() for p in ROOT.glob("scenarios/**/*.toml")
    }
    assert len(shipped) > 20
    assert {f"walker/data/scenarios/{s}" for s in shipped} <= names
    assert wheel.name.startswith(f"walker-{walker.__version__}-")


def test_the_installed_walker_is_the_wheels(venv: Path, tmp_path: Path) -> None:
    done = subprocess.run(
        [str(venv / "bin" / "python"), "-c", "import walker, walker.data; print(walker.__file__);"
         "print(walker.data.scenarios_dir())"],
        cwd=tmp_path, capture_output=True, text=True, check=True,
    )  # fmt: skip
    module, scenarios = done.stdout.split()
    assert module.startswith(str(venv)) and scenarios.startswith(str(venv))
    assert not module.startswith(str(ROOT))
    version = _run(venv, tmp_path, "--version")
    assert version.returncode == 0 and version.stdout.startswith(f"walker {walker.__version__} (")


@pytest.mark.parametrize(
    ("robot", "scenario"),
    [("hrp2l", "terrain/stairs_known"), ("talos", "forward"), ("g1", "forward.toml")],
)
def test_each_robot_walks_a_shipped_scenario_by_name(
    venv: Path, tmp_path: Path, robot: str, scenario: str
) -> None:
    done = _run(venv, tmp_path, "run", scenario, "--robot", robot, "--log", "walk.mcap")
    assert done.returncode == 0, done.stderr
    assert "PASSED" in done.stdout
    assert (tmp_path / "walk.mcap").stat().st_size > 10_000
