"""The sweep file: its TOML read and checked, and every case's scenario text built
(:class:`Sweep`, :class:`Case`, the per-case seed, the digest)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import tomllib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, overload

import numpy as np

from walker.data import resolve, shipped_names
from walker.errors import FieldError, ScenarioError, WalkerError
from walker.frontends.sweep.keys import apply_overrides, check_key, flatten_table, sweep_error
from walker.scenario_toml import dump_scenario
from walker.tomlfile import MAX_BYTES, load_toml

MAX_CASES = 100_000
"""The most cases a sweep holds (the 1000-run campaign is a thousand; the tasks of a
run are built before the workers start, a few kB each)."""
_SWEEP_KEYS = ("name", "description", "base", "seed", "set", "axis", "random_joystick")
_JOYSTICK_KEYS = (
    "runs", "duration_s", "sx_m", "sy_m", "stheta_deg", "stop_probability", "interval_s",
)  # fmt: skip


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
    cases: Sequence[Case]
    random: Any = None
    digest: str = field(default="", compare=False)

    def points(self) -> Iterator[tuple[int, dict[str, Any]]]:
        """``(index, params)`` of every case, without building the cases' scenarios."""
        cases = self.cases
        if isinstance(cases, Cases):
            return ((k, cases.params(k)) for k in range(len(cases)))
        return ((c.index, c.params) for c in cases)


def case_seed(sweep_seed: int, index: int) -> int:
    """The seed of case ``index``: independent of workers, backend and order."""
    return int(np.random.SeedSequence([sweep_seed, index]).generate_state(1)[0])


def _axis_values(path: str, i: int, entry: object) -> tuple[str, tuple[Any, ...]]:
    where = f"axis[{i}]"
    if not isinstance(entry, dict):
        raise sweep_error(path, where, "must be a table: [[axis]] with key and values")
    unknown = set(entry) - {"key", "values", "range"}
    if unknown:
        raise sweep_error(
            path, f"{where}.{sorted(unknown)[0]}", "unknown key; allowed: key, values, range"
        )
    key = entry.get("key")
    if not isinstance(key, str) or not key:
        raise sweep_error(path, f"{where}.key", 'must be a dotted scenario key, e.g. "walk.dt_s"')
    if ("values" in entry) == ("range" in entry):
        raise sweep_error(
            path, where, "give exactly one of values = [...] or range = [start, stop, step]"
        )
    if "values" in entry:
        values = entry["values"]
        if not isinstance(values, list) or not values:
            raise sweep_error(path, f"{where}.values", "must be a non-empty array")
        return key, tuple(values)
    r = entry["range"]
    if (
        not isinstance(r, list) or len(r) != 3
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in r)
        or r[2] <= 0 or r[1] < r[0]
    ):  # fmt: skip
        raise sweep_error(
            path, f"{where}.range", f"must be [start, stop, step], step > 0, got {r!r}"
        )
    n = int(math.floor((r[1] - r[0]) / r[2] + 1e-9)) + 1
    return key, tuple(round(r[0] + k * r[2], 9) for k in range(n))


