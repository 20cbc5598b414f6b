"""``walker sweep``: many runs of one scenario family, in parallel, scored in one table.

A sweep file (TOML, see ``scenarios/sweeps/`` and ``scenarios/README.md``) names a base
scenario (``base = "../push_forward.toml"``, relative to the sweep file, or an inline
``[base]`` table), fixed overrides (``[set]``), grid axes (``[[axis]]``, each a dotted
key and its values) and optionally a ``[random_joystick]`` table. The cases are the
Cartesian product of the axes (the first axis outermost) times the random runs.

Every case is a complete scenario TOML text, built in the parent process; its seed is
``SeedSequence([sweep seed, case index]).generate_state(1)[0]``, so the text, and with
it the result, does not depend on the number of workers or the backend. A worker (a
process of a ``ProcessPoolExecutor``, or a Ray task) parses the text, loads the model
once per process, and calls :func:`~walker.frontends.run.run_scenario`.

Outputs in the out directory: ``rows.jsonl`` (the journal, one row per finished case,
appended as cases finish, so an interrupted sweep keeps its rows and ``--resume``
skips them), ``rows.parquet`` (the same rows, sorted by case, as a typed columnar
table that pandas, polars and pyarrow read directly), ``summary.json`` and
``summary.png``.

SIGINT or SIGTERM to the sweep process stops the sweep and every process it started:
the queued cases are dropped, the running ones end at their next control period (their
rows are not kept), the workers are gone within :data:`STOP_TIMEOUT_S`, a local Ray
cluster is shut down, and the exit code is 130 or 143. A worker whose sweep died
without a word (SIGKILL) stops itself.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import inspect
import itertools
import json
import math
import multiprocessing
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
import tomllib
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np

from walker.control.records import EndReason
from walker.errors import (
    EXIT_BY_END_REASON,
    EXIT_FAILED,
    EXIT_OK,
    EXIT_SIGTERM,
    FieldError,
    ScenarioError,
    WalkerError,
)
from walker.frontends.results import json_number
from walker.frontends.signals import interruption
from walker.scenario_toml import dump_scenario

IMPULSE = "impulse_ns"
DIRECTION = "direction_deg"
_KEY = re.compile(r"^(?P<top>[a-z_]+)(?:\[(?P<index>\d+)\])?(?:\.(?P<leaf>[a-z_]+))?$")
_TABLES = ("walk", "stabilizer", "expect")
_ARRAYS = ("command", "push")
_SCALARS = ("name", "description", "duration_s", "seed")
_SWEEP_KEYS = ("name", "description", "base", "seed", "set", "axis", "random_joystick")
_JOYSTICK_KEYS = (
    "runs", "duration_s", "sx_m", "sy_m", "stheta_deg", "stop_probability", "interval_s",
)  # fmt: skip
METRIC_COLUMNS = (
    "sim_time_s", "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm",
    "ft_zmp_rms_mm", "distance_m", "distance_planned_m", "distance_error_ratio",
    "max_step_offset_m", "ik_error_max_mm", "regeneration_ms_median", "wall_time_s",
    "case_wall_s",
)  # fmt: skip
"""Float columns of a row (NaN where a case gave nothing to measure)."""
TIMING_COLUMNS = ("wall_time_s", "case_wall_s", "regeneration_ms_median", "log")
"""Columns that differ between two runs of the same case (everything else is equal)."""
STOP_TIMEOUT_S = 3.0
"""After SIGINT or SIGTERM, the workers still alive this long after are killed."""
_TERM_INTERVAL_S = 0.1  # SIGTERM to the workers left, this often, until they are gone
_POLL_S = 0.2  # how often the sweep looks for a signal while it waits for cases


# ----------------------------------------------------------------------- sweep file


@dataclass(frozen=True)
class Case:
    """One run of a sweep.

    Attributes:
        index: Position in the sweep, from 0.
        seed: The case's seed (the scenario's ``seed``, and the random joystick's).
        params: The axis values (and ``run`` for random campaigns), by dotted key.
        text: The complete scenario TOML.
    """

    index: int
    seed: int
    params: dict[str, Any]
    text: str


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file: its cases and what the summary needs to know.

    Attributes:
        name: The sweep's name (the file's stem unless ``name`` is given).
        path: The sweep file.
        seed: The sweep seed.
        axes: ``(dotted key, values)`` in file order.
        cases: Every case, by index.
        random: The random joystick, or ``None``.
    """

    name: str
    path: str
    seed: int
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    cases: tuple[Case, ...]
    random: Any = None
    digest: str = field(default="", compare=False)


