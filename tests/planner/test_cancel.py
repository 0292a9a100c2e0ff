"""``plan(..., cancel=CancelFlag())``: a set flag ends the plan with PlanCancelled, not a path."""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator

import numpy as np
import pytest

import planner
from planner import replay, taut, taut_kernel
from planner.cancel import CancelFlag, PlanCancelled
from planner.errors import InvalidParameter
from planner.fast import kernel_best_first, kernel_smooth, kernel_theta_star
from planner.grid import GridMap
from planner.taut_visibility import candidate_index


def _pillars(side: int = 60) -> GridMap:
    """Pillars every third cell: many corner points, a chain search of many expansions."""
    occupancy = np.zeros((side, side), dtype=bool)
    occupancy[2:-2:3, 2:-2:3] = True
    return GridMap(occupancy)


def _set() -> CancelFlag:
    flag = CancelFlag()
    flag.set()
    return flag


@pytest.mark.parametrize("engine", ["kernel", "reference"])
@pytest.mark.parametrize(
    "options", [{"smoothing": "taut"}, {"smoothing": "taut", "route": "repair"}]
)
def test_a_set_flag_cancels_the_plan_on_both_engines(engine: str, options: dict[str, str]) -> None:
    grid = _pillars(20)
    record = engine == "reference"  # the kernel runs route repair only without the record
    with pytest.raises(PlanCancelled, match="cancelled"):
        planner.plan(grid, (0, 0), (19, 19), engine=engine, record=record, cancel=_set(), **options)
    # Unset, the same plan runs to its path.
    done = planner.plan(
        grid, (0, 0), (19, 19), engine=engine, record=record, cancel=CancelFlag(), **options
    )
    assert done.success and done.path_is_safe


def test_setting_the_flag_during_the_search_stops_the_generator() -> None:
    """Set from inside the search (its first expansion): the next event raises."""
    flag = CancelFlag()
    calls: list[int] = []

    def progress() -> bool:
        calls.append(1)
        flag.set()  # as another thread would, once the plan has made progress
        return False  # should_stop itself never stops the search

    with pytest.raises(PlanCancelled):
        planner.plan(
            _pillars(20), (0, 0), (19, 19), smoothing="taut", cancel=flag, should_stop=progress
        )
    assert len(calls) == 1


def _chain_inputs(grid: GridMap) -> tuple[np.ndarray, taut_kernel.ChainGraph, object]:
    searched = planner.plan(grid, (0, 0), (grid.width - 1, grid.height - 1), smoothing="off")
    raw = searched.raw_path
    found = taut._candidates(grid, raw, kernel_smooth(grid, raw, 1.0, 0.8), 0.8)
    graph = taut_kernel.chain_graph(found)
    blocked = np.ascontiguousarray(grid.blocked)
    return blocked, graph, candidate_index(graph.px, graph.py, blocked, grid.resolution)


def test_the_compiled_chain_search_reads_the_flag_itself() -> None:
    """A long chain search (thousands of pops) gives up at its first read of a set flag."""
    blocked, graph, index = _chain_inputs(_pillars())
    slack = math.sin(taut.TANGENT_SLACK_RAD)
    args = (blocked, 1.0, graph, 0.8, slack, index)
    outcome, _ = taut_kernel._chain(*args, _set().array)
    assert outcome == taut_kernel.CHAIN_CANCELLED
    outcome, parent = taut_kernel._chain(*args, CancelFlag().array)
    assert outcome == taut_kernel.CHAIN_FOUND and len(taut.chain_to_goal(parent)) > 2


def test_the_compiled_pulling_reads_the_flag_itself() -> None:
    blocked, graph, index = _chain_inputs(_pillars())
    slack = math.sin(taut.TANGENT_SLACK_RAD)
    _, parent = taut_kernel._chain(blocked, 1.0, graph, 0.8, slack, index, CancelFlag().array)
    chain = taut.chain_to_goal(parent)
    # Pull a long zigzag so that the sweeps visit more vertices than CANCEL_EVERY.
    xs = np.repeat(graph.px[chain], 64)
    ys = np.repeat(graph.py[chain], 64)
    sweeps, steps, tolerance = taut.MAX_SWEEPS, taut.BISECTION_STEPS, taut.RELAX_TOLERANCE
    args = (blocked, 1.0, xs, ys, 0.8, sweeps, steps, tolerance)
    cancelled, out_x, _ = taut_kernel._relax(*args, _set().array)
    assert cancelled and out_x.size == 0
    cancelled, out_x, _ = taut_kernel._relax(*args, CancelFlag().array)
    assert not cancelled and out_x.size >= 2


