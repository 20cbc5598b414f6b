"""``walker sweep SWEEP``: the command."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from walker.errors import EXIT_OK, WalkerError
from walker.frontends.outputs import check_output_dir
from walker.frontends.sweep.file import export_case, load_sweep
from walker.frontends.sweep.runner import run_sweep
from walker.frontends.sweep.summary import summary_text
from walker.robots import find_description

MAX_WORKERS = 1024
"""The most worker processes a sweep starts (``--workers``)."""


def main_sweep(args: argparse.Namespace) -> int:
    """``walker sweep``: the CLI's entry point."""
    if args.workers is not None and args.workers < 1:
        raise WalkerError(f"--workers {args.workers}: must be >= 1")
    if args.limit is not None and args.limit < 0:
        raise WalkerError(f"--limit {args.limit}: must be >= 0")
    if args.address is not None and args.backend != "ray":
        raise WalkerError("--address needs --backend ray")
    if args.backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise WalkerError(
                "--backend ray needs the ray extra: pip install 'walker[ray]'"
            ) from None
    if args.workers is not None and args.workers > MAX_WORKERS:
        raise WalkerError(f"--workers {args.workers}: at most {MAX_WORKERS}")
    if args.robot is not None:
        find_description(args.robot)  # an unknown robot: one line, before any worker
    sweep = load_sweep(args.sweep)
    out = check_output_dir(
        args.out if args.out is not None else Path("logs") / "sweeps" / sweep.name, "--out"
    )
    if args.export_case is not None:
        print(export_case(sweep, args.export_case, out))
        return EXIT_OK
    code, summary = run_sweep(
        sweep, out, workers=args.workers, backend=args.backend, address=args.address,
        resume=args.resume, logs=args.logs, limit=args.limit, model=args.model,
        progress=sys.stderr.isatty(), robot=args.robot,
    )  # fmt: skip
    if args.json:
        json.dump(summary, sys.stdout, allow_nan=False)
        print()
    else:
        print(summary_text(summary))
    return code