def case_seed(sweep_seed: int, index: int) -> int:
    """The seed of case ``index``: independent of workers, backend and order."""
    return int(np.random.SeedSequence([sweep_seed, index]).generate_state(1)[0])


def _error(path: str, key: str | None, message: str) -> ScenarioError:
    return ScenarioError(path, key, message)


def _check_key(path: str, where: str, key: object, base: dict[str, Any]) -> str:
    """Raise unless ``key`` is a dotted key that a scenario (or a push) has."""
    from walker import scenario as sc

    if not isinstance(key, str) or (m := _KEY.match(key)) is None:
        raise _error(
            path, where, f"bad key {key!r}; expected e.g. walk.single_support_s or push[0].t_s"
        )
    top, index, leaf = m["top"], m["index"], m["leaf"]
    table_keys = sc.TABLE_KEYS
    allowed: tuple[str, ...] = {
        "walk": table_keys["walk"],
        "stabilizer": table_keys["stabilizer"],
        "expect": table_keys["expect"],
        "command": table_keys["command"],
        "push": (*table_keys["push"], IMPULSE, DIRECTION),
    }.get(top, ())
    if top in _SCALARS and index is None and leaf is None:
        return key
    if top in _TABLES and index is None and leaf in allowed:
        return key
    if top in _ARRAYS and index is not None and leaf in allowed:
        entries = base.get(top, [])
        if int(index) >= len(entries):
            raise _error(path, where, f"{key}: the base has {len(entries)} [[{top}]] entries")
        return key
    keys = ", ".join(allowed) if allowed else "name, duration_s, seed, walk.*, stabilizer.*, "
    keys += "" if allowed else "expect.*, command[i].*, push[i].*"
    raise _error(path, where, f"unknown key {key!r}; allowed: {keys}")


def apply_overrides(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """A copy of a scenario's TOML data with dotted-key overrides applied.

    ``push[i].impulse_ns`` and ``push[i].direction_deg`` are derived: the push's force
    becomes ``impulse / duration_s`` along its direction (degrees from +x in the
    horizontal plane; its vertical part is then zero). An impulse alone keeps the
    base force's direction, a direction alone keeps its magnitude.
    """
    data = json.loads(json.dumps(base))  # a deep copy of plain TOML values
    derived: dict[int, dict[str, float]] = {}
    for key, value in overrides.items():
        m = _KEY.match(key)
        assert m is not None
        top, index, leaf = m["top"], m["index"], m["leaf"]
        if top == "push" and leaf in (IMPULSE, DIRECTION):
            derived.setdefault(int(index), {})[leaf] = value
        elif index is not None:
            data[top][int(index)][leaf] = value
        elif leaf is not None:
            data.setdefault(top, {})[leaf] = value
        else:
            data[top] = value
    for i, d in derived.items():
        push = data["push"][i]
        force = np.array(push.get("force_n", [0.0, 0.0, 0.0]), dtype=float)
        duration = float(push["duration_s"])
        if DIRECTION in d:
            angle = math.radians(float(d[DIRECTION]))
            norm = float(np.linalg.norm(force[:2])) if IMPULSE not in d else 1.0
            force = np.array([math.cos(angle) * norm, math.sin(angle) * norm, 0.0])
        if IMPULSE in d:
            n = float(np.linalg.norm(force))
            if n == 0.0:
                raise FieldError(f"push[{i}].{IMPULSE}", "the base push has no force direction")
            force = force / n * float(d[IMPULSE]) / duration
        push["force_n"] = [round(float(f), 9) + 0.0 for f in force]
    return data


def _axis_values(path: str, i: int, entry: object) -> tuple[str, tuple[Any, ...]]:
    where = f"axis[{i}]"
    if not isinstance(entry, dict):
        raise _error(path, where, "must be a table: [[axis]] with key and values")
    unknown = set(entry) - {"key", "values", "range"}
    if unknown:
        raise _error(
            path, f"{where}.{sorted(unknown)[0]}", "unknown key; allowed: key, values, range"
        )
    key = entry.get("key")
    if not isinstance(key, str) or not key:
        raise _error(path, f"{where}.key", 'must be a dotted scenario key, e.g. "walk.dt_s"')
    if ("values" in entry) == ("range" in entry):
        raise _error(
            path, where, "give exactly one of values = [...] or range = [start, stop, step]"
        )
    if "values" in entry:
        values = entry["values"]
        if not isinstance(values, list) or not values:
            raise _error(path, f"{where}.values", "must be a non-empty array")
        return key, tuple(values)
    r = entry["range"]
    if (
        not isinstance(r, list) or len(r) != 3
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in r)
        or r[2] <= 0 or r[1] < r[0]
    ):  # fmt: skip
        raise _error(path, f"{where}.range", f"must be [start, stop, step], step > 0, got {r!r}")
    n = int(math.floor((r[1] - r[0]) / r[2] + 1e-9)) + 1
    return key, tuple(round(r[0] + k * r[2], 9) for k in range(n))


