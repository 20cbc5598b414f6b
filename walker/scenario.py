"""Scenario files: a walk, a joystick timeline, pushes and the limits a run must meet.

A scenario is a TOML file (see ``scenarios/``). :func:`load_scenario` reads one into
a :class:`Scenario`, a tree of frozen dataclasses holding SI values (angles in
radians; the file gives them in degrees). Every problem with the file raises
:class:`~walker.errors.ScenarioError` naming the file, the dotted key at fault
(``walk.double_support_s``, ``command[2].sx_m``, ``push[0].body``) and what is
allowed, so the command line can print it in one line.

The dataclasses check their own values on construction and raise
:class:`~walker.errors.ConfigError`; the parser adds the type checks that only make
sense for TOML (an ``int`` is a number, a ``bool`` is not) and the file's key names.

Components (:mod:`walker.components`) are chosen by name: ``[walk] generator`` and
``[stabilizer] kind`` (and ``push_recovery``). walker's own stabilizer (``kind =
"walker"``, the default) keeps its gains in ``[stabilizer]`` itself; another kind's
parameters go in the table named after it, ``[stabilizer.<kind>]`` (a generator's in
``[walk.<generator>]``), read into the component's ``Params`` and validated by it. The
switches of the loop stay in ``[stabilizer]`` whatever the kind: ``enabled = false`` is
the open loop, ``step_adjustment = false`` no push recovery, and ``ankle_reach_m``
bounds the swing-sole correction and walker's push recovery.

Example::

    scenario = load_scenario("scenarios/forward.toml")
    params = command_at(scenario, t_s=2.0)  # the joystick at t = 2 s, or None
"""

from __future__ import annotations

import bisect
import dataclasses
import difflib
import math
import os
import re
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from walker.components.registry import GENERATORS, STABILIZERS, Registry
from walker.components.settings import StabilizerGains
from walker.control.episode import Push
from walker.data import resolve, shipped_names
from walker.errors import (
    FieldError,
    ScenarioError,
    UnknownComponentError,
    WalkerError,
    WalkParameterError,
)
from walker.planning.config import WalkConfig
from walker.planning.footsteps import StepLimits, WalkParameters, check_finite, check_reach
from walker.robots import DEFAULT_ROBOT, find_description, robot_names
from walker.robots.description import RobotDescription
from walker.terrain import FEATURES, Feature, Stairs, Terrain
from walker.terrain.features import SLOPE_ANGLE_MAX_DEG
from walker.tomlfile import MAX_BYTES, load_toml
from walker.validation import check_range, require

_REACH_KEYS = ("sx_min_m", "sx_max_m", "sy_min_m", "sy_max_m", "stheta_max_rad")

METRICS: tuple[str, ...] = (
    "zmp_error_rms_mm",
    "zmp_error_max_mm",
    "zmp_margin_min_mm",
    "ft_zmp_rms_mm",
    "distance_m",
    "distance_error_ratio",
    "sim_time_s",
    "foot_contacts",
    "touchdowns_early",
    "touchdowns_late",
)
"""Run metrics an ``[expect]`` table may bound, as ``<metric>_max`` or ``<metric>_min``."""

NO_FALL = "no_fall"
"""The boolean expectation; it reads ``metrics["fell"]``."""

Bound = Literal["max", "min", "equal"]


NAME_MAX = 100
"""The longest scenario name (it names the default log, ``logs/<name>.mcap``)."""
NAME_PATTERN = re.compile(rf"[^.\x00-\x1f\x7f/\\][^\x00-\x1f\x7f/\\]{{0,{NAME_MAX - 1}}}")


