"""The Examples in the planner's docstrings are true (they are run here, not only read)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = (
    "planner",
    "planner.moves",
    "planner.heuristics",
    "planner.obstacle_rate",
    "planner.search",
    "planner.smoothing",
    "planner.measures",
    "planner.improved_astar",
    "planner.algorithms",
    "planner.plan",
    "planner.cancel",
    "planner.lazy_table",
    "planner.clearance",
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    outcome = doctest.testmod(module, optionflags=doctest.ELLIPSIS, verbose=False)
    assert outcome.failed == 0, f"{outcome.failed} docstring example(s) of {name} failed"
    assert outcome.attempted > 0