def test_kernel_taut_raises_rather_than_returning_a_path() -> None:
    grid = _pillars()
    raw = planner.plan(grid, (0, 0), (59, 59), smoothing="off").raw_path
    with pytest.raises(PlanCancelled):
        taut_kernel.kernel_taut(grid, raw, 1.0, 0.8, _set())
    assert len(taut_kernel.kernel_taut(grid, raw, 1.0, 0.8, CancelFlag())) >= 2


def test_cancel_must_be_a_flag() -> None:
    with pytest.raises(InvalidParameter, match="CancelFlag"):
        planner.plan(_pillars(8), (0, 0), (7, 7), cancel=lambda: True)  # type: ignore[arg-type]


@pytest.mark.parametrize("smoothing", ["paper", "taut"])
def test_rebuilding_a_kernel_plans_smoothing_steps_stops_at_a_set_flag(
    smoothing: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The replay of a kernel plan rebuilds its smoothing as events, which can be many."""
    result = planner.plan(
        _pillars(30), (0, 0), (29, 29), engine="kernel", log=True, smoothing=smoothing
    )
    assert result.log is not None and result.log.tail is None  # so the replay rebuilds
    with pytest.raises(PlanCancelled):
        replay.Replay.from_result(result, cancel=_set())
    assert replay.Replay.from_result(result, cancel=CancelFlag()).smoothing_checks > 6

    flag, pulled = CancelFlag(), [0]
    rebuild = replay.final_path_events

    def set_after_five(*args: object, **kwargs: object) -> Iterator[object]:
        for event in rebuild(*args, **kwargs):  # type: ignore[arg-type]
            pulled[0] += 1
            if pulled[0] == 6:
                flag.set()  # as the viewer does when a newer job comes
            yield event

    monkeypatch.setattr(replay, "final_path_events", set_after_five)
    with pytest.raises(PlanCancelled):
        replay.post_search_events(result, cancel=flag)
    assert pulled[0] == 6  # it stopped at the first event after the flag was set


@pytest.mark.parametrize("algorithm", ["astar", "ia-star", "theta-star", "dijkstra"])
def test_the_compiled_search_reads_the_flag_itself(algorithm: str) -> None:
    """Set before the call, the search stops at its first read; its scratch stays clean."""
    grid = _pillars(40)
    search = kernel_theta_star if algorithm == "theta-star" else kernel_best_first
    options: dict[str, object] = {"heuristic": "euclidean", "max_expansions": None}
    if search is kernel_best_first:
        options.update(weight=1.0, corner_cutting=False)
    with pytest.raises(PlanCancelled):
        search(grid, (0, 0), (39, 39), want_record=True, cancel=_set(), **options)  # type: ignore[operator]
    # The scratch the cancelled search used is reused: the next plan must equal a fresh one's.
    after = planner.plan(grid, (0, 0), (39, 39), algorithm, engine="kernel")
    reference = planner.plan(grid, (0, 0), (39, 39), algorithm, engine="reference")
    assert after.raw_path == reference.raw_path and after.record.equals(reference.record)


def test_a_flag_set_mid_search_stops_it_within_one_read() -> None:
    """Set from another thread while a long search runs: it ends as cancelled, not found."""
    side = 1500
    grid = GridMap(np.zeros((side, side), dtype=bool))
    flag = CancelFlag()
    timer = threading.Timer(0.05, flag.set)
    timer.start()
    try:  # Dijkstra from a corner expands every cell of 2.25 M: far longer than 50 ms
        with pytest.raises(PlanCancelled):
            kernel_best_first(
                grid, (0, 0), (side - 1, side - 1), heuristic="zero", weight=1.0,
                corner_cutting=False, max_expansions=None, want_record=False, cancel=flag,
            )  # fmt: skip
    finally:
        timer.cancel()