@dataclass(frozen=True)
class CommandEvent:
    """The joystick changes to ``params`` at time ``t_s`` (one ``[[command]]`` entry).

    Attributes:
        t_s: When the command takes effect, from the start of the run.
        params: The walk parameters; ``params.stop`` closes the feet and stands.
    """

    t_s: float
    params: WalkParameters

    def __post_init__(self) -> None:
        check_range("t_s", self.t_s, 0.0, unit="s")
        try:
            check_finite(self.params)
        except WalkParameterError as err:
            raise FieldError("params", str(err)) from err

    def check_reach(self, description: RobotDescription) -> None:
        """Raise :class:`FieldError` if the command is beyond a robot's reach.

        The reach is the description's ``walk.reach`` (walker's defaults, the HRP-2L's,
        where it is silent).
        """
        d = StepLimits()
        reach = {**{k: getattr(d, k) for k in _REACH_KEYS}, **description.reach}
        try:
            check_reach(
                self.params,
                (reach["sx_min_m"], reach["sx_max_m"]),
                (reach["sy_min_m"], reach["sy_max_m"]),
                reach["stheta_max_rad"],
                description.name,
            )
        except WalkParameterError as err:
            message = str(err)
            field = message.split(" ", 1)[0]
            key = {"sx": "sx_m", "sy": "sy_m", "stheta": "stheta_deg"}.get(field, "params")
            raise FieldError(key, message) from err


@dataclass(frozen=True)
class Expectation:
    """One pass/fail limit of the ``[expect]`` table.

    Attributes:
        metric: A name from :data:`METRICS`, or :data:`NO_FALL`.
        bound: ``"max"`` (value <= limit), ``"min"`` (value >= limit), or ``"equal"``
            for :data:`NO_FALL`.
        limit: The limit; a bool for :data:`NO_FALL` (``True``: the robot must not fall,
            ``False``: it must fall), a finite number otherwise.
    """

    metric: str
    bound: Bound
    limit: float | bool

    def __post_init__(self) -> None:
        if self.metric == NO_FALL:
            require(
                self.bound == "equal" and isinstance(self.limit, bool),
                NO_FALL,
                "must be a boolean with bound 'equal'",
            )
            return
        require(self.metric in METRICS, self.metric, f"unknown metric; allowed {METRICS}")
        require(self.bound in ("max", "min"), self.key, "bound must be 'max' or 'min'")
        require(
            not isinstance(self.limit, bool) and math.isfinite(self.limit),
            self.key,
            f"got {self.limit!r}; must be a finite number",
        )

    @property
    def key(self) -> str:
        """The key in the ``[expect]`` table: ``no_fall`` or ``<metric>_<bound>``."""
        return NO_FALL if self.metric == NO_FALL else f"{self.metric}_{self.bound}"

    def check(self, metrics: Mapping[str, float | bool]) -> tuple[float | bool, bool]:
        """Compare a run's metrics against this limit.

        Args:
            metrics: The run's metrics by name; :data:`NO_FALL` reads ``metrics["fell"]``.

        Returns:
            ``(value, passed)``. A missing or NaN value fails (the value is then NaN).
        """
        if self.metric == NO_FALL:
            fell = metrics.get("fell")
            if not isinstance(fell, bool):
                return math.nan, False
            return (not fell), (not fell) == self.limit
        value = metrics.get(self.metric, math.nan)
        value = math.nan if isinstance(value, bool) else float(value)
        if math.isnan(value):
            return value, False
        passed = value <= self.limit if self.bound == "max" else value >= self.limit
        return value, passed