def _random_joystick(path: str, data: object) -> Any:
    from walker.frontends.random_joystick import RandomJoystick

    if not isinstance(data, dict):
        raise _error(path, "random_joystick", "must be a table")
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        where = f"random_joystick.{key}"
        if key not in _JOYSTICK_KEYS:
            raise _error(path, where, f"unknown key; allowed: {', '.join(_JOYSTICK_KEYS)}")
        if key == "runs":
            if isinstance(value, bool) or not isinstance(value, int):
                raise _error(path, where, f"must be an integer, got {value!r}")
        elif key in ("duration_s", "stop_probability"):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise _error(path, where, f"must be a number, got {value!r}")
            value = float(value)
        else:
            if (
                not isinstance(value, list) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
            ):  # fmt: skip
                raise _error(path, where, f"must be [min, max], got {value!r}")
            value = (float(value[0]), float(value[1]))
        kwargs[key] = value
    try:
        return RandomJoystick(**kwargs)
    except FieldError as err:
        raise _error(path, f"random_joystick.{err.key}", err.message) from None


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read a sweep file and build every case's scenario text.

    Raises:
        ScenarioError: The file, its base, a key or a range is invalid (exit code 2).
    """
    from walker.frontends.random_joystick import command_table, random_commands
    from walker.scenario import COMPONENT_KEYS, check_component, parse_scenario

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _error(path, None, "no such file; expected a sweep .toml file")
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as err:
        raise _error(path, None, f"invalid TOML: {err}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise _error(path, None, f"cannot read: {err}") from None
    for key in data:
        if key not in _SWEEP_KEYS:
            raise _error(path, key, f"unknown key; allowed: {', '.join(_SWEEP_KEYS)}")
    base_value = data.get("base")
    if isinstance(base_value, str):
        base_path = Path(path).parent / base_value
        if not base_path.is_file():
            raise _error(path, "base", f"no scenario file {base_path}")
        base_text = base_path.read_text(encoding="utf-8")
        base_where = str(base_path)
    elif isinstance(base_value, dict):
        base_text = dump_scenario(base_value)
        base_where = f"{path} [base]"
    else:
        raise _error(path, "base", 'missing or not a path or a table; give base = "x.toml"')
    parse_scenario(base_text, base_where)  # the base itself must be valid
    base = tomllib.loads(base_text)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _error(path, "seed", f"must be an integer >= 0, got {seed!r}")
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise _error(path, "set", 'must be a table of dotted keys in quotes: "walk.max_steps" = 4')
    fixed = _flatten(fixed)
    for key in fixed:
        _check_key(path, f"set.{key}", key, base)
    entries = data.get("axis", [])
    if not isinstance(entries, list):
        raise _error(path, "axis", "must be an array of tables, written [[axis]]")
    axes: list[tuple[str, tuple[Any, ...]]] = []
    for i, entry in enumerate(entries):
        key, values = _axis_values(path, i, entry)
        _check_key(path, f"axis[{i}].key", key, base)
        if key in COMPONENT_KEYS:
            for value in values:
                check_component(path, key, value, f"axis[{i}].values")
        if key in fixed or key in (a[0] for a in axes):
            raise _error(path, f"axis[{i}].key", f"{key} is set twice")
        axes.append((key, values))
    joystick = None
    if "random_joystick" in data:
        joystick = _random_joystick(path, data["random_joystick"])
        if any(k.startswith("command") for k in (*fixed, *(a[0] for a in axes))):
            raise _error(path, "random_joystick", "the random joystick replaces command[i]")
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str) or not re.fullmatch(r"[\w.-]+", name):
        raise _error(path, "name", f"must be a file-name-safe string, got {name!r}")
    runs = joystick.runs if joystick is not None else 1
    cases = []
    grid = itertools.product(*(values for _, values in axes))
    for index, (point, run) in enumerate(itertools.product(grid, range(runs))):
        params = dict(zip((k for k, _ in axes), point, strict=True))
        seed_k = case_seed(seed, index)
        overrides = {**fixed, **params, "seed": seed_k, "name": f"{name}-{index:04d}"}
        try:
            scenario_data = apply_overrides(base, overrides)
        except FieldError as err:
            raise _error(path, err.key, err.message) from None
        if joystick is not None:
            params["run"] = run
            scenario_data["duration_s"] = joystick.duration_s
            events = random_commands(joystick, np.random.default_rng(seed_k))
            scenario_data["command"] = [command_table(e) for e in events]
        described = ", ".join(f"{k} = {v!r}" for k, v in params.items())
        header = [f"case {index} of sweep {path} (seed {seed_k})"]
        header += [described] if described else []
        cases.append(Case(index, seed_k, params, dump_scenario(scenario_data, header)))
    if not cases:
        raise _error(path, "axis", "the sweep has no cases")
    digest = hashlib.sha256("\0".join(c.text for c in cases).encode()).hexdigest()
    return Sweep(name, path, seed, tuple(axes), tuple(cases), joystick, digest)


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"walk": {"max_steps": 4}}`` (TOML's reading of ``walk.max_steps = 4``) flat."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            out.update(_flatten(value, full))
        else:
            out[full] = value
    return out


# ------------------------------------------------------------------------- workers

_ROBOTS: dict[tuple[str | None, str | None], Any] = {}


def _robot(model: str | None, name: str | None = None) -> Any:
    """The worker's robot (``name``, default the HRP-2L), compiled once per process."""
    key = (model, name)
    if key not in _ROBOTS:
        from walker.model import RobotModel

        _ROBOTS[key] = RobotModel(model, robot=name)
    return _ROBOTS[key]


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
    _robot(model, robot)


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


