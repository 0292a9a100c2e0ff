"""planner.replay: the state at any step equals a brute-force replay of the plan's events.

Every oracle here replays the generator's own events (``planner.search``)
from scratch, independently of the record, the log and the replay's indexes.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import own_smoothing
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
import planner.replay as replay_module
from planner.errors import InvalidParameter
from planner.events import (
    AntIteration,
    Event,
    NodeExpanded,
    NodeImproved,
    NodeOpened,
    PathNodeKept,
    SearchFinished,
    SegmentChecked,
    SmoothingFinished,
)
from planner.grid import Cell, GridMap
from planner.replay import Replay
from planner.smoothing import smoothing_params


def brute_state(events: list[Event], t: int) -> dict[str, object]:
    """Open set, closed set, current node and per-cell (g, h, f, parent) after t steps."""
    open_set: set[Cell] = set()
    closed: set[Cell] = set()
    values: dict[Cell, tuple[float, float, float, Cell | None, str]] = {}
    steps = 0
    current: Cell | None = None
    for event in events:
        if isinstance(event, (NodeExpanded, AntIteration)):
            if steps == t:
                break
            steps += 1
            if isinstance(event, NodeExpanded):
                current = event.cell
                open_set.discard(event.cell)
                closed.add(event.cell)
                values[event.cell] = (event.g, event.h, event.f, event.parent, "closed")
        elif isinstance(event, (NodeOpened, NodeImproved)):
            open_set.add(event.cell)
            values[event.cell] = (event.g, event.h, event.f, event.parent, "open")
        elif isinstance(event, SearchFinished):
            break
    return {"open": open_set, "closed": closed, "current": current, "values": values}


def as_set(cells: np.ndarray) -> set[Cell]:
    return {(int(x), int(y)) for x, y in cells.tolist()}


@st.composite
def queries(draw: st.DrawFn) -> tuple[GridMap, Cell, Cell]:
    width = draw(st.integers(2, 14))
    height = draw(st.integers(2, 14))
    density = draw(st.sampled_from([0.0, 0.2, 0.35]))
    seed = draw(st.integers(0, 2**32 - 1))
    occupancy = np.random.default_rng(seed).random((height, width)) < density
    free = np.argwhere(~occupancy)
    if len(free) == 0:
        occupancy[0, 0] = False
        free = np.argwhere(~occupancy)
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    return GridMap(occupancy), (int(sx), int(sy)), (int(gx), int(gy))


@settings(max_examples=80, deadline=None)
@given(
    query=queries(),
    algorithm=st.sampled_from(["astar", "dijkstra", "ia-star", "theta-star"]),
    engine=st.sampled_from(["reference", "kernel"]),
)
def test_state_at_every_step_equals_a_brute_force_replay(
    query: tuple[GridMap, Cell, Cell], algorithm: str, engine: str
) -> None:
    grid, start, goal = query
    events = list(planner.search(grid, start, goal, algorithm))
    result = planner.plan(grid, start, goal, algorithm, engine=engine, log=True)
    replay = Replay.from_result(result)
    expansions = sum(isinstance(e, NodeExpanded) for e in events)
    checks = sum(isinstance(e, SegmentChecked) for e in events)
    assert replay.search_steps == expansions
    assert replay.steps == expansions + checks + 1
    cells = [(x, y) for y in range(grid.height) for x in range(grid.width)]
    for t in range(replay.steps + 1):
        state = replay.at(t)
        want = brute_state(events, t)
        assert as_set(state.open_cells) == want["open"], t
        assert as_set(state.closed_cells) == want["closed"], t
        assert state.phase == (
            "search" if t <= expansions else "smoothing" if t < replay.steps else "done"
        )
        if 0 < t <= expansions:
            assert state.current == want["current"]
            assert state.best_path[-1] == state.current and state.best_path[0] == start
        else:
            assert state.current is None
        values = want["values"]
        assert isinstance(values, dict)
        for cell in cells:
            got = replay.cell_at(cell, t)
            if cell not in values:
                assert got is None
                continue
            g, h, f, parent, kind = values[cell]
            assert got is not None
            assert (got.g, got.h, got.f, got.parent, got.state) == (g, h, f, parent, kind)


def test_smoothing_state_at_each_check_follows_the_smoothing_events() -> None:
    occupancy = np.zeros((12, 16), dtype=bool)
    occupancy[3:9, 6] = True
    grid = GridMap(occupancy)
    events = list(planner.search(grid, (1, 1), (14, 10), "ia-star"))
    replay = Replay.from_result(planner.plan(grid, (1, 1), (14, 10), "ia-star", log=True))
    checks = [e for e in events if isinstance(e, SegmentChecked)]
    assert replay.smoothing_checks == len(checks) > 3
    assert replay.smoothing_step == replay.search_steps + 1
    for j, check in enumerate(checks, start=1):
        state = replay.at(replay.search_steps + j)
        assert state.phase == "smoothing" and state.smoothing is not None
        smoothing = state.smoothing
        assert (smoothing.pass_name, smoothing.anchor, smoothing.candidate) == (
            check.pass_name,
            check.a,
            check.b,
        )
        assert (smoothing.safe, smoothing.nearest_obstacle) == (check.safe, check.nearest_obstacle)
        assert smoothing.distance == check.distance or math.isinf(check.distance)
        # The kept nodes are this pass's PathNodeKept before the check, anchor last.
        position = events.index(check)
        kept = [
            e.point
            for e in events[:position]
            if isinstance(e, PathNodeKept) and e.pass_name == check.pass_name
        ]
        assert smoothing.kept == tuple(kept)
        assert smoothing.kept[-1] == check.a
        assert state.raw_path == replay.result.raw_path
    done = replay.at(replay.steps)
    assert done.phase == "done" and done.smoothing is None
    np.testing.assert_array_equal(done.path, replay.result.path)
    assert replay.smoothing_at(0) is None and replay.smoothing_at(len(checks) + 1) is None


def test_breakpoint_helpers_find_the_steps_the_events_say() -> None:
    occupancy = np.zeros((10, 10), dtype=bool)
    occupancy[2:8, 4] = True
    grid = GridMap(occupancy)
    start, goal = (1, 5), (8, 5)
    events = list(planner.search(grid, start, goal, "astar", corner_cutting=False))
    replay = Replay.from_result(
        planner.plan(grid, start, goal, "astar", corner_cutting=False, log=True)
    )
    expanded = [e for e in events if isinstance(e, NodeExpanded)]
    assert replay.goal_step == len(expanded) and expanded[-1].cell == goal
    # A cell first touched by expansion i's children is touched at step i + 1.
    step = 0
    first_touch: dict[Cell, int] = {}
    for event in events:
        if isinstance(event, NodeExpanded):
            step += 1
        if isinstance(event, (NodeOpened, NodeImproved, NodeExpanded)):
            first_touch.setdefault(event.cell, step)
    for cell, touched in first_touch.items():
        if touched > 0:
            assert replay.first_step_touching(cell) == touched
            assert replay.first_step_touching(cell, after=touched - 1) == touched
    assert replay.first_step_touching((4, 5)) is None  # an obstacle is never touched
    f_cut = expanded[len(expanded) // 2].f
    want = next(i for i, e in enumerate(expanded, start=1) if e.f >= f_cut)
    assert replay.first_step_with_f_at_least(f_cut) == want
    assert replay.first_step_with_f_at_least(f_cut, after=len(expanded)) is None
    assert replay.smoothing_step is None  # A* does not smooth by default


def test_a_kernel_replay_runs_no_second_search(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the replay searched again")

    monkeypatch.setattr(replay_module, "search", refuse)
    grid = GridMap(np.zeros((30, 30), dtype=bool))
    result = planner.plan(grid, (0, 0), (29, 17), "ia-star", engine="kernel", log=True)
    assert result.engine == "kernel" and result.log is not None
    replay = Replay.from_result(result)
    assert replay.at(replay.steps).phase == "done"


def test_without_a_log_the_replay_searches_once_and_agrees() -> None:
    grid = GridMap(np.random.default_rng(4).random((20, 20)) < 0.2)
    grid = grid.with_cells([(0, 0), (19, 19)], blocked=False)
    logged = Replay.from_result(planner.plan(grid, (0, 0), (19, 19), "astar", log=True))
    rebuilt = Replay.from_result(planner.plan(grid, (0, 0), (19, 19), "astar"))
    assert rebuilt.log.equals(logged.log)
    bare = planner.PlanResult(
        algorithm="astar",
        status=logged.result.status,
        raw_path=logged.result.raw_path,
        path=logged.result.path,
        record=logged.result.record,
        obstacle_rate=None,
        weight=1.0,
        metrics=logged.result.metrics,
    )
    with pytest.raises(InvalidParameter, match="log=True"):
        Replay.from_result(bare)


def test_aco_steps_are_its_iterations_by_event_type() -> None:
    grid = GridMap(np.zeros((6, 8), dtype=bool))
    options = {"iterations": 5, "ants": 4, "seed": 3}
    events = list(planner.search(grid, (0, 0), (7, 5), "aco", **options))
    iterations = [e for e in events if isinstance(e, AntIteration)]
    replay = Replay.from_result(planner.plan(grid, (0, 0), (7, 5), "aco", log=True, **options))
    assert replay.search_steps == len(iterations) == 5
    for t, iteration in enumerate(iterations, start=1):
        state = replay.at(t)
        assert state.current is None and state.open_size == 0
        if t < replay.search_steps:
            assert state.best_path == iteration.best_path
    first_found = next(i for i, e in enumerate(iterations, start=1) if e.best_path)
    assert replay.goal_step == first_found


# -- a plan's own post-search events --------------------------------------------------------------
OWN_GRID = GridMap(np.zeros((10, 12), dtype=bool)).with_cells(
    [(5, y) for y in range(2, 8)], blocked=True
)
OWN_S, OWN_G = (1, 1), (10, 8)


def smoothing_seen(replay: Replay) -> list[dict[str, object]]:
    """The replay's smoothing states, in the fields ``own_smoothing.expected_checks`` gives."""
    seen = []
    for j in range(1, replay.smoothing_checks + 1):
        state = replay.smoothing_at(j)
        assert state is not None
        assert replay.at(replay.search_steps + j).smoothing == state
        seen.append(
            {
                "pass_name": state.pass_name,
                "anchor": state.anchor,
                "candidate": state.candidate,
                "safe": state.safe,
                "kept": state.kept,
                "forward_path": state.forward_path,
                "turning_points": state.turning_points,
            }
        )
    return seen


