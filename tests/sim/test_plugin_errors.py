"""A plugin that fails is named, not taken for a bug in walker: an entry point that does
not load, and a component that raises during a run, both end in one line naming the
stage, the name and where it comes from, with exit 4; ``walker components`` marks a
broken entry point."""

from __future__ import annotations

import sys
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from walker.cli.main import main
from walker.components import registry
from walker.errors import EXIT_PLUGIN

pytestmark = pytest.mark.sim

RAISING = '''
from walker.control.stabilizer import WalkerStabilizer


class RaisingStabilizer:
    """Loads, acts as walker's own stabilizer for 50 control periods, then raises."""

    def __init__(self, params, context):
        self.inner = WalkerStabilizer(params, context)
        self.calls = 0

    def reset(self):
        self.inner.reset()

    def update(self, inputs):
        self.calls += 1
        if self.calls > 50:
            raise ValueError("the gain matrix is singular")
        return self.inner.update(inputs)
'''


@pytest.fixture
def plugins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # noqa: ANN201
    (tmp_path / "raising_walker_plugin.py").write_text(RAISING)
    monkeypatch.syspath_prepend(str(tmp_path))
    extra = {
        "walker.stabilizers": [
            EntryPoint("raising", "raising_walker_plugin:RaisingStabilizer", "walker.stabilizers"),
            EntryPoint("broken", "no_such_walker_plugin:Thing", "walker.stabilizers"),
        ]
    }
    installed = registry._installed.__wrapped__

    def with_extra(group: str, builtins: tuple[tuple[str, str], ...]):  # noqa: ANN202
        found = installed(group, builtins)
        for ep in extra.get(group, []):
            found.setdefault(ep.name, ep)
        return found

    monkeypatch.setattr(registry, "_installed", with_extra)
    registry._load.cache_clear()
    yield
    registry._load.cache_clear()
    sys.modules.pop("raising_walker_plugin", None)


def _one_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    capsys.readouterr()
    assert main(argv) == EXIT_PLUGIN
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("walker: error: "), err
    assert "internal error" not in err[0]
    return err[0]


def test_an_entry_point_that_does_not_load_is_named(
    plugins: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line(capsys, ["run", "forward", "--stabilizer", "broken",
                              "--log", str(tmp_path / "b.mcap")])  # fmt: skip
    assert "stabilizer 'broken' (no_such_walker_plugin:Thing) does not load" in line
    assert "ModuleNotFoundError" in line
    assert main(["components"]) == 0
    listing = capsys.readouterr().out
    row = next(r for r in listing.splitlines() if " broken " in r)
    assert "broken: ModuleNotFoundError" in row
    assert all(r.rstrip().endswith("ok") for r in listing.splitlines()[1:] if " broken " not in r)


def test_a_component_that_raises_is_named_and_the_log_is_closed(
    plugins: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from walker.logs.reader import read_log

    log = tmp_path / "r.mcap"
    line = _one_line(capsys, ["run", "forward", "--stabilizer", "raising", "--log", str(log)])
    assert "the stabilizer 'raising' (raising_walker_plugin:RaisingStabilizer) raised" in line
    assert "ValueError: the gain matrix is singular" in line
    read = read_log(log)
    assert not read.truncated and read.events[-1]["kind"] == "end"


def test_walkers_own_error_is_still_an_internal_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from walker.control.simulation import WalkingSimulation

    def failing(self: WalkingSimulation, command: object) -> object:
        raise RuntimeError("a bug of walker's")

    monkeypatch.setattr(WalkingSimulation, "step", failing)
    capsys.readouterr()
    assert main(["run", "forward", "--log", str(tmp_path / "w.mcap")]) == 3
    assert "walker: internal error: RuntimeError: a bug of walker's" in capsys.readouterr().err
