"""Every shipped scenario on walker's stabilizer, on ankle_zmp and open loop: a table.

Run from the repository root, after ``pip install -e examples/ankle_zmp_stabilizer``::

    MUJOCO_GL=egl python examples/ankle_zmp_stabilizer/compare.py > /tmp/compare.md

Each row: the scenario's verdict (its own ``[expect]`` table) and the ZMP tracking
figures (RMS and largest error of the measured against the planned ZMP, and the
smallest margin of the measured ZMP inside the support polygon, mm).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from walker.frontends.run import run_scenario
from walker.model import RobotModel
from walker.scenario import load_scenario, with_components

ROOT = Path(__file__).resolve().parents[2]
SETTINGS = {
    "walker": {"stabilizer": "walker"},
    "ankle_zmp": {"stabilizer": "ankle_zmp"},
    "none": {"stabilizer": "none"},
}


def main() -> int:
    robot = RobotModel()
    names = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
    print("| scenario | stabilizer | verdict | ZMP error RMS / max, mm | margin min, mm |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            for label, choice in SETTINGS.items():
                scenario = with_components(
                    load_scenario(ROOT / "scenarios" / f"{name}.toml"), **choice
                )
                r = run_scenario(scenario, robot=robot, log_path=Path(tmp) / "run.mcap")
                verdict = "pass" if r.passed else ("fell" if r.fell else "fail")
                print(
                    f"| {name} | {label} | {verdict} | {r.zmp_error_rms_mm:.1f} / "
                    f"{r.zmp_error_max_mm:.1f} | {r.zmp_margin_min_mm:.1f} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
