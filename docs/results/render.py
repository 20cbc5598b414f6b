"""Write the results pages from the JSON the measurements leave: ``make results``.

* ``baselines.md`` from ``tests/baselines/baselines*.json`` (``make baselines``): every
  shipped scenario on every robot, closed and open loop;
* ``bench.md`` from ``docs/results/bench.json`` (``walker bench --json >
  docs/results/bench.json``), when it is there.

Each table is stamped with what the figures were measured with (walker, MuJoCo, mink,
numpy and Python versions, the CPU, the commit), read from the JSON. No figure is typed
by hand: ``tests/unit/test_results_pages.py`` fails when a page differs from what this
script writes from its JSON.

Usage: ``python docs/results/render.py [--check]`` (``--check``: exit 1 when a page is
stale, write nothing).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BASELINES = ROOT / "tests" / "baselines"
ROBOTS = {"hrp2l": "baselines.json", "talos": "baselines_talos.json", "g1": "baselines_g1.json"}
ROBOT_TITLES = {"hrp2l": "HRP-2L-like biped", "talos": "PAL Robotics Talos", "g1": "Unitree G1"}
COLUMNS = (
    ("zmp_error_rms_mm", "ZMP error RMS (mm)"),
    ("zmp_error_max_mm", "max (mm)"),
    ("zmp_margin_min_mm", "margin (mm)"),
    ("ft_zmp_rms_mm", "F/T vs contact RMS (mm)"),
    ("distance_m", "distance (m)"),
    ("end_reason", "end"),
)
HEADER = "<!-- written by docs/results/render.py from {source}; do not edit -->\n"


def _cell(value: Any, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, bool) or not isinstance(value, float | int):
        return str(value)
    return f"{value:.{digits}f}"


def stamp_line(stamp: dict[str, str]) -> str:
    """One line naming what the figures were measured with."""
    if not stamp:
        return "_Measured before the files carried a stamp._"
    return (
        f"_Measured with walker {stamp.get('walker')}, MuJoCo {stamp.get('mujoco')}, mink "
        f"{stamp.get('mink')}, numpy {stamp.get('numpy')}, Python {stamp.get('python')}, on "
        f"{stamp.get('cpu')}, at commit {stamp.get('commit')}._"
    )


def robot_table(data: dict[str, Any]) -> list[str]:
    """The table of one robot's baselines file: a row per scenario and loop."""
    head = "| scenario | loop | " + " | ".join(title for _, title in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 2)]
    for name in sorted(k for k in data if not k.startswith("_")):
        for setting in ("on", "off"):
            figures = data[name].get(setting)
            if figures is None:
                continue
            loop = "closed" if setting == "on" else "open"
            fell = " (fell)" if figures.get("fell") else ""
            cells = [_cell(figures.get(key), 2 if key == "distance_m" else 1) for key, _ in COLUMNS]
            lines.append(f"| `{name}` | {loop}{fell} | " + " | ".join(cells) + " |")
    return lines


def baselines_page() -> str:
    lines = [HEADER.format(source="tests/baselines/baselines*.json"), "# Baselines", ""]
    lines += [
        "Every shipped scenario, closed loop (walker's stabilizer and push recovery) and open",
        "loop (the pattern replayed), on each robot; a scenario written for the HRP-2L is",
        "mapped onto the other robots' reach, CoM band and mass. The suite checks each run",
        "against these figures with the tolerances of {doc}`../development` (CI checks):",
        "an error may grow to 1.3 times its baseline (or 2 mm more), a margin shrink by 30 %.",
        "ZMP error: the contact-sensor ZMP against the planned ZMP, samples with a foot on the",
        "floor; margin: the measured ZMP's least distance inside the support polygon.",
        "",
    ]
    for robot, file in ROBOTS.items():
        path = BASELINES / file
        if not path.exists():
            continue
        data = json.loads(path.read_text())
        lines += [f"## {ROBOT_TITLES[robot]} (`{robot}`)", "", stamp_line(data.get("_stamp", {}))]
        lines += ["", *robot_table(data), ""]
    return "\n".join(lines).rstrip() + "\n"