def run_case(task: dict[str, Any]) -> dict[str, Any]:
    """Run one case; any exception becomes the row's ``error`` (the sweep goes on)."""
    from walker.frontends.run import run_scenario
    from walker.retarget import scenario_for_robot
    from walker.scenario import parse_scenario

    start = time.perf_counter()
    row: dict[str, Any] = {"case": task["index"], "seed": task["seed"], **task["params"]}
    log = task["log"]
    tmp = None
    try:
        scenario = parse_scenario(task["text"], f"{task['sweep']} case {task['index']}")
        robot = _robot(task["model"], task.get("robot") or scenario.robot)
        scenario = scenario_for_robot(scenario, robot)
        if log is None:
            # In the sweep's own temporary directory, which it removes at the end: a
            # worker killed before it could remove its file leaves nothing behind.
            fd, tmp = tempfile.mkstemp(suffix=".mcap", prefix="case-", dir=task["tmp_dir"])
            os.close(fd)
        result = run_scenario(scenario, robot=robot, log_path=log or tmp).as_dict()
        failed = [e["name"] for e in result["expectations"] if not e["passed"]]
        row |= {k: result[k] for k in ("passed", "fell", "end_reason", "steps", "stabilizer")}
        row |= {k: result.get(k) for k in METRIC_COLUMNS}
        row |= {
            "failed_expectations": ",".join(failed),
            "warnings": json.dumps(result["warnings"], sort_keys=True),
            "log": log,
            "error": None,
        }
    except Exception as exc:
        message = " ".join(str(exc).split()) or type(exc).__name__
        row |= {"passed": False, "fell": None, "end_reason": "error", "log": log,
                "error": f"{type(exc).__name__}: {message}"}  # fmt: skip
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
    row["case_wall_s"] = time.perf_counter() - start
    return {k: json_number(v) for k, v in row.items()}


