"""The component registry and the scenario's component tables."""

from __future__ import annotations

from importlib.metadata import EntryPoint

import pytest

from walker.components import registry
from walker.components.push_recovery import NoPushRecovery, PushRecoveryComponent
from walker.components.registry import GENERATORS, PUSH_RECOVERIES, STABILIZERS, Registry
from walker.components.stabilizer import StabilizerComponent
from walker.errors import ScenarioError, UnknownComponentError
from walker.planning.generator import GeneratorComponent
from walker.scenario import parse_scenario, with_components

HEAD = 'name = "t"\ndescription = "d"\nduration_s = 1.0\n'


def test_walkers_own_components_are_found_without_any_metadata() -> None:
    bare = Registry("walker.no_such_group", "stabilizer", STABILIZERS.builtins)
    assert bare.names() == ("walker", "none")
    assert bare.factory("walker") is STABILIZERS.factory("walker")


def test_an_unknown_name_gets_one_line_that_lists_the_installed_ones() -> None:
    with pytest.raises(UnknownComponentError) as err:
        STABILIZERS.factory("nope")
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith("no stabilizer 'nope'; installed: walker, none")


def test_walkers_own_names_win_over_an_installed_package(monkeypatch) -> None:
    group = "walker.stabilizers"
    fake = [
        EntryPoint("walker", "os:getcwd", group),
        EntryPoint("mine", "os:getcwd", group),
    ]
    monkeypatch.setattr(registry, "entry_points", lambda group: fake)
    registry.refresh()
    try:
        assert "mine" in STABILIZERS.names()
        assert STABILIZERS.factory("walker").__name__ == "WalkerStabilizer"
    finally:
        monkeypatch.undo()
        registry.refresh()


def test_walkers_own_components_follow_their_protocols() -> None:
    from walker.components.push_recovery import PushRecoveryContext
    from walker.control.stabilizer import StabilizerGains, WalkerStabilizer
    from walker.control.step_adjustment import InStepAdjustment

    assert issubclass(WalkerStabilizer, StabilizerComponent)
    context = PushRecoveryContext(0.005, 3.7, StabilizerGains())
    assert isinstance(InStepAdjustment(None, context), PushRecoveryComponent)
    assert isinstance(NoPushRecovery(None, context), PushRecoveryComponent)
    for name in ("cart_table", "lip"):
        assert issubclass(GENERATORS.factory(name), GeneratorComponent)
    assert PUSH_RECOVERIES.names()[:2] == ("walker", "none")
    with pytest.raises(ValueError, match="push_recovery: no push recovery 'nope'"):
        StabilizerGains(push_recovery="nope")


def test_the_walk_names_its_generator_through_the_registry() -> None:
    with pytest.raises(ValueError, match="installed: cart_table, lip"):
        GENERATORS.factory("preview")
    with pytest.raises(ScenarioError, match=r"walk\.generator: no pattern generator 'x'"):
        parse_scenario(HEAD + '[walk]\ngenerator = "x"\n')


def test_the_default_stabilizer_is_walkers_and_none_is_the_open_loop() -> None:
    scenario = parse_scenario(HEAD)
    assert scenario.stabilizer.kind == "walker" and scenario.stabilizer.kind_params is None
    assert STABILIZERS.factory("none")(None, None) is None


def test_walkers_stabilizer_takes_its_gains_from_the_table_itself() -> None:
    with pytest.raises(ScenarioError, match=r"stabilizer\.walker: this component takes no"):
        parse_scenario(HEAD + "[stabilizer]\ndcm_gain = 2.5\n[stabilizer.walker]\nx = 1\n")


def test_a_table_of_another_kind_than_the_chosen_one_is_an_error() -> None:
    with pytest.raises(ScenarioError, match=r"stabilizer\.other: .*\[stabilizer\.walker\]"):
        parse_scenario(HEAD + "[stabilizer.other]\nx = 1\n")


def test_with_components_rejects_unknown_names() -> None:
    with pytest.raises(UnknownComponentError, match="no stabilizer 'nope'"):
        with_components(parse_scenario(HEAD), stabilizer="nope")
    same = with_components(parse_scenario(HEAD), stabilizer="walker", generator="lip")
    assert same.walk.generator == "lip" and same.stabilizer.kind == "walker"


def test_the_registry_lists_walkers_own_generators_as_the_planner_builds_them() -> None:
    from walker.planning.generators import BUILTIN

    assert tuple(BUILTIN) == tuple(GENERATORS.builtins)
    for name, factory in BUILTIN.items():
        assert GENERATORS.factory(name) is factory
