"""Running a sweep's pending cases, journalled, until done or a signal; then its summary."""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from walker.control.records import EndReason
from walker.errors import EXIT_BY_END_REASON, EXIT_FAILED, EXIT_OK, WalkerError
from walker.frontends.signals import interruption
from walker.frontends.sweep.cases import failure_line
from walker.frontends.sweep.file import Case, Sweep
from walker.frontends.sweep.journal import read_journal
from walker.frontends.sweep.summary import summarize
from walker.frontends.sweep.workers import run_process, run_ray


def run_sweep(
    sweep: Sweep,
    out: Path,
    *,
    workers: int | None = None,
    backend: str = "process",
    address: str | None = None,
    resume: bool = False,
    logs: bool = False,
    limit: int | None = None,
    model: str | None = None,
    progress: bool = True,
    robot: str | None = None,
) -> tuple[int, dict[str, Any]]:
    """Run a sweep's pending cases, then write the Parquet table, summary and figure.

    SIGINT or SIGTERM stops the sweep: the queued cases are dropped, the running ones
    end at their next control period (within :data:`STOP_TIMEOUT_S` every worker has
    exited, and a local Ray cluster is shut down), and the journal keeps every finished
    row, so that ``resume=True`` runs the rest.

    Returns:
        ``(exit code, summary)``: 0 when every case passed, 1 otherwise (or when cases
        are left to run), 130 after SIGINT (Ctrl-C), 143 after SIGTERM (the finished
        rows are kept).
    """
    from tqdm import tqdm

    out.mkdir(parents=True, exist_ok=True)
    journal = out / "rows.jsonl"
    meta_path = out / "sweep.json"
    meta = {"sweep": sweep.path, "name": sweep.name, "cases": len(sweep.cases),
            "digest": sweep.digest, "robot": robot}  # fmt: skip
    if resume and meta_path.exists():
        old = json.loads(meta_path.read_text())
        if old.get("robot") != robot:
            raise WalkerError(f"{out}: holds the rows of --robot {old.get('robot')}; "
                              "use another --out or the same --robot")  # fmt: skip
        if old.get("digest") != sweep.digest:
            raise WalkerError(f"{out}: holds the rows of another sweep ({old.get('sweep')}); "
                              "use another --out or drop --resume")  # fmt: skip
    rows = read_journal(journal) if resume else {}
    if not resume:
        journal.unlink(missing_ok=True)
    meta_path.write_text(json.dumps(meta, indent=1) + "\n")
    if logs:
        (out / "logs").mkdir(exist_ok=True)
    todo: list[Case] = []  # built one by one: --limit N builds N cases of a large sweep
    for index in range(len(sweep.cases)):
        if limit is not None and len(todo) >= limit:
            break
        if index not in rows:
            todo.append(sweep.cases[index])
    tasks = [
        {"index": c.index, "seed": c.seed, "params": c.params, "text": c.text,
         "sweep": sweep.path, "model": model, "robot": robot,
         "log": str(out / "logs" / f"case-{c.index:04d}.mcap") if logs else None}
        for c in todo
    ]  # fmt: skip
    workers = workers or os.cpu_count() or 1
    bar = tqdm(total=len(tasks), unit="case", desc=sweep.name, file=sys.stderr,
               disable=not progress, dynamic_ncols=True)  # fmt: skip
    start = time.perf_counter()
    stopped_by: EndReason | None = None
    # From here until the summary is written, SIGINT and SIGTERM only set a flag, which
    # the backends poll: a row is never cut in the middle of its journal line, the
    # workers are stopped rather than orphaned, and the summary files are written whole.
    with interruption() as stopped:
        with open(journal, "a", encoding="utf-8") as jf:

            def done(row: dict[str, Any]) -> None:
                if row.get("end_reason") in EXIT_BY_END_REASON:
                    return  # cut short by a signal: not a result, run again on --resume
                rows[row["case"]] = row
                jf.write(json.dumps(row, allow_nan=False) + "\n")
                jf.flush()
                if not row.get("passed"):
                    bar.write(failure_line(row), file=sys.stderr)
                bar.update(1)

            # The workers' temporary logs: the sweep removes the directory, so that a
            # worker stopped before it removed its own file leaves nothing behind. A Ray
            # cluster that it joins (--address) may be other machines: not there.
            remote = backend == "ray" and address is not None
            tmp_dir = None if remote else tempfile.mkdtemp(prefix="walker-sweep-")
            for task in tasks:
                task["tmp_dir"] = tmp_dir
            try:
                if not tasks:
                    pass
                elif backend == "ray":
                    ray_workers = workers if address is None else None
                    stopped_by = run_ray(tasks, ray_workers, address, done, stopped)
                else:
                    stopped_by = run_process(tasks, min(workers, len(tasks)), model, done,
                                              stopped)  # fmt: skip
            except KeyboardInterrupt:  # no handlers outside the main thread
                stopped_by = EndReason.SIGINT
            finally:
                bar.close()
                if tmp_dir is not None:
                    shutil.rmtree(tmp_dir, ignore_errors=True)
        wall = time.perf_counter() - start
        summary = summarize(list(rows.values()), sweep, out, wall, workers, backend)
        stopped_by = stopped_by or stopped()
    if stopped_by is not None:
        print(f"walker: sweep stopped by {stopped_by.value.upper()}: {len(rows)} of "
              f"{len(sweep.cases)} cases kept in {journal}; --resume runs the rest",
              file=sys.stderr)  # fmt: skip
        return EXIT_BY_END_REASON[stopped_by.value], summary
    # Cases left to run fail the sweep, unless --limit left them on purpose.
    complete = len(rows) == len(sweep.cases) or limit is not None
    return (EXIT_OK if complete and summary["failed"] == 0 else EXIT_FAILED), summary