def _run_process(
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


def _run_ray(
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
        raise WalkerError("--backend ray needs Ray: pip install -e '.[ray]'") from None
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


# ------------------------------------------------------------------------- results


def read_journal(path: Path) -> dict[int, dict[str, Any]]:
    """Rows of a journal by case (a line cut short by a kill is skipped)."""
    rows: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return rows
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and "case" in row:
            rows[int(row["case"])] = row
    return rows


def write_parquet(rows: Sequence[dict[str, Any]], sweep: Sweep, path: Path) -> None:
    """The rows as one typed Parquet table, sorted by case."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, Any] = {}
    ordered = sorted(rows, key=lambda r: r["case"])

    def column(name: str, kind: Any) -> None:
        columns[name] = pa.array([r.get(name) for r in ordered], type=kind)

    column("case", pa.int64())
    column("seed", pa.int64())
    for key in [k for k, _ in sweep.axes] + (["run"] if sweep.random is not None else []):
        values = [r.get(key) for r in ordered]
        try:
            columns[key] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # an axis of mixed types
            columns[key] = pa.array([None if v is None else str(v) for v in values])
    for name, kind in (("passed", pa.bool_()), ("fell", pa.bool_()), ("end_reason", pa.string()),
                       ("stabilizer", pa.bool_()), ("steps", pa.int64())):  # fmt: skip
        column(name, kind)
    for name in METRIC_COLUMNS:
        columns[name] = pa.array(
            [math.nan if r.get(name) is None else float(r[name]) for r in ordered], pa.float64()
        )
    for name in ("failed_expectations", "warnings", "log", "error"):
        column(name, pa.string())
    pq.write_table(pa.table(columns), path)


def _survived(row: dict[str, Any]) -> bool:
    return row.get("end_reason") == "completed" and not row.get("fell") and not row.get("error")


def push_tolerance(rows: Iterable[dict[str, Any]], sweep: Sweep) -> list[dict[str, Any]]:
    """For each impulse axis, per group of the other axes: the largest impulse up to
    which every impulse on the grid was survived (survival is not monotone near the
    limit, so this is the conservative figure)."""
    by_case = {r["case"]: r for r in rows}
    out = []
    for key, _ in sweep.axes:
        if not key.endswith(f".{IMPULSE}"):
            continue
        others = [k for k, _ in sweep.axes if k != key]
        groups: dict[tuple, list[tuple[float, dict | None]]] = {}
        for case in sweep.cases:
            group = tuple(case.params[k] for k in others)
            groups.setdefault(group, []).append((case.params[key], by_case.get(case.index)))
        for group, entries in groups.items():
            entries.sort(key=lambda e: e[0])
            up_to = None
            first_fall = None
            for impulse, row in entries:
                if row is None or not _survived(row):
                    first_fall = impulse if row is not None else None
                    break
                up_to = impulse
            out.append({
                "axis": key,
                **dict(zip(others, group, strict=True)),
                "survived_up_to_ns": up_to,
                "first_failure_ns": first_fall,
                "complete": all(row is not None for _, row in entries),
            })  # fmt: skip
    return out


_WORST_KEYS = (
    "case",
    "seed",
    "fell",
    "end_reason",
    "zmp_error_rms_mm",
    "zmp_error_max_mm",
    "error",
)


def random_summary(rows: Sequence[dict[str, Any]], worst: int = 5) -> dict[str, Any]:
    """Falls per run-hour of simulated time, and the worst cases with their seeds."""
    ran = [r for r in rows if not r.get("error")]
    hours = sum(r.get("sim_time_s") or 0.0 for r in ran) / 3600.0
    falls = sum(1 for r in ran if r.get("fell"))

    def badness(r: dict[str, Any]) -> tuple:
        rms = r.get("zmp_error_rms_mm")
        return (bool(r.get("error")), bool(r.get("fell")), -math.inf if rms is None else rms)

    ranked = sorted(rows, key=badness, reverse=True)[:worst]
    return {
        "runs": len(rows),
        "run_hours": hours,
        "falls": falls,
        "falls_per_run_hour": falls / hours if hours > 0 else None,
        "worst": [{k: r.get(k) for k in _WORST_KEYS} for r in ranked],
    }


def plot_summary(rows: Sequence[dict[str, Any]], sweep: Sweep, path: Path) -> Path:
    """Push-tolerance heat map (for an impulse axis) and a histogram of the RMS ZMP error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_case = {r["case"]: r for r in rows}
    impulse_axes = [k for k, _ in sweep.axes if k.endswith(f".{IMPULSE}")]
    panels = 2 if impulse_axes else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.5), squeeze=False)
    if impulse_axes:
        key = impulse_axes[0]
        impulses = sorted(set(dict(sweep.axes)[key]))
        others = [k for k, _ in sweep.axes if k != key]
        labels: list[str] = []
        cells: dict[str, dict[float, float]] = {}
        for case in sweep.cases:
            label = ", ".join(f"{k.split('.')[-1]}={case.params[k]}" for k in others) or "all"
            if label not in cells:
                labels.append(label)
                cells[label] = {}
            row = by_case.get(case.index)
            value = math.nan if row is None or row.get("error") else float(_survived(row))
            cells[label][case.params[key]] = value
        grid = np.array([[cells[lab].get(i, math.nan) for i in impulses] for lab in labels])
        ax = axes[0, 0]
        ax.imshow(grid, cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto", interpolation="nearest")
        ax.set_xticks(range(len(impulses)), [f"{i:g}" for i in impulses], rotation=90, fontsize=7)
        ax.set_yticks(range(len(labels)), labels, fontsize=7)
        ax.set_xlabel(f"{key} (N s)")
        ax.set_title("survived (green) / fell (red) / error or not run (white)")
    ax = axes[0, -1]
    rms = [r["zmp_error_rms_mm"] for r in rows if r.get("zmp_error_rms_mm") is not None]
    ax.hist(rms, bins=max(5, min(40, len(rms) // 2 or 1)), color="tab:blue")
    ax.set_xlabel("ZMP error RMS (mm)")
    ax.set_ylabel("cases")
    ax.set_title(f"{sweep.name}: {len(rows)} of {len(sweep.cases)} cases")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _failure_line(row: dict[str, Any]) -> str:
    params = ", ".join(f"{k}={row[k]}" for k in row if k not in _ROW_FIXED)
    head = f"case {row['case']} (seed {row['seed']}{', ' + params if params else ''})"
    if row.get("error"):
        return f"{head}: error: {row['error']}"
    what = row.get("failed_expectations") or ""
    t = row.get("sim_time_s")
    at = f" at {t:.2f} s" if t is not None else ""
    return f"{head}: {row.get('end_reason')}{at}" + (f", failed {what}" if what else "")


_ROW_FIXED = frozenset(
    ("case", "seed", "passed", "fell", "end_reason", "steps", "stabilizer",
     "failed_expectations", "warnings", "log", "error", *METRIC_COLUMNS)
)  # fmt: skip


# ----------------------------------------------------------------------------- main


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
    todo = [c for c in sweep.cases if c.index not in rows]
    if limit is not None:
        todo = todo[:limit]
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
                    bar.write(_failure_line(row), file=sys.stderr)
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
                    stopped_by = _run_ray(tasks, ray_workers, address, done, stopped)
                else:
                    stopped_by = _run_process(tasks, min(workers, len(tasks)), model, done,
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
    complete = len(rows) == len(sweep.cases)
    return (EXIT_OK if complete and summary["failed"] == 0 else EXIT_FAILED), summary


def summarize(
    rows: list[dict[str, Any]], sweep: Sweep, out: Path, wall: float, workers: int, backend: str
) -> dict[str, Any]:
    """Write ``rows.parquet``, ``summary.json`` and ``summary.png``; return the summary."""
    rows = sorted(rows, key=lambda r: r["case"])
    write_parquet(rows, sweep, out / "rows.parquet")
    summary: dict[str, Any] = {
        "sweep": sweep.name,
        "file": sweep.path,
        "seed": sweep.seed,
        "cases": len(sweep.cases),
        "finished": len(rows),
        "passed": sum(1 for r in rows if r.get("passed")),
        "failed": sum(1 for r in rows if not r.get("passed")),
        "errors": sum(1 for r in rows if r.get("error")),
        "falls": sum(1 for r in rows if r.get("fell")),
        "wall_s": wall,
        "workers": workers,
        "backend": backend,
        "rows": str(out / "rows.parquet"),
    }
    tolerance = push_tolerance(rows, sweep)
    if tolerance:
        summary["push_tolerance"] = tolerance
    if sweep.random is not None:
        summary["random_joystick"] = random_summary(rows)
    if rows:
        summary["figure"] = str(plot_summary(rows, sweep, out / "summary.png"))
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    return summary


def export_case(sweep: Sweep, index: int, out: Path) -> Path:
    """Write case ``index`` as a standalone scenario file ``out/case-NNNN.toml``."""
    if not 0 <= index < len(sweep.cases):
        raise WalkerError(f"--export-case {index}: the sweep has cases 0..{len(sweep.cases) - 1}")
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"case-{index:04d}.toml"
    path.write_text(sweep.cases[index].text, encoding="utf-8")
    return path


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
            raise WalkerError("--backend ray needs Ray: pip install -e '.[ray]'") from None
    sweep = load_sweep(args.sweep)
    out = Path(args.out) if args.out else Path("logs") / "sweeps" / sweep.name
    if out.exists() and not out.is_dir():
        raise WalkerError(f"{out}: is not a directory")
    if args.export_case is not None:
        print(export_case(sweep, args.export_case, out))
        return EXIT_OK
    code, summary = run_sweep(
        sweep, out, workers=args.workers, backend=args.backend, address=args.address,
        resume=args.resume, logs=args.logs, limit=args.limit, model=args.model,
        progress=True, robot=args.robot,
    )  # fmt: skip
    if args.json:
        json.dump(summary, sys.stdout, allow_nan=False)
        print()
    else:
        print(_summary_text(summary))
    return code


def _summary_text(s: dict[str, Any]) -> str:
    lines = [
        f"{s['sweep']}: {s['finished']} of {s['cases']} cases, {s['passed']} passed, "
        f"{s['failed']} failed ({s['falls']} falls, {s['errors']} errors) in "
        f"{s['wall_s']:.1f} s on {s['workers']} {s['backend']} workers",
    ]
    for t in s.get("push_tolerance", ()):
        skip = ("axis", "survived_up_to_ns", "first_failure_ns", "complete")
        group = ", ".join(f"{k}={v}" for k, v in t.items() if k not in skip)
        up_to = t["survived_up_to_ns"]
        survived = "no push" if up_to is None else f"every push up to {up_to:g} N s"
        lines.append(
            f"  {group or 'all'}: survived {survived}{'' if t['complete'] else ' (incomplete)'}"
        )
    r = s.get("random_joystick")
    if r:
        per_hour = r["falls_per_run_hour"]
        worst = ", ".join(f"case {w['case']} seed {w['seed']}" for w in r["worst"])
        rate = "n/a" if per_hour is None else f"{per_hour:.2f}"
        lines.append(f"  {r['falls']} falls in {r['run_hours']:.2f} run-hours ({rate} per "
                     f"run-hour); worst: {worst}")  # fmt: skip
    lines.append(f"rows: {s['rows']}")
    if "figure" in s:
        lines.append(f"figure: {s['figure']}")
    return "\n".join(lines)
