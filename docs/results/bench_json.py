"""``make bench-json``: run ``walker bench --json`` and keep its figures, stamped with
what they were measured with, in ``docs/results/bench.json``; then the results pages
are written anew (``render.py``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

from tests.baselines import stamp  # noqa: E402


def main() -> int:
    done = subprocess.run(
        [sys.executable, "-m", "walker.cli", "bench", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )  # fmt: skip
    if done.returncode not in (0, 1):
        print(done.stderr, file=sys.stderr)
        return done.returncode
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["_stamp"] = stamp()
    (HERE / "bench.json").write_text(json.dumps(figures, indent=1, sort_keys=True) + "\n")
    return subprocess.run([sys.executable, str(HERE / "render.py")], check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