@pytest.fixture
def own() -> Iterator[str]:
    yield own_smoothing.register()
    planner.ALGORITHMS.pop(own_smoothing.NAME, None)


@pytest.mark.parametrize("log", [True, False])
def test_a_plugins_own_smoothing_events_are_what_the_replay_steps_through(
    own: str, log: bool
) -> None:
    events = list(planner.search(OWN_GRID, OWN_S, OWN_G, own))
    finished = next(e for e in events if isinstance(e, SearchFinished))
    theirs = next(e for e in events if isinstance(e, SmoothingFinished)).path
    # the plugin's smoothing is not the paper's, which its options would rebuild
    assert theirs != planner.smooth_path(OWN_GRID, finished.raw_path)
    result = planner.plan(OWN_GRID, OWN_S, OWN_G, own, log=log)
    replay = Replay.from_result(result)
    assert replay.smoothing_checks == sum(isinstance(e, SegmentChecked) for e in events)
    assert smoothing_seen(replay) == own_smoothing.expected_checks(events)
    assert replay.smoothing_at(replay.smoothing_checks + 1) is None
    done = replay.at(replay.steps)
    assert done.phase == "done"
    assert tuple(map(tuple, done.path.tolist())) == theirs


def test_a_plugin_without_smoothing_events_gets_none_rebuilt() -> None:
    # It declares smoothing="paper" but its stream ends at SearchFinished: nothing to show.
    def plain(grid: GridMap, start: Cell, goal: Cell, **options: object) -> Iterator[Event]:
        for event in planner.search(grid, start, goal, "astar"):
            yield event
            if isinstance(event, SearchFinished):
                return

    planner.register("plain", plain, params=smoothing_params("paper"))
    try:
        result = planner.plan(OWN_GRID, OWN_S, OWN_G, "plain", log=True)
        replay = Replay.from_result(result)
        assert replay.smoothing_checks == 0 and replay.smoothing_step is None
        assert result.path.tolist() == [list(OWN_GRID.cell_center(c)) for c in result.raw_path]
    finally:
        planner.ALGORITHMS.pop("plain", None)


@pytest.mark.parametrize("smoothing", ["paper", "taut"])
def test_the_generators_logged_tail_is_the_one_rebuilt_for_the_kernel(smoothing: str) -> None:
    generator = planner.plan(
        OWN_GRID, OWN_S, OWN_G, "ia-star", engine="reference", log=True, smoothing=smoothing
    )
    kernel = planner.plan(
        OWN_GRID, OWN_S, OWN_G, "ia-star", engine="kernel", log=True, smoothing=smoothing
    )
    assert kernel.log is not None and kernel.log.tail is None
    assert generator.log is not None and generator.log.tail is not None
    assert replay_module.rebuilds_post_search(kernel)
    assert not replay_module.rebuilds_post_search(generator)
    rebuilt = replay_module.post_search_events(kernel)
    assert list(generator.log.tail) == rebuilt
    assert any(isinstance(e, SegmentChecked) for e in rebuilt)