@dataclass(frozen=True)
class Scenario:
    """A runnable scenario.

    Attributes:
        name: Short name, usually the file's stem.
        description: One or two sentences: what the scenario shows.
        duration_s: Simulated time of the run.
        seed: Seed of the run's ``np.random.Generator``.
        walk: Walk timing and geometry.
        commands: The joystick timeline, sorted by strictly increasing ``t_s``.
        pushes: External pushes.
        stabilizer: The stabilizer and push recovery (``kind``, ``push_recovery``),
            walker's gains, and the chosen kind's own parameters (``kind_params``).
        expect: Pass/fail limits.
        text: The raw TOML the scenario was parsed from (logged with the run).
        path: Where it came from, for messages.
        robot: The robot the scenario is written for (its commands, CoM height and
            pushes are in that robot's terms; :mod:`walker.retarget` maps them onto
            another robot).
        terrain: The ground (``[terrain]``); flat when absent.
    """

    name: str
    description: str
    duration_s: float
    seed: int = 0
    walk: WalkConfig = WalkConfig()
    commands: tuple[CommandEvent, ...] = ()
    pushes: tuple[Push, ...] = ()
    stabilizer: StabilizerGains = StabilizerGains()
    expect: tuple[Expectation, ...] = ()
    text: str = ""
    path: str = "<string>"
    robot: str = DEFAULT_ROBOT
    terrain: Terrain = Terrain()

    def __post_init__(self) -> None:
        require(bool(self.name.strip()), "name", "must be a non-empty string")
        require(
            NAME_PATTERN.fullmatch(self.name) is not None,
            "name",
            f"names the default log logs/<name>.mcap: 1 to {NAME_MAX} characters, no "
            f"control character, '/' or '\\', not starting with '.'; got {self.name[:40]!r}"
            + ("..." if len(self.name) > 40 else ""),
        )
        require(bool(self.description.strip()), "description", "must be a non-empty string")
        check_range("duration_s", self.duration_s, 0.0, 3600.0, low_open=True, unit="s")
        require(self.seed >= 0, "seed", f"got {self.seed}; allowed an integer >= 0")
        for i, command in enumerate(self.commands):
            key = f"command[{i}].t_s"
            if i > 0:
                before = self.commands[i - 1].t_s
                require(
                    command.t_s > before,
                    key,
                    f"got {command.t_s:g} s; command times must strictly increase "
                    f"(command[{i - 1}].t_s = {before:g} s)",
                )
            check_range(key, command.t_s, 0.0, self.duration_s, high_open=True, unit="s")
        for i, push in enumerate(self.pushes):
            key = f"push[{i}].t_s"
            check_range(key, push.t_s, 0.0, self.duration_s, high_open=True, unit="s")

    def without_stabilizer(self) -> Scenario:
        """A copy with the stabilizer off (``text`` still holds the original TOML)."""
        return with_overrides(self, stabilizer=dataclasses.replace(self.stabilizer, enabled=False))


def with_overrides(scenario: Scenario, **fields: Any) -> Scenario:
    """A copy of ``scenario`` with some fields replaced (validated again)."""
    return dataclasses.replace(scenario, **fields)


def with_components(
    scenario: Scenario, *, stabilizer: str | None = None, generator: str | None = None
) -> Scenario:
    """A copy that runs other components (``walker run --stabilizer/--generator``).

    A component chosen here takes its ``Params``' defaults (a scenario's own table is
    read only for the component it names).

    Args:
        scenario: The scenario.
        stabilizer: The stabilizer kind, or ``None`` to keep the scenario's.
        generator: The pattern generator, or ``None`` to keep the scenario's.

    Raises:
        UnknownComponentError: A name is not installed (the message lists those that are).
    """
    gains, walk = scenario.stabilizer, scenario.walk
    if stabilizer is not None and stabilizer != gains.kind:
        params = parse_component_params(
            scenario.path, f"stabilizer.{stabilizer}", STABILIZERS.factory(stabilizer), None
        )
        gains = dataclasses.replace(gains, kind=stabilizer, kind_params=params)
    if generator is not None and generator != walk.generator:
        params = parse_component_params(
            scenario.path, f"walk.{generator}", GENERATORS.factory(generator), None
        )
        walk = dataclasses.replace(walk, generator=generator, generator_params=params)
    return with_overrides(scenario, stabilizer=gains, walk=walk)


def command_at(scenario: Scenario, t_s: float) -> WalkParameters | None:
    """The joystick at time ``t_s``: the latest command with ``t_s <= t``, or ``None``."""
    times = [c.t_s for c in scenario.commands]
    i = bisect.bisect_right(times, t_s)
    return scenario.commands[i - 1].params if i else None


# --------------------------------------------------------------------------- parsing

_REQUIRED = object()

_TOP_KEYS = (
    "name",
    "robot",
    "description",
    "duration_s",
    "seed",
    "walk",
    "command",
    "push",
    "stabilizer",
    "expect",
    "terrain",
)
# The model's gravity; a component's parameters come from its own sub-table.
_WALK_HIDDEN = ("gravity_m_s2", "generator_params")
_WALK_KEYS = tuple(f.name for f in dataclasses.fields(WalkConfig) if f.name not in _WALK_HIDDEN)
_COMMAND_KEYS = ("t_s", "sx_m", "sy_m", "stheta_deg", "stop")
_PUSH_KEYS = ("body", "force_n", "t_s", "duration_s")
_STABILIZER_KEYS = tuple(
    f.name for f in dataclasses.fields(StabilizerGains) if f.name != "kind_params"
)
_EXPECT_KEYS = (NO_FALL, *(f"{m}_{b}" for m in METRICS for b in ("max", "min")))
_TERRAIN_KEYS = ("feature",)
_DEGREE_KEYS = {"angle_rad": "angle_deg"}
"""Feature fields in radians, given in degrees in the file."""


