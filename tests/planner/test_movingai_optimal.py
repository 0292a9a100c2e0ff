"""A* without corner cutting reproduces the Moving AI optimal lengths (docs/ALGORITHM.md §5).

The default run samples four scenarios of each of the twelve maps, spread over
their buckets, on the reference generator. ``--run-slow`` runs every one of
the 34,290 lines on ``engine="auto"`` (the compiled kernel once it is there).
Tolerances follow the Moving AI README here: 1e-3, or the print precision of
the older hog2 files (see ``oracles.print_tolerance``).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pytest
from oracles import MovingAIScenario, print_tolerance, read_movingai_map, read_scenarios

import planner
from iastar.data import BUNDLED_MAPS
from planner.grid import GridMap

SAMPLE_QUANTILES = (0.02, 0.2, 0.4, 0.6)
"""Where in each (bucket-sorted) file the default run takes its scenarios."""
MAZE_QUANTILES = (0.02, 0.08, 0.16, 0.25)
"""The mazes' paths are long and A* expands most of the maze on them: take shorter ones."""


@cache
def load(directory: Path, name: str) -> tuple[GridMap, tuple[MovingAIScenario, ...]]:
    blocked = read_movingai_map(directory / f"{name}.map")
    grid = GridMap(blocked)
    return grid, tuple(read_scenarios(directory / f"{name}.map.scen", grid.height))


def check(grid: GridMap, scenario: MovingAIScenario, engine: str) -> None:
    result = planner.plan(
        grid,
        scenario.start,
        scenario.goal,
        "astar",
        corner_cutting=False,
        engine=engine,
        record=False,
    )
    assert result.success, scenario
    assert result.metrics.length_m == pytest.approx(
        scenario.optimal_length, abs=print_tolerance(scenario.decimals)
    ), scenario


@pytest.mark.parametrize("name", BUNDLED_MAPS)
def test_sample_of_each_map_matches_the_optimal_lengths(movingai_dir: Path, name: str) -> None:
    grid, scenarios = load(movingai_dir, name)
    ordered = sorted(scenarios, key=lambda s: (s.bucket, s.optimal_length))
    quantiles = MAZE_QUANTILES if name.startswith("maze") else SAMPLE_QUANTILES
    sample = [ordered[int(q * (len(ordered) - 1))] for q in quantiles]
    assert len({s.bucket for s in sample}) == len(sample)  # spread over distinct buckets
    for scenario in sample:
        check(grid, scenario, engine="reference")


def test_reader_flips_rows_to_our_bottom_up_y(movingai_dir: Path) -> None:
    grid, scenarios = load(movingai_dir, "arena2")
    assert (grid.width, grid.height) == (281, 209)
    for scenario in scenarios[:50]:
        assert grid.is_free(scenario.start) and grid.is_free(scenario.goal)


@pytest.mark.slow
@pytest.mark.timeout(3600)  # maze512-1-0 alone has 12,120 lines; the default 300 s is too short
@pytest.mark.parametrize("name", BUNDLED_MAPS)
def test_every_scenario_matches_the_optimal_length(movingai_dir: Path, name: str) -> None:
    grid, scenarios = load(movingai_dir, name)
    for scenario in scenarios:
        check(grid, scenario, engine="auto")