BENCH_ROWS = (
    ("regeneration_ms_median", "three-step regeneration, multi-body correction, median", "ms"),
    ("closed_loop_rtf", "closed loop, logged: simulated ÷ wall time", "×"),
    ("closed_loop_unlogged_rtf", "closed loop, not logged", "×"),
    ("physics_only_rtf", "physics alone (mj_step)", "×"),
    ("overhead_ratio", "overhead: physics alone ÷ closed loop", "×"),
    ("env_steps_per_s", "gymnasium env steps a second", "1/s"),
    ("sweep_speedup_ratio", "sweep: two workers' time ÷ one worker's", "–"),
    ("peak_rss_mb", "peak resident memory", "MB"),
    ("log_bytes_per_sim_s", "log size per simulated second", "B"),
)  # fmt: skip


def bench_page(bench: dict[str, Any]) -> str:
    lines = [HEADER.format(source="docs/results/bench.json"), "# Benchmarks", ""]
    lines += [
        "`walker bench --json` on one machine; the machines are noisy, so each figure is a",
        "median over repeats (the bench's own settings). Compare figures only within one",
        "machine.",
        "",
        stamp_line(bench.get("_stamp", {})),
        "",
        "| figure | value | unit |",
        "|---|---|---|",
    ]
    for key, title, unit in BENCH_ROWS:
        if key in bench:
            lines.append(f"| {title} | {_cell(bench[key], 2)} | {unit} |")
    return "\n".join(lines).rstrip() + "\n"


README_SCENARIOS = ("forward", "turn", "joystick", "push_swing_side")
README_BEGIN = (
    "<!-- results: written by docs/results/render.py from tests/baselines; do not edit -->"
)
README_END = "<!-- results end -->"


def readme_tables() -> str:
    """The README's results: a small table per robot, four scenarios, both loops."""
    lines = [README_BEGIN, ""]
    for robot, file in ROBOTS.items():
        data = json.loads((BASELINES / file).read_text())
        lines += [f"**{ROBOT_TITLES[robot]}** (`--robot {robot}`). "
                  + stamp_line(data.get("_stamp", {})), ""]  # fmt: skip
        lines += [
            "| scenario | closed loop: ZMP RMS / max, margin (mm) | open loop |",
            "|---|---|---|",
        ]
        for name in README_SCENARIOS:
            on, off = data[name]["on"], data[name]["off"]

            def cell(f: dict[str, Any]) -> str:
                if f.get("fell"):
                    return "falls"
                return (f"{_cell(f['zmp_error_rms_mm'])} / {_cell(f['zmp_error_max_mm'])}, "
                        f"{_cell(f['zmp_margin_min_mm'])}")  # fmt: skip

            lines.append(f"| `{name}` | {cell(on)} | {cell(off)} |")
        lines.append("")
    lines.append(README_END)
    return "\n".join(lines)


def readme_text() -> str:
    """README.md with its results block written anew."""
    text = (ROOT / "README.md").read_text()
    begin, end = text.index(README_BEGIN), text.index(README_END) + len(README_END)
    return text[:begin] + readme_tables() + text[end:]


def pages() -> dict[Path, str]:
    """Every results page and its text, from the JSON as it is now."""
    out = {HERE / "baselines.md": baselines_page(), ROOT / "README.md": readme_text()}
    bench = HERE / "bench.json"
    if bench.exists():
        out[HERE / "bench.md"] = bench_page(json.loads(bench.read_text()))
    return out


def main(argv: list[str]) -> int:
    stale = [path for path, text in pages().items()
             if not path.exists() or path.read_text() != text]  # fmt: skip
    if "--check" in argv:
        for path in stale:
            print(f"{path.relative_to(ROOT)}: stale; run make results")
        return 1 if stale else 0
    for path, text in pages().items():
        path.write_text(text)
    print(f"wrote {len(pages())} pages, {len(stale)} changed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