def feature_keys(cls: type) -> dict[str, str]:
    """A feature's file keys, each to its field (``kind`` is read first)."""
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    return {_DEGREE_KEYS.get(n, n): n for n in names}


TABLE_KEYS: Mapping[str, tuple[str, ...]] = {
    "": _TOP_KEYS,
    "walk": _WALK_KEYS,
    "stabilizer": _STABILIZER_KEYS,
    "expect": _EXPECT_KEYS,
    "command": _COMMAND_KEYS,
    "push": _PUSH_KEYS,
    "terrain": _TERRAIN_KEYS,
}
"""The keys each scenario table allows (``""``: the top level; ``command`` and ``push``
are the keys of one ``[[command]]`` or ``[[push]]`` entry). A component's own table
(``[stabilizer.<kind>]``, ``[walk.<generator>]``) has its ``Params``' fields."""
COMPONENT_KEYS: Mapping[str, Registry] = {
    "walk.generator": GENERATORS,
    "stabilizer.kind": STABILIZERS,
}
"""The scenario keys that name a component, and the registry each names from."""


def _toml_type(value: object) -> str:
    names = {bool: "boolean", int: "integer", float: "float", str: "string"}
    names |= {list: "array", dict: "table"}
    name = names.get(type(value), "date-time")
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    return f"{name} {value!r}" if name in ("integer", "float", "string") else name


class _Table:
    """One TOML table being read: knows its dotted prefix and which keys it allows."""

    def __init__(self, path: str, prefix: str, data: object, allowed: Collection[str]) -> None:
        self.path = path
        self.prefix = prefix
        if not isinstance(data, dict):
            raise ScenarioError(path, prefix, f"must be a table, got {_toml_type(data)}")
        self.data: dict[str, object] = data
        for key in data:
            if key not in allowed:
                close = difflib.get_close_matches(key, list(allowed), n=1)
                hint = f"did you mean '{close[0]}'? " if close else ""
                raise ScenarioError(
                    path, self.key(key), f"unknown key; {hint}allowed: {', '.join(allowed)}"
                )

    def key(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, message: str) -> ScenarioError:
        return ScenarioError(self.path, self.key(key), message)

    def get(self, key: str, default: object, expected: str = "a value") -> object:
        if key in self.data:
            return self.data[key]
        if default is _REQUIRED:
            raise self.error(key, f"missing required key; expected {expected}")
        return default

    def number(self, key: str, default: object = _REQUIRED) -> Any:
        value = self.get(key, default, "a number")
        if value is None or value is default:
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be a number, got {_toml_type(value)}")
        if not math.isfinite(value):
            raise self.error(key, f"must be a finite number, got {value!r}")
        return float(value)

    def integer(self, key: str, default: object = _REQUIRED) -> Any:
        value = self.get(key, default, "an integer")
        if value is None or value is default:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {_toml_type(value)}")
        return value

    def boolean(self, key: str, default: object = _REQUIRED) -> Any:
        value = self.get(key, default, "true or false")
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {_toml_type(value)}")
        return value

    def string(self, key: str, default: object = _REQUIRED) -> Any:
        value = self.get(key, default, "a string")
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {_toml_type(value)}")
        return value

    def array_of_tables(self, key: str) -> list[object]:
        value = self.get(key, [])
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of tables, written [[{key}]]")
        return value


def _build(path: str, prefix: str, cls: type, /, **kwargs: Any) -> Any:
    """Construct a dataclass, turning its validation error into a keyed ScenarioError."""
    try:
        return cls(**kwargs)
    except FieldError as err:
        key = f"{prefix}.{err.key}" if prefix else err.key
        raise ScenarioError(path, key, err.message) from None


_READERS = {
    "float": "number",
    "float | None": "number",
    "int | None": "integer",
    "int": "integer",
    "bool": "boolean",
    "str": "string",
    "Side": "string",
}
"""How a dataclass field's annotation is read from TOML."""


