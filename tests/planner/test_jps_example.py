"""examples/jump_point_search.py: optimal under no corner cutting, and fewer expansions than A*.

Oracles: the A* of the package without corner cutting (itself checked against
SciPy and the Moving AI optimal lengths), and the Moving AI scenario lengths.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from grid_queries import Query, queries
from hypothesis import given
from oracles import print_tolerance, read_movingai_map, read_scenarios

import planner
from iastar import plugins
from iastar.data import BUNDLED_MAPS
from planner.protocol import ProtocolChecker

REPO = Path(__file__).resolve().parents[2]
plugins.load_plugin(str(REPO / "examples" / "jump_point_search.py"))

QUANTILES = (0.05, 0.3, 0.5)
"""Where in each (bucket-sorted) scenario file the sample takes its scenarios."""


def test_the_example_is_a_short_plugin() -> None:
    lines = (REPO / "examples" / "jump_point_search.py").read_text().splitlines()
    assert len(lines) <= 200
    assert "jps" in planner.ALGORITHMS and planner.ALGORITHMS["jps"].kernel is None


@given(queries(max_side=22, max_density=0.45))
def test_jps_length_is_astars_optimum_and_expands_no_more(query: Query) -> None:
    grid, start, goal = query
    astar = planner.plan(grid, start, goal, "astar", corner_cutting=False)
    jps = planner.plan(grid, start, goal, "jps")
    assert jps.status is astar.status
    assert jps.metrics.length_m == pytest.approx(astar.metrics.length_m, abs=1e-9)
    assert jps.metrics.expanded <= astar.metrics.expanded
    if jps.success:  # its grid path is a legal no-corner-cutting walk S..G
        steps = zip(jps.raw_path, jps.raw_path[1:], strict=False)
        assert all(planner.moves.is_legal_step(grid, a, b, False) for a, b in steps)
    checker = ProtocolChecker(grid, start, goal)
    for event in planner.search(grid, start, goal, "jps"):
        checker.check(event)
    assert checker.done


def test_jps_on_the_moving_ai_sample(movingai_dir: Path) -> None:
    jps_total = astar_total = 0
    for name in BUNDLED_MAPS:
        grid = planner.GridMap(read_movingai_map(movingai_dir / f"{name}.map"))
        scenarios = read_scenarios(movingai_dir / f"{name}.map.scen", grid.height)
        for quantile in QUANTILES:
            scenario = scenarios[int(quantile * (len(scenarios) - 1))]
            jps = planner.plan(grid, scenario.start, scenario.goal, "jps", record=False)
            astar = planner.plan(
                grid, scenario.start, scenario.goal, "astar", corner_cutting=False, record=False
            )
            assert jps.success, (name, scenario)
            assert jps.metrics.length_m == pytest.approx(
                scenario.optimal_length, abs=print_tolerance(scenario.decimals)
            ), (name, scenario)
            assert jps.metrics.expanded <= astar.metrics.expanded, (name, scenario)
            jps_total += jps.metrics.expanded
            astar_total += astar.metrics.expanded
    assert jps_total < astar_total
