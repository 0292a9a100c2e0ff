"""``plan(engine="kernel")`` equals ``plan(engine="reference")``; both meet the Moving AI optima.

The agreement tests in ``test_kernel_agreement.py`` compare the kernels with
the generators function by function; these compare them through the public
``planner.plan`` for every algorithm the kernel serves (the way users and the
viewer call it: P, w, smoothing and the record included), and check the
kernel's A* without corner cutting against the optimal lengths printed in the
Moving AI scenario files (an oracle that neither engine wrote).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iastar.data import BUNDLED_MAPS
from planner import plan
from planner.events import SearchStatus
from planner.grid import Cell, GridMap
from planner.result import PlanResult


def assert_same_plan(kernel: PlanResult, reference: PlanResult) -> None:
    assert kernel.engine == "kernel" and reference.engine == "reference"
    assert kernel.status is reference.status
    assert kernel.raw_path == reference.raw_path
    np.testing.assert_array_equal(kernel.path, reference.path)
    assert kernel.metrics.expanded == reference.metrics.expanded
    assert kernel.metrics.generated == reference.metrics.generated
    assert kernel.metrics.length_m == reference.metrics.length_m
    assert kernel.metrics.turns == reference.metrics.turns
    assert kernel.obstacle_rate == reference.obstacle_rate
    assert kernel.weight == reference.weight
    a, b = kernel.record, reference.record
    np.testing.assert_array_equal(a.expansion_order, b.expansion_order)
    np.testing.assert_array_equal(a.parent, b.parent)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.expansion_index, b.expansion_index)
    np.testing.assert_array_equal(a.opened_at, b.opened_at)
    np.testing.assert_allclose(a.g, b.g, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(np.isnan(a.f), np.isnan(b.f))


@st.composite
def grids(draw: st.DrawFn) -> tuple[GridMap, Cell, Cell]:
    width = draw(st.integers(2, 24))
    height = draw(st.integers(2, 24))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**32 - 1))
    resolution = draw(st.sampled_from([1.0, 0.5, 2.0]))
    occupancy = np.random.default_rng(seed).random((height, width)) < density
    occupancy[0, 0] = False
    free = np.argwhere(~occupancy)
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    return GridMap(occupancy, resolution), (int(sx), int(sy)), (int(gx), int(gy))


OPTION_SETS: list[tuple[str, dict[str, Any]]] = [
    ("dijkstra", {}),
    ("dijkstra", {"corner_cutting": False, "smoothing": True}),
    ("astar", {}),
    ("astar", {"corner_cutting": False, "heuristic": "octile"}),
    ("astar", {"heuristic": "manhattan", "weight": 2.5, "smoothing": True, "k": 0.5}),
    ("ia-star", {}),
    ("ia-star", {"per_node_p": True, "D": 1.3}),
    ("ia-star", {"child_rules": False, "k": 2.0}),
    ("ia-star", {"use_weight": False, "heuristic": "chebyshev"}),
    ("ia-star", {"max_expansions": 7}),
    ("theta-star", {}),
    ("theta-star", {"heuristic": "octile", "max_expansions": 12}),
    ("theta-star", {"clearance": 0.8}),
    ("theta-star", {"clearance": 1.5, "heuristic": "chebyshev", "smoothing": "paper"}),
]


@settings(max_examples=60)
@given(query=grids(), which=st.integers(0, len(OPTION_SETS) - 1))
def test_plan_kernel_equals_plan_reference(query: tuple[GridMap, Cell, Cell], which: int) -> None:
    grid, start, goal = query
    algorithm, options = OPTION_SETS[which]
    if "D" in options:
        options = {**options, "D": options["D"] * grid.resolution}
    kernel = plan(grid, start, goal, algorithm, engine="kernel", **options)
    reference = plan(grid, start, goal, algorithm, engine="reference", **options)
    assert_same_plan(kernel, reference)


@pytest.mark.parametrize(("algorithm", "options"), OPTION_SETS)
def test_plan_kernel_equals_reference_on_a_rooms_map(
    algorithm: str, options: dict[str, Any]
) -> None:
    """One structured 40×30 map (walls with doors) for every option set."""
    occupancy = np.zeros((30, 40), dtype=bool)
    occupancy[:, 13] = occupancy[:, 26] = True
    occupancy[15, :] = True
    for y, x in ((7, 13), (22, 13), (4, 26), (25, 26), (15, 6), (15, 20), (15, 33)):
        occupancy[y, x] = False
    grid = GridMap(occupancy)
    kernel = plan(grid, (1, 1), (38, 28), algorithm, engine="kernel", **options)
    reference = plan(grid, (1, 1), (38, 28), algorithm, engine="reference", **options)
    assert_same_plan(kernel, reference)
    if "max_expansions" not in options:
        assert kernel.status is SearchStatus.FOUND


def test_plan_without_record_keeps_the_outcome() -> None:
    occupancy = np.random.default_rng(5).random((40, 40)) < 0.25
    occupancy[0, 0] = occupancy[39, 39] = False
    grid = GridMap(occupancy)
    full = plan(grid, (0, 0), (39, 39), "ia-star", engine="kernel")
    lean = plan(grid, (0, 0), (39, 39), "ia-star", engine="kernel", record=False)
    assert lean.raw_path == full.raw_path
    np.testing.assert_array_equal(lean.path, full.path)
    assert lean.metrics.expanded == full.metrics.expanded
    assert lean.record.g.size == 0  # no per-node arrays for batch work


def _scenario_sample(movingai_dir: Path, name: str, count: int) -> tuple[GridMap, list[Any]]:
    import maps
    from maps.movingai import load_scenarios

    grid = maps.load(movingai_dir / f"{name}.map")
    scenarios = load_scenarios(movingai_dir / f"{name}.map.scen")
    # Spread over the file (it is sorted by bucket): short and long problems alike.
    picks = np.linspace(0, len(scenarios) - 1, count).round().astype(int)
    return grid, [scenarios[i] for i in sorted(set(picks.tolist()))]


# The older (hog2) files print 6 significant digits, AR0011SR 2 decimals, so their
# lengths are good to about 5e-3; the newer files print 8 decimals (the folder's README).
OLD_FORMAT = {"ht_chantry", "AR0011SR", "maze512-32-0", "random512-40-0", "64room_000"}


def _tolerance(name: str) -> float:
    return 5.1e-3 if name in OLD_FORMAT else 1e-6


def _check_scenarios(grid: GridMap, scenarios: list[Any], name: str) -> None:
    for scenario in scenarios:
        result = plan(
            grid,
            scenario.start,
            scenario.goal,
            "astar",
            engine="kernel",
            corner_cutting=False,
            heuristic="octile",
            record=False,
        )
        assert result.success, scenario
        # The path is a chain of legal moves; its length is the benchmark's optimum.
        assert result.raw_path[0] == scenario.start and result.raw_path[-1] == scenario.goal
        assert math.isclose(
            result.metrics.length_m,
            scenario.optimal_length,
            rel_tol=0,
            abs_tol=_tolerance(name),
        ), (scenario, result.metrics.length_m)


@pytest.mark.parametrize("name", BUNDLED_MAPS)
def test_kernel_astar_meets_moving_ai_optimal_lengths(movingai_dir: Path, name: str) -> None:
    grid, scenarios = _scenario_sample(movingai_dir, name, 8)
    _check_scenarios(grid, scenarios, name)


@pytest.mark.slow
@pytest.mark.parametrize("name", BUNDLED_MAPS)
def test_kernel_astar_meets_every_moving_ai_optimal_length(movingai_dir: Path, name: str) -> None:
    import maps
    from maps.movingai import load_scenarios

    grid = maps.load(movingai_dir / f"{name}.map")
    _check_scenarios(grid, list(load_scenarios(movingai_dir / f"{name}.map.scen")), name)