def _reader(annotation: object) -> str:
    """The :data:`_READERS` entry of a field's annotation (a string under ``from
    __future__ import annotations``, else the type itself)."""
    name = annotation.__name__ if isinstance(annotation, type) else str(annotation)
    reader = _READERS.get(name)
    if reader is None:
        raise TypeError(f"a scenario table cannot hold a field of type {name}")
    return reader


def _parse_table(path: str, prefix: str, data: object, cls: type, keys: tuple[str, ...]) -> Any:
    """Build a configuration dataclass from a TOML table, one key per field.

    Keys absent from the table keep the dataclass's own defaults, so a scenario, the
    gym env and the tests share one set of defaults.
    """
    table = _Table(path, prefix, data, keys)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: dict[str, Any] = {}
    for key in table.data:
        reader = getattr(table, _reader(fields[key].type))
        kwargs[key] = reader(key, None)
    return _build(path, prefix, cls, **kwargs)


def parse_component_params(path: str, prefix: str, factory: object, data: object) -> Any:
    """A component's own parameters from its table (``[stabilizer.<kind>]``).

    Args:
        path: The scenario file, for messages.
        prefix: The table's dotted name.
        factory: The component's factory; its ``Params`` attribute (a dataclass) says
            which keys the table may hold, and validates them on construction.
        data: The table (``None``: absent).

    Returns:
        The ``Params`` instance (its defaults where the table is absent), or ``None``
        for a factory without ``Params``.

    Raises:
        ScenarioError: The table has a key that ``Params`` lacks, a value of the wrong
            type, or one that ``Params`` rejects; or the factory takes no parameters
            and a table was given.
    """
    params_cls = getattr(factory, "Params", None)
    if params_cls is None:
        if data is not None:
            raise ScenarioError(path, prefix, "this component takes no parameters")
        return None
    keys = tuple(f.name for f in dataclasses.fields(params_cls))
    return _parse_table(path, prefix, {} if data is None else data, params_cls, keys)


def _component_table(
    path: str, prefix: str, data: object, cls: type, keys: tuple[str, ...], choice: str
) -> tuple[Any, str, object]:
    """A table that names a component (key ``choice``) and may hold its sub-table.

    Returns:
        The table's dataclass (without the sub-table), the component's name and its
        sub-table (``None`` when absent).
    """
    if not isinstance(data, dict):
        raise ScenarioError(path, prefix, f"must be a table, got {_toml_type(data)}")
    flat = {k: v for k, v in data.items() if not isinstance(v, dict)}
    config = _parse_table(path, prefix, flat, cls, keys)
    name = getattr(config, choice)
    for key, value in data.items():
        if isinstance(value, dict) and key != name:
            raise ScenarioError(
                path,
                f"{prefix}.{key}",
                f"a component's table must be named after the chosen {choice} "
                f"({choice} = {name!r}, so [{prefix}.{name}])",
            )
    return config, name, data.get(name)


def _parse_walk(path: str, data: object) -> WalkConfig:
    walk, name, table = _component_table(path, "walk", data, WalkConfig, _WALK_KEYS, "generator")
    check_component(path, "walk.generator", name)
    params = parse_component_params(path, f"walk.{name}", GENERATORS.factory(name), table)
    return walk if params is None else dataclasses.replace(walk, generator_params=params)


def _parse_stabilizer(path: str, data: object) -> StabilizerGains:
    gains, name, table = _component_table(
        path, "stabilizer", data, StabilizerGains, _STABILIZER_KEYS, "kind"
    )
    params = parse_component_params(path, f"stabilizer.{name}", STABILIZERS.factory(name), table)
    return gains if params is None else dataclasses.replace(gains, kind_params=params)


def check_component(path: str, key: str, value: object, where: str | None = None) -> None:
    """Raise a :class:`ScenarioError` unless ``value`` names an installed component for
    the scenario key ``key`` (one of :data:`COMPONENT_KEYS`); ``where`` is the key the
    error names (default ``key``)."""
    where = where or key
    if not isinstance(value, str):
        raise ScenarioError(path, where, f"must be a string, got {_toml_type(value)}")
    try:
        COMPONENT_KEYS[key].check(value)
    except UnknownComponentError as err:
        raise ScenarioError(path, where, str(err)) from None


