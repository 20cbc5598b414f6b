"""Every ``make mutate`` mutation still applies: its fragment occurs exactly once in
its file, and its selection names tests that exist. A refactor that rewrites a mutated
line would otherwise leave the mutation to stop ``make mutate`` at run time (eight did,
unnoticed, until this check)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.mutations import MUTATION_LIST_TEST, MUTATIONS, ROOT, SELECTION, Mutation


@pytest.mark.parametrize("mutation", MUTATIONS, ids=lambda m: m.name)
def test_the_mutation_applies_to_one_line(mutation: Mutation) -> None:
    text = (ROOT / mutation.path).read_text()
    assert text.count(mutation.original) == 1, f"{mutation.path}: {mutation.original!r}"
    assert mutation.original != mutation.replacement


def test_the_selection_names_existing_tests() -> None:
    for item in SELECTION:
        path, _, name = item.partition("::")
        assert (ROOT / path).exists(), item
        if name:
            function = name.split("[")[0]
            assert f"def {function}(" in (ROOT / path).read_text(), item


def test_mutated_trees_leave_this_check_out() -> None:
    """In a mutated tree the mutation's fragment is gone, so the check above fails for
    every mutant: the mutation runs ignore this file (by this name), or every mutant
    would be "killed" whatever the controller's tests say."""
    assert (ROOT / MUTATION_LIST_TEST).resolve() == Path(__file__).resolve()