def _random_joystick(path: str, data: object) -> Any:
    from walker.frontends.random_joystick import RandomJoystick

    if not isinstance(data, dict):
        raise sweep_error(path, "random_joystick", "must be a table")
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        where = f"random_joystick.{key}"
        if key not in _JOYSTICK_KEYS:
            raise sweep_error(path, where, f"unknown key; allowed: {', '.join(_JOYSTICK_KEYS)}")
        if key == "runs":
            if isinstance(value, bool) or not isinstance(value, int):
                raise sweep_error(path, where, f"must be an integer, got {value!r}")
        elif key in ("duration_s", "stop_probability"):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise sweep_error(path, where, f"must be a number, got {value!r}")
            value = float(value)
        else:
            if (
                not isinstance(value, list) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
            ):  # fmt: skip
                raise sweep_error(path, where, f"must be [min, max], got {value!r}")
            value = (float(value[0]), float(value[1]))
        kwargs[key] = value
    try:
        return RandomJoystick(**kwargs)
    except FieldError as err:
        raise sweep_error(path, f"random_joystick.{err.key}", err.message) from None


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read a sweep file and build every case's scenario text.

    Raises:
        ScenarioError: The file, its base, a key or a range is invalid (exit code 2).
    """
    from walker.scenario import COMPONENT_KEYS, check_component, parse_scenario

    path = resolve(path)
    if not os.path.isfile(path):
        shipped = ", ".join(shipped_names("sweeps"))
        raise sweep_error(
            path, None, f"no such file, nor a shipped sweep of that name (shipped: {shipped})"
        )
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(MAX_BYTES + 1)
    except (OSError, UnicodeDecodeError) as err:
        raise sweep_error(path, None, f"cannot read: {err}") from None
    data = load_toml(text, path, sweep_error)
    for key in data:
        if key not in _SWEEP_KEYS:
            raise sweep_error(path, key, f"unknown key; allowed: {', '.join(_SWEEP_KEYS)}")
    base_value = data.get("base")
    if isinstance(base_value, str):
        base_path = Path(path).parent / base_value
        if not base_path.is_file():
            raise sweep_error(path, "base", f"no scenario file {base_path}")
        base_text = base_path.read_text(encoding="utf-8")
        base_where = str(base_path)
    elif isinstance(base_value, dict):
        base_text = dump_scenario(base_value)
        base_where = f"{path} [base]"
    else:
        raise sweep_error(path, "base", 'missing or not a path or a table; give base = "x.toml"')
    parse_scenario(base_text, base_where)  # the base itself must be valid
    base = tomllib.loads(base_text)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise sweep_error(path, "seed", f"must be an integer >= 0, got {seed!r}")
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise sweep_error(
            path, "set", 'must be a table of dotted keys in quotes: "walk.max_steps" = 4'
        )
    fixed = flatten_table(fixed)
    for key in fixed:
        check_key(path, f"set.{key}", key, base)
    entries = data.get("axis", [])
    if not isinstance(entries, list):
        raise sweep_error(path, "axis", "must be an array of tables, written [[axis]]")
    axes: list[tuple[str, tuple[Any, ...]]] = []
    for i, entry in enumerate(entries):
        key, values = _axis_values(path, i, entry)
        check_key(path, f"axis[{i}].key", key, base)
        if key in COMPONENT_KEYS:
            for value in values:
                check_component(path, key, value, f"axis[{i}].values")
        if key in fixed or key in (a[0] for a in axes):
            raise sweep_error(path, f"axis[{i}].key", f"{key} is set twice")
        axes.append((key, values))
    joystick = None
    if "random_joystick" in data:
        joystick = _random_joystick(path, data["random_joystick"])
        if any(k.startswith("command") for k in (*fixed, *(a[0] for a in axes))):
            raise sweep_error(path, "random_joystick", "the random joystick replaces command[i]")
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str) or not re.fullmatch(r"[\w.-]{1,100}", name):
        raise sweep_error(path, "name", f"must be a file-name-safe string, got {name!r}")
    runs = joystick.runs if joystick is not None else 1
    count = math.prod(len(values) for _, values in axes) * runs
    if count > MAX_CASES:
        raise sweep_error(
            path, "axis" if axes else "random_joystick.runs",
            f"{count} cases; a sweep holds at most {MAX_CASES}",
        )  # fmt: skip
    _check_values(path, base, fixed, axes, parse_scenario)
    digest = hashlib.sha256(
        json.dumps(
            [base_text, fixed, axes, dataclasses.asdict(joystick) if joystick else None, seed,
             name], sort_keys=True, default=repr,
        ).encode()
    ).hexdigest()  # fmt: skip
    cases = Cases(path, name, seed, base, fixed, tuple(axes), joystick, count)
    cases[0]  # noqa: B018  (the first case is built now: its errors are the file's)
    return Sweep(name, path, seed, tuple(axes), cases, joystick, digest)


def _check_values(
    path: str,
    base: dict[str, Any],
    fixed: dict[str, Any],
    axes: list[tuple[str, tuple[Any, ...]]],
    parse: Any,
) -> None:
    """Parse the base with the ``set`` table, then with each axis value alone on top: a
    value of the wrong type or range is refused before any case runs."""

    def parsed(overrides: dict[str, Any], where: str, what: str) -> None:
        try:
            data = apply_overrides(base, overrides)
            parse(dump_scenario(data), path)
        except FieldError as err:
            raise sweep_error(path, where, f"{what}: {err.message}") from None
        except ScenarioError as err:
            raise sweep_error(path, where, f"{what} gives {err.key}: {err.message}") from None
        except (ValueError, TypeError, KeyError, IndexError) as err:
            raise sweep_error(path, where, f"{what}: cannot be applied ({err})") from None

    parsed(fixed, "set", "the set table")
    for i, (key, values) in enumerate(axes):
        for j, value in enumerate(values):
            parsed({**fixed, key: value}, f"axis[{i}].values[{j}]", f"{key} = {value!r}")


@dataclass(frozen=True)
class Cases(Sequence[Case]):
    """A sweep's cases, built when asked for: ``len`` is free, and ``cases[k]`` builds
    case ``k`` alone (so ``--limit 1`` of a large sweep costs one case). The order is
    the grid's, the last axis fastest, with a random joystick's runs fastest of all."""

    path: str
    name: str
    seed: int
    base: dict[str, Any]
    fixed: dict[str, Any]
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    joystick: Any
    size: int

    def __len__(self) -> int:
        return self.size

    @overload
    def __getitem__(self, index: int) -> Case: ...

    @overload
    def __getitem__(self, index: slice) -> Sequence[Case]: ...

    def __getitem__(self, index: int | slice) -> Case | Sequence[Case]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(self.size))]
        if index < 0:
            index += self.size
        if not 0 <= index < self.size:
            raise IndexError(f"case {index} of {self.size}")
        return self._build(index)

    def params(self, index: int) -> dict[str, Any]:
        """Case ``index``'s axis values (and ``run``), without building its scenario."""
        runs = self.joystick.runs if self.joystick is not None else 1
        point, run = divmod(index, runs)
        values: list[Any] = []
        for _, axis in reversed(self.axes):
            point, k = divmod(point, len(axis))
            values.append(axis[k])
        params = dict(zip((k for k, _ in self.axes), reversed(values), strict=True))
        if self.joystick is not None:
            params["run"] = run
        return params

    def _build(self, index: int) -> Case:
        from walker.frontends.random_joystick import command_table, random_commands

        params = self.params(index)
        axis_values = {k: v for k, v in params.items() if k != "run"}
        seed_k = case_seed(self.seed, index)
        overrides = {**self.fixed, **axis_values, "seed": seed_k,
                     "name": f"{self.name}-{index:04d}"}  # fmt: skip
        try:
            scenario_data = apply_overrides(self.base, overrides)
        except FieldError as err:
            raise sweep_error(self.path, err.key, err.message) from None
        if self.joystick is not None:
            scenario_data["duration_s"] = self.joystick.duration_s
            events = random_commands(self.joystick, np.random.default_rng(seed_k))
            scenario_data["command"] = [command_table(e) for e in events]
        described = ", ".join(f"{k} = {v!r}" for k, v in params.items())
        header = [f"case {index} of sweep {self.path} (seed {seed_k})"]
        header += [described] if described else []
        return Case(index, seed_k, params, dump_scenario(scenario_data, header))


def export_case(sweep: Sweep, index: int, out: Path) -> Path:
    """Write case ``index`` as a standalone scenario file ``out/case-NNNN.toml``."""
    if not 0 <= index < len(sweep.cases):
        raise WalkerError(f"--export-case {index}: the sweep has cases 0..{len(sweep.cases) - 1}")
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"case-{index:04d}.toml"
    path.write_text(sweep.cases[index].text, encoding="utf-8")
    return path