def _parse_command(
    path: str, index: int, data: object, description: RobotDescription
) -> CommandEvent:
    prefix = f"command[{index}]"
    table = _Table(path, prefix, data, _COMMAND_KEYS)
    d = WalkParameters()
    params = WalkParameters(
        sx_m=table.number("sx_m", d.sx_m),
        sy_m=table.number("sy_m", d.sy_m),
        stheta_rad=math.radians(table.number("stheta_deg", 0.0)),
        stop=table.boolean("stop", False),
    )
    event = _build(path, prefix, CommandEvent, t_s=table.number("t_s"), params=params)
    try:
        event.check_reach(description)
    except FieldError as err:
        key = err.key.removesuffix("_rad").removesuffix("_m")
        written = any(k.startswith(key) for k in table.data)
        note = "" if written else f" (the default {key}, not written in the file)"
        raise ScenarioError(path, f"{prefix}.{err.key}", err.message + note) from None
    return event


def _parse_push(path: str, index: int, data: object, body_names: Collection[str] | None) -> Push:
    prefix = f"push[{index}]"
    table = _Table(path, prefix, data, _PUSH_KEYS)
    body = table.string("body")
    if body == "world":
        raise table.error("body", "the world body cannot be pushed; name one of the robot's")
    if body_names is not None and body not in body_names:
        raise table.error(
            "body",
            f"no body {body!r} in the model; allowed: "
            + ", ".join(b for b in body_names if b != "world"),
        )
    force = table.get("force_n", _REQUIRED, "3 numbers [fx, fy, fz] in N")
    if (
        not isinstance(force, list)
        or len(force) != 3
        or any(isinstance(f, bool) or not isinstance(f, (int, float)) for f in force)
    ):
        raise table.error("force_n", f"must be 3 numbers [fx, fy, fz] in N, got {force!r}")
    return _build(
        path,
        prefix,
        Push,
        body=body,
        force_n=tuple(float(f) for f in force),
        t_s=table.number("t_s"),
        duration_s=table.number("duration_s"),
    )


def _parse_expect(path: str, data: object) -> tuple[Expectation, ...]:
    table = _Table(path, "expect", data, _EXPECT_KEYS)
    expectations = []
    for key in table.data:
        if key == NO_FALL:
            expectations.append(Expectation(NO_FALL, "equal", table.boolean(key)))
        else:
            metric, bound = key.rsplit("_", 1)
            expectations.append(
                _build(
                    path, "expect", Expectation, metric=metric, bound=bound, limit=table.number(key)
                )
            )
    return tuple(expectations)


def _parse_feature(path: str, index: int, data: object) -> Feature:
    prefix = f"terrain.feature[{index}]"
    if not isinstance(data, dict):
        raise ScenarioError(path, prefix, f"must be a table, got {_toml_type(data)}")
    kind = _Table(path, prefix, {"kind": data.get("kind")} if "kind" in data else {}, ("kind",))
    name = kind.string("kind")
    if name not in FEATURES:
        raise kind.error("kind", f"got {name!r}; allowed: {', '.join(map(repr, FEATURES))}")
    cls = FEATURES[name]
    keys = feature_keys(cls)
    table = _Table(path, prefix, data, ("kind", *keys))
    types = {f.name: f.type for f in dataclasses.fields(cls)}
    kwargs: dict[str, Any] = {}
    for key, field_name in keys.items():
        if key not in table.data:
            continue
        value = getattr(table, _reader(types[field_name]))(key, None)
        kwargs[field_name] = math.radians(value) if key != field_name else value
    try:
        return cls(**kwargs)  # type: ignore[no-any-return]
    except TypeError:
        required = {
            f.name for f in dataclasses.fields(cls) if f.init and f.default is dataclasses.MISSING
        }
        missing = [k for k, n in keys.items() if n in required and n not in kwargs]
        raise table.error(missing[0], f"missing required key for kind {name!r}") from None
    except FieldError as err:
        file_key = _DEGREE_KEYS.get(err.key, err.key)
        message = err.message
        if file_key != err.key:  # the range in the file's unit
            got = math.degrees(kwargs[err.key])
            message = f"must be an angle in (0, {SLOPE_ANGLE_MAX_DEG:g}] deg, got {got:g}"
        raise table.error(file_key, message) from None


