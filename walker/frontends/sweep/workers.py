"""Running the cases in parallel: a process pool or Ray tasks, and how their workers take
signals and stop (with the sweep, or on their own once it is gone)."""

from __future__ import annotations

import contextlib
import inspect
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing.connection import Connection
from types import FrameType
from typing import Any

from walker.control.records import EndReason
from walker.errors import EXIT_SIGTERM, WalkerError
from walker.frontends.signals import interruption
from walker.frontends.sweep.cases import run_case, worker_robot

STOP_TIMEOUT_S = 3.0
"""After SIGINT or SIGTERM, the workers still alive this long after are killed."""
_TERM_INTERVAL_S = 0.1  # SIGTERM to the workers left, this often, until they are gone
_POLL_S = 0.2  # how often the sweep looks for a signal while it waits for cases


def _init_worker(model: str | None, sweep_alive: Connection, robot: str | None = None) -> None:
    """Pool initializer: how a worker takes signals, and its model.

    An idle worker ignores SIGINT (Ctrl-C reaches the whole process group; the sweep
    handles it) and exits on SIGTERM (:func:`_exit_on_sigterm`). While a case runs, the
    run's own handlers take both, and the case ends at its next control period.

    Args:
        model: The MJCF scene to compile once for the process.
        robot: The robot of ``--robot`` (its model is built once too).
        sweep_alive: The read end of a pipe whose only write end the sweep process
            holds: it reads end-of-file once the sweep is gone, however it went (even
            SIGKILL), and the worker then stops itself (:func:`_watch_sweep`).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    threading.Thread(target=_watch_sweep, args=(sweep_alive,), daemon=True).start()
    worker_robot(model, robot)


def _exit_on_sigterm(signum: int, frame: FrameType | None) -> None:
    """SIGTERM outside a run: leave through ``SystemExit``, so that ``finally`` blocks
    run (a case's temporary log is removed), rather than die on the spot."""
    raise SystemExit(EXIT_SIGTERM)


def _watch_sweep(sweep_alive: Connection) -> None:
    """Stop this worker once the sweep process is gone (a backstop: the sweep stops its
    workers itself when it can, :func:`_stop_workers`).

    A worker's parent is the forkserver, not the sweep, and the forkserver lives as long
    as a worker does; the pool's queues never read end-of-file either, since every
    worker holds their write ends. Without this an orphaned worker waits forever.
    """
    with contextlib.suppress(EOFError, OSError):
        sweep_alive.recv_bytes()  # nothing is ever sent: this returns at end-of-file
    deadline = time.monotonic() + STOP_TIMEOUT_S
    while time.monotonic() < deadline:
        # SIGTERM ends a running case at its next control period (its log closed) and
        # makes an idle worker exit; repeated, in case it had taken the next case.
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(_TERM_INTERVAL_S)
    os._exit(EXIT_SIGTERM)


def run_process(
    tasks: list[dict[str, Any]],
    workers: int,
    model: str | None,
    done: Callable[[dict], None],
    stopped: Callable[[], EndReason | None],
) -> EndReason | None:
    """Run the tasks on a process pool until they are done or ``stopped()`` says a
    signal came.

    Whenever it returns early (a signal, or an exception raised by ``done``), the
    queued cases are dropped and the workers are stopped before it returns.

    Returns:
        The signal that stopped it, or ``None`` when every task ran.
    """
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    sweep_alive, alive_writer = ctx.Pipe(duplex=False)
    robot = tasks[0].get("robot") if tasks else None
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(model, sweep_alive, robot))  # fmt: skip
    pending: set[Future] = set()
    try:
        pending = {pool.submit(run_case, t) for t in tasks}
        while pending and not stopped():
            # A timeout, so that a signal's flag is seen within _POLL_S.
            finished, pending = wait(pending, timeout=_POLL_S, return_when=FIRST_COMPLETED)
            for future in finished:
                done(future.result())
    finally:
        if pending:
            for future in pending:
                future.cancel()
            # shutdown(cancel_futures=True) alone drops only the cases not yet handed to
            # a worker: the running ones (and the one queued next) would run to the end.
            _stop_workers(list(pool._processes.values()))
        pool.shutdown(wait=True, cancel_futures=True)
        alive_writer.close()
        sweep_alive.close()
    return stopped()


def _stop_workers(processes: Sequence[multiprocessing.process.BaseProcess]) -> None:
    """End the pool's workers within :data:`STOP_TIMEOUT_S`.

    SIGTERM, every :data:`_TERM_INTERVAL_S`: a running case ends at its next control
    period with its log closed (its row, cut short, is not kept), an idle worker exits.
    A worker that finished its case in between may have taken the next queued one, hence
    the repeats. SIGKILL whatever is left at the deadline.
    """
    deadline = time.monotonic() + STOP_TIMEOUT_S
    while (alive := [p for p in processes if p.is_alive()]) and time.monotonic() < deadline:
        for process in alive:
            process.terminate()
        for process in alive:
            process.join(timeout=_TERM_INTERVAL_S / len(alive))
    for process in processes:
        if process.is_alive():
            process.kill()
        process.join()


def run_ray(
    tasks: list[dict[str, Any]],
    workers: int | None,
    address: str | None,
    done: Callable[[dict], None],
    stopped: Callable[[], EndReason | None],
) -> EndReason | None:
    """Run the tasks as Ray tasks until they are done or ``stopped()`` says a signal came.

    Whenever it returns early, the tasks left are cancelled (``force=True`` kills the
    workers running them) and Ray is shut down; a local cluster that ``ray.init``
    started here (no ``address``) goes with it, and its processes have exited when this
    returns.

    Returns:
        The signal that stopped it, or ``None`` when every task ran.
    """
    try:
        import ray
    except ImportError:
        raise WalkerError("--backend ray needs the ray extra: pip install 'walker[ray]'") from None
    try:
        # ray.init replaces the sweep's SIGTERM handler with its own, which raises
        # SystemExit (once a local node runs, after killing its processes).
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)  # fmt: skip
        else:
            ray.init(address=address, log_to_driver=False)
    except SystemExit:
        _shutdown_ray(ray)
        return EndReason.SIGTERM
    with interruption() as stopped_here:  # the sweep's handlers again, in place of Ray's

        def stop() -> EndReason | None:
            return stopped() or stopped_here()

        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(run_case)
            refs = [] if stop() else [remote.remote(t) for t in tasks]
            try:
                while refs and not stop():
                    finished, refs = ray.wait(refs, num_returns=1, timeout=_POLL_S)
                    for ref in finished:
                        done(ray.get(ref))
            finally:
                for ref in refs:
                    ray.cancel(ref, force=True)
        finally:
            _shutdown_ray(ray)
        return stop()


def _shutdown_ray(ray: Any) -> None:
    """``ray.shutdown()``, and wait for the processes of a local cluster to exit."""
    if "wait_for_processes" in inspect.signature(ray.shutdown).parameters:
        ray.shutdown(wait_for_processes=True)
    else:  # an older Ray: the processes are signalled, not waited for
        ray.shutdown()
