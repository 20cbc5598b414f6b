"""Components chosen by name: walker's own and those that other packages install.

A :class:`Registry` maps a name (``"walker"``, ``"ankle_zmp"``) to a *factory*, the
callable that builds the component (see :mod:`walker.components` for what each stage's
factory receives). Names come from two places, resolved by one code path
(:class:`importlib.metadata.EntryPoint`):

1. walker's own components, listed in code (:data:`STABILIZERS`, :data:`GENERATORS`,
   :data:`PUSH_RECOVERIES`), so that they are found even where the installed package's
   metadata does not list them (a source checkout on ``PYTHONPATH``);
2. the entry points of the registry's group (``walker.stabilizers``,
   ``walker.generators``, ``walker.push_recoveries``) of every installed distribution.

Precedence: walker's own names win. An installed package cannot replace
``"walker"`` or ``"cart_table"`` (its entry point of that name is ignored), so that
installing a plugin never changes the figures of walker's own components. Among
third-party packages, the first distribution that :func:`importlib.metadata.entry_points`
lists wins, as pytest does with its plugins.

Example, in a plugin's ``pyproject.toml``::

    [project.entry-points."walker.stabilizers"]
    ankle_zmp = "ankle_zmp_stabilizer:AnkleZmpStabilizer"
"""

from __future__ import annotations

import functools
import traceback
from collections.abc import Mapping
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from types import TracebackType
from typing import Any

from walker.errors import PluginError, UnknownComponentError


@dataclass(frozen=True)
class Registry:
    """One stage's components by name.

    Attributes:
        group: The entry-point group that other packages register in.
        stage: What a component of the group is, for messages (``"stabilizer"``).
        builtins: walker's own components: name to ``"module:attribute"``.
    """

    group: str
    stage: str
    builtins: Mapping[str, str]

    def _entry_points(self) -> dict[str, EntryPoint]:
        return _installed(self.group, tuple(self.builtins.items()))

    def names(self) -> tuple[str, ...]:
        """Every installed name: walker's own first, then the others sorted."""
        others = sorted(set(self._entry_points()) - set(self.builtins))
        return (*self.builtins, *others)

    def origin(self, name: str) -> str:
        """Where ``name`` comes from: ``"module:attribute"`` (and its distribution)."""
        ep = self._entry_point(name)
        dist = getattr(ep, "dist", None)
        return f"{ep.value} ({dist.name})" if dist is not None else ep.value

    def _entry_point(self, name: str) -> EntryPoint:
        ep = self._entry_points().get(name)
        if ep is None:
            raise UnknownComponentError(
                f"no {self.stage} {name!r}; installed: {', '.join(self.names())}"
            )
        return ep

    def factory(self, name: str) -> Any:
        """The factory registered as ``name``, imported.

        Raises:
            UnknownComponentError: No component of that name is installed (one line
                that lists the installed ones).
            PluginError: Another package's entry point does not load (its module or
                attribute is missing, or importing it raised).
        """
        ep = self._entry_point(name)
        if name in self.builtins:
            return _load(ep)
        try:
            return _load(ep)
        except Exception as exc:
            raise PluginError(
                f"{self.stage} {name!r} ({self.origin(name)}) does not load: {_why(exc)}"
            ) from exc

    def status(self, name: str) -> str:
        """``"ok"`` when ``name``'s factory loads, else ``"broken: <why>"``."""
        try:
            self.factory(name)
        except PluginError as err:
            return f"broken: {_why(err.__cause__ or err)}"
        return "ok"

    def plugins(self) -> dict[str, EntryPoint]:
        """The installed components that are not walker's own, by name."""
        return {n: ep for n, ep in self._entry_points().items() if n not in self.builtins}

    def check(self, name: str) -> None:
        """Raise :class:`UnknownComponentError` unless ``name`` is installed (imports
        nothing)."""
        self._entry_point(name)


@functools.cache
def _installed(group: str, builtins: tuple[tuple[str, str], ...]) -> dict[str, EntryPoint]:
    """The group's entry points, walker's own names over the installed ones."""
    found: dict[str, EntryPoint] = {}
    for ep in entry_points(group=group):
        found.setdefault(ep.name, ep)
    for name, value in builtins:
        found[name] = EntryPoint(name, value, group)
    return found


def _why(exc: BaseException) -> str:
    """An exception in one line: ``ModuleNotFoundError: No module named 'x'``."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split()) or type(exc).__name__}"


@functools.cache
def _load(ep: EntryPoint) -> Any:
    return ep.load()


def refresh() -> None:
    """Forget what was found installed (after installing a plugin in this process)."""
    _installed.cache_clear()
    _load.cache_clear()


STABILIZERS = Registry(
    "walker.stabilizers",
    "stabilizer",
    {
        "walker": "walker.control.stabilizer:WalkerStabilizer",
        "none": "walker.components.stabilizer:open_loop",
    },
)
"""Stabilizers: walker's DCM feedback with ankle damping (``walker``), and the open loop
(``none``)."""

GENERATORS = Registry(
    "walker.generators",
    "pattern generator",
    {
        "cart_table": "walker.planning.generators:CartTableGenerator",
        "lip": "walker.planning.generators:LipGenerator",
    },
)
"""Pattern generators: the cart-table solve with the multi-body correction
(``cart_table``) and the book's 3D-LIP generator (``lip``)."""

PUSH_RECOVERIES = Registry(
    "walker.push_recoveries",
    "push recovery",
    {
        "walker": "walker.control.step_adjustment:InStepAdjustment",
        "none": "walker.components.push_recovery:NoPushRecovery",
    },
)
"""In-step push recovery: walker's capture-point step adjustment (``walker``), or none."""

REGISTRIES = {"stabilizer": STABILIZERS, "generator": GENERATORS, "push_recovery": PUSH_RECOVERIES}
"""Every registry, by the scenario key that chooses from it."""


def plugin_in_traceback(tb: TracebackType | None) -> str | None:
    """The plugin an exception came from: the innermost frame of the traceback whose
    module belongs to another package's component, as ``"stabilizer 'ankle_zmp'
    (ankle_zmp_stabilizer:AnkleZmpStabilizer ...)"``; ``None`` when no plugin's code is
    in it (walker's own code raised)."""
    owners: dict[str, str] = {}
    for registry in REGISTRIES.values():
        for name, ep in registry.plugins().items():
            package = ep.value.split(":")[0].split(".")[0]
            owners.setdefault(package, f"{registry.stage} {name!r} ({registry.origin(name)})")
    found = None
    for frame, _ in traceback.walk_tb(tb):
        module = str(frame.f_globals.get("__name__", ""))
        owner = owners.get(module.split(".")[0])
        if owner is not None:
            found = owner
    return found