def _parse_terrain(path: str, data: object, description: RobotDescription) -> Terrain:
    table = _Table(path, "terrain", data, _TERRAIN_KEYS)
    features = tuple(
        _parse_feature(path, i, entry) for i, entry in enumerate(table.array_of_tables("feature"))
    )
    sole_m = description.sole.length_m
    for i, feature in enumerate(features):
        if isinstance(feature, Stairs) and feature.run_m < sole_m:
            raise ScenarioError(
                path,
                f"terrain.feature[{i}].run_m",
                f"got {feature.run_m:g} m; a tread holds the whole sole: at least "
                f"{sole_m:g} m on {description.name}",
            )
    return _build(path, "terrain", Terrain, features=features)  # type: ignore[no-any-return]


def parse_scenario(
    text: str, path: str = "<string>", body_names: Collection[str] | None = None
) -> Scenario:
    """Parse a scenario from TOML text.

    Args:
        text: The TOML document.
        path: Where it came from, for error messages.
        body_names: The model's body names; when given, every push must name one.

    Returns:
        The validated scenario, keeping ``text`` and ``path``.

    Raises:
        ScenarioError: The text is not TOML, or a key is unknown, missing, of the wrong
            type or out of range.
    """
    path = str(path)
    data = load_toml(text, path, ScenarioError)
    top = _Table(path, "", data, _TOP_KEYS)
    robot_name = top.string("robot", DEFAULT_ROBOT)
    if robot_name not in robot_names():
        raise top.error("robot", f"no robot {robot_name!r}; installed: {', '.join(robot_names())}")
    try:
        description = find_description(robot_name)
    except WalkerError as err:
        raise top.error("robot", str(err)) from None
    walk = _parse_walk(path, data.get("walk", {}))
    if walk.com_height_m is not None:
        try:
            check_range("com_height_m", walk.com_height_m, *description.com_height_band_m, unit="m")
        except FieldError as err:
            message = f"{err.message} (the CoM height band of {robot_name})"
            raise ScenarioError(path, f"walk.{err.key}", message) from None
    commands = tuple(
        _parse_command(path, i, entry, description)
        for i, entry in enumerate(top.array_of_tables("command"))
    )
    pushes = tuple(
        _parse_push(path, i, entry, body_names)
        for i, entry in enumerate(top.array_of_tables("push"))
    )
    return _build(
        path,
        "",
        Scenario,
        name=top.string("name"),
        description=top.string("description"),
        duration_s=top.number("duration_s"),
        seed=top.integer("seed", 0),
        walk=walk,
        commands=commands,
        pushes=pushes,
        stabilizer=_parse_stabilizer(path, data.get("stabilizer", {})),
        expect=_parse_expect(path, data.get("expect", {})),
        text=text,
        path=path,
        robot=robot_name,
        terrain=_parse_terrain(path, data.get("terrain", {}), description),
    )


def load_scenario(
    path: str | os.PathLike[str], body_names: Collection[str] | None = None
) -> Scenario:
    """Read and parse a scenario file.

    Args:
        path: The ``.toml`` file, or a shipped scenario's name (``"forward"``,
            ``"terrain/stairs_known"``, :func:`walker.data.resolve`).
        body_names: The model's body names; when given, every push must name one.

    Returns:
        The validated scenario.

    Raises:
        ScenarioError: The file is missing, a directory, unreadable, or invalid (see
            :func:`parse_scenario`).
    """
    path = resolve(path)
    if os.path.isdir(path):
        raise ScenarioError(path, None, "is a directory; expected a scenario .toml file")
    if not os.path.exists(path):
        shipped = ", ".join(n for n in shipped_names() if not n.startswith("sweeps/"))
        raise ScenarioError(
            path, None, f"no such file, nor a shipped scenario of that name (shipped: {shipped})"
        )
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(MAX_BYTES + 1)  # a larger file is refused, not read whole
    except UnicodeDecodeError as err:
        raise ScenarioError(path, None, f"not UTF-8 text: {err.reason}") from None
    except OSError as err:
        raise ScenarioError(path, None, f"cannot read: {err.strerror}") from None
    return parse_scenario(text, path, body_names)
