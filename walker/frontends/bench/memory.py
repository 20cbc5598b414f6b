"""Peak memory and log size of a logged stroll, run in a child process."""

from __future__ import annotations

import json
import re
import resource
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

from walker.errors import WalkerError


@dataclass(frozen=True)
class MemoryBench:
    """Peak memory and log size of a logged stroll, run in a child process.

    Attributes:
        peak_rss_mb: Peak resident set size of the child, MiB.
        log_bytes_per_sim_s: Log file size per simulated second, bytes/s.
        sim_time_s: Simulated time of the run, s.
        wall_time_s: Wall time of the child, s.
    """

    peak_rss_mb: float
    log_bytes_per_sim_s: float
    sim_time_s: float
    wall_time_s: float


def shortened_scenario(path: Path, duration_s: float, directory: Path) -> Path:
    """A copy of a scenario file cut to ``duration_s``, without the later commands.

    The file is edited as text (the standard library reads TOML but does not write
    it): the top-level ``duration_s`` is replaced and every ``[[command]]`` or
    ``[[push]]`` table that starts at or after the new end is dropped.
    """
    text = path.read_text(encoding="utf-8")
    text, count = re.subn(
        r"^duration_s\s*=.*$", f"duration_s = {duration_s!r}", text, count=1, flags=re.M
    )
    if count != 1:
        raise WalkerError(f"{path}: no top-level duration_s to shorten")
    # Each table runs from its header to the next header.
    sections = re.split(r"(?m)^(?=\[)", text)
    kept = []
    for section in sections:
        if re.match(r"\[\[(command|push)\]\]", section):
            t_s = tomllib.loads(section.split("\n", 1)[1]).get("t_s", 0.0)
            if t_s >= duration_s:
                continue
        kept.append(section)
    out = directory / path.name
    out.write_text("".join(kept), encoding="utf-8")
    return out


def bench_memory(scenario_path: Path, log_dir: Path) -> MemoryBench:
    """Run ``walker run SCENARIO --json --log LOG`` in a child and read its peak RSS.

    ``RUSAGE_CHILDREN`` holds the largest peak of the waited-for children; this is the
    only child the benchmark starts.

    Raises:
        WalkerError: The child failed with another exit code than 0 or 1 (a failed
            expectation), or printed no result.
    """
    log = log_dir / "stroll.mcap"
    command = [
        sys.executable, "-m", "walker.cli", "run", str(scenario_path), "--json", "--log", str(log),
    ]  # fmt: skip
    start = time.perf_counter()
    child = subprocess.run(command, capture_output=True, text=True, check=False)
    wall_s = time.perf_counter() - start
    if child.returncode not in (0, 1):
        tail = child.stderr.strip().splitlines()[-1:] or ["no output"]
        raise WalkerError(f"walker run {scenario_path.name} exited {child.returncode}: {tail[0]}")
    result = json.loads(child.stdout)
    maxrss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rss_bytes = maxrss if sys.platform == "darwin" else 1024 * maxrss
    sim_time_s = float(result["sim_time_s"])
    return MemoryBench(rss_bytes / 2**20, log.stat().st_size / sim_time_s, sim_time_s, wall_s)
