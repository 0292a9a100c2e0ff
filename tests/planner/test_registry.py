"""planner.register, the iastar.algorithms entry points and the protocol checks on plugins."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from grid_queries import queries
from hypothesis import given

import planner
from planner.events import (
    Event,
    NodeExpanded,
    NodeOpened,
    PlanFinished,
    SearchFinished,
    SearchStarted,
    SearchStatus,
)
from planner.protocol import ProtocolChecker
from planner.registry import unregister

GRID = planner.GridMap(np.zeros((4, 6), dtype=bool))
S, G = (0, 0), (5, 3)


@pytest.fixture
def registered() -> Iterator[list[str]]:
    """Names registered by a test, unregistered after it."""
    names: list[str] = []
    yield names
    for name in names:
        planner.ALGORITHMS.pop(name, None)


def _register(names: list[str], name: str, search: Any, **kwargs: Any) -> None:
    planner.register(name, search, **kwargs)
    names.append(name)


def test_a_delegating_plugin_gives_astars_result_under_its_own_name(
    registered: list[str],
) -> None:
    def wrapped(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
        yield from planner.search(grid, start, goal, "astar", **options)

    _register(registered, "wrapped", wrapped)
    ours = planner.plan(GRID, S, G, "wrapped")
    theirs = planner.plan(GRID, S, G, "astar", engine="reference")
    assert ours.algorithm == "wrapped" and ours.engine == "reference"
    assert ours.raw_path == theirs.raw_path
    assert dataclasses.replace(ours.metrics, time_s=0) == dataclasses.replace(
        theirs.metrics, time_s=0
    )
    events = list(planner.search(GRID, S, G, "wrapped"))
    assert isinstance(events[0], SearchStarted) and events[0].algorithm == "wrapped"
    assert isinstance(events[-1], PlanFinished)


def _tiny_search(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
    """Walk right along row 0 (enough for a 1-row map): a search written from the docs alone."""
    yield SearchStarted("tiny", start, goal, None, None)
    path = [(x, 0) for x in range(start[0], goal[0] + 1)]
    parent = None
    for index, cell in enumerate(path):
        yield NodeOpened(cell, float(index), 0.0, float(index), parent)
        yield NodeExpanded(cell, float(index), 0.0, float(index), parent, index, 0)
        parent = cell
    yield SearchFinished(SearchStatus.FOUND, tuple(path), len(path), len(path))


def test_a_search_that_stops_at_search_finished_gets_plan_finished_and_options(
    registered: list[str],
) -> None:
    seen: dict[str, Any] = {}

    def search(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
        seen.update(options)
        return _tiny_search(grid, start, goal)

    param = planner.ParamInfo("speed", 2.0, "float", minimum=1.0, maximum=5.0)
    _register(registered, "tiny", search, params=(param,), description="Walks right.")
    grid = planner.GridMap(np.zeros((1, 4), dtype=bool))
    result = planner.plan(grid, (0, 0), (3, 0), "tiny", speed=3)
    assert result.success and result.metrics.length_m == 3.0
    assert result.path.tolist() == [[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5]]
    assert seen["speed"] == 3.0 and seen["max_expansions"] is None and "should_stop" in seen
    spec = planner.ALGORITHMS["tiny"]
    assert [p.name for p in spec.params] == ["speed", "max_expansions"]
    assert spec.description == "Walks right."


def test_undeclared_and_out_of_range_options_are_refused_before_the_search_runs(
    registered: list[str],
) -> None:
    calls: list[int] = []

    def search(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
        calls.append(1)
        return _tiny_search(grid, start, goal)

    param = planner.ParamInfo("speed", 2.0, "float", minimum=1.0, maximum=5.0)
    _register(registered, "tiny", search, params=(param,))
    with pytest.raises(planner.UnknownOption, match="colour"):
        planner.search(GRID, S, G, "tiny", colour="red")
    with pytest.raises(planner.InvalidParameter, match="speed"):
        planner.plan(GRID, S, G, "tiny", speed=9.0)
    assert calls == []


@pytest.mark.parametrize(
    ("name", "search", "params", "needle"),
    [
        ("astar", _tiny_search, (), "built-in"),
        ("has space", _tiny_search, (), "not allowed"),
        ("", _tiny_search, (), "not allowed"),
        ("ok", "not callable", (), "callable"),
        ("ok", _tiny_search, ("speed",), "ParamInfo"),
        ("ok", _tiny_search, (planner.ParamInfo("should_stop", 1, "int"),), "reserved"),
        (
            "ok",
            _tiny_search,
            (planner.ParamInfo("a", 1, "int"), planner.ParamInfo("a", 2, "int")),
            "twice",
        ),
        ("ok", _tiny_search, (planner.ParamInfo("a", 9, "int", maximum=5),), "default"),
        (
            "ok",
            _tiny_search,
            (planner.ParamInfo("smoothing", "paper", "choice", choices=("off", "paper")),),
            "declares 'smoothing' but not D and k",
        ),
    ],
)
def test_bad_registrations_are_plugin_errors(
    name: str, search: Any, params: Any, needle: str
) -> None:
    with pytest.raises(planner.PluginError, match=needle):
        planner.register(name, search, params=params)
    assert "ok" not in planner.ALGORITHMS and list(planner.ALGORITHMS)[:5] == [
        "dijkstra",
        "astar",
        "ia-star",
        "theta-star",
        "aco",
    ]


def _stream_of(*events: object) -> Any:
    def search(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Any]:
        yield from events

    return search


START = SearchStarted("bad", S, G, None, None)
OPEN_S = NodeOpened(S, 0.0, 5.0, 5.0, None)
EXPAND_S = NodeExpanded(S, 0.0, 5.0, 5.0, None, 0, 0)


@pytest.mark.parametrize(
    ("events", "needle"),
    [
        ((START, "hello"), "event 1 (str): yielded 'hello', which is not an event"),
        ((OPEN_S,), "event 0 (NodeOpened): the first event must be SearchStarted"),
        ((START, NodeExpanded(S, 0.0, 5.0, 5.0, None, 0, 0)), "never opened"),
        ((START, OPEN_S, NodeOpened((1, 1), 1.4, 4.0, 5.4, (2, 2))), "parent (2, 2) was never"),
        ((START, OPEN_S, NodeOpened((9, 1), 1.4, 4.0, 5.4, S)), "leaves the map"),
        ((START, OPEN_S, EXPAND_S, EXPAND_S), "second time"),
        ((START, OPEN_S, NodeExpanded(S, 0.0, 5.0, 5.0, None, 3, 0)), "index is 3"),
        (
            (START, OPEN_S, EXPAND_S, SearchFinished(SearchStatus.FOUND, (S, (6, 3)), 1, 1)),
            "raw_path cell (6, 3) leaves the map",
        ),
        (
            (START, OPEN_S, EXPAND_S, SearchFinished(SearchStatus.FOUND, (S, (4, 3)), 1, 1)),
            "must run from S (0, 0) to G (5, 3)",
        ),
        (
            (START, OPEN_S, EXPAND_S, SearchFinished(SearchStatus.NO_PATH, (), 7, 1)),
            "expanded is 7",
        ),
        (
            (
                START,
                OPEN_S,
                EXPAND_S,
                SearchFinished(SearchStatus.FOUND, (S, G), 1, 1),
                PlanFinished(SearchStatus.FOUND, ((0.5, 0.5), (7.5, 3.5))),
            ),
            "path point (7.5, 3.5) leaves the map",
        ),
        ((START, OPEN_S, EXPAND_S), "without SearchFinished"),
        ((SearchStarted("bad", (1, 0), G, None, None),), "differ from the query"),
    ],
)
def test_protocol_violations_name_the_event_and_the_rule(
    registered: list[str], events: tuple[object, ...], needle: str
) -> None:
    _register(registered, "bad", _stream_of(*events))
    with pytest.raises(planner.PluginError) as caught:
        planner.plan(GRID, S, G, "bad")
    assert needle in str(caught.value)
    assert isinstance(caught.value, planner.PlannerError)


def test_a_crashing_search_and_a_non_iterator_are_plugin_errors(registered: list[str]) -> None:
    def crashes(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
        yield SearchStarted("x", start, goal, None, None)
        raise ZeroDivisionError("oops")

    _register(registered, "crashes", crashes)
    _register(registered, "returns-int", lambda grid, start, goal, **options: 42)
    with pytest.raises(planner.PluginError, match="crashes's search raised ZeroDivisionError"):
        planner.plan(GRID, S, G, "crashes")
    with pytest.raises(planner.PluginError, match="must return an iterator of events"):
        planner.plan(GRID, S, G, "returns-int")


def test_max_expansions_is_enforced_on_a_plugin(registered: list[str]) -> None:
    def ignores_budget(
        grid: planner.GridMap, start: Any, goal: Any, **options: Any
    ) -> Iterator[Event]:
        return _tiny_search(grid, start, goal)

    _register(registered, "greedy", ignores_budget)
    grid = planner.GridMap(np.zeros((1, 4), dtype=bool))
    with pytest.raises(planner.PluginError, match="more than max_expansions=2"):
        planner.plan(grid, (0, 0), (3, 0), "greedy", max_expansions=2)


@given(queries(max_side=14))
def test_every_built_in_stream_obeys_the_protocol(query: Any) -> None:
    grid, start, goal = query
    for name in planner.ALGORITHMS:
        options: dict[str, Any] = {"smoothing": True} if name in ("astar", "ia-star") else {}
        if name == "aco":
            options = {"ants": 4, "iterations": 3}
        checker = ProtocolChecker(grid, start, goal)
        for event in planner.search(grid, start, goal, name, **options):
            checker.check(event)
        checker.finish()
        assert checker.done


def test_unregister_refuses_built_ins() -> None:
    with pytest.raises(planner.PluginError, match="built-in"):
        unregister("ia-star")


# -- entry points: a real distribution on sys.path, seen by importlib.metadata ---------------------
def _distribution(root: Path, module: str, body: str, entry: str) -> None:
    (root / f"{module}.py").write_text(textwrap.dedent(body))
    info = root / f"{module}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[iastar.algorithms]\n{entry}\n")


def _python(root: Path, code: str) -> subprocess.CompletedProcess[str]:
    env = {"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"}
    return subprocess.run(
        [sys.executable, "-W", "always", "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )


def test_an_entry_point_registers_its_algorithm_for_planner(tmp_path: Path) -> None:
    _distribution(
        tmp_path,
        "iastar_demo_plugin",
        """
        import planner

        def search(grid, start, goal, **options):
            yield from planner.search(grid, start, goal, "dijkstra", **options)

        planner.register("demo-dijkstra", search, description="Dijkstra, packaged.")
        """,
        "demo = iastar_demo_plugin",
    )
    done = _python(
        tmp_path,
        "import planner; g = planner.GridMap([[False] * 3] * 2); "
        "r = planner.plan(g, (0, 0), (2, 1), 'demo-dijkstra'); print(r.algorithm, r.success)",
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["demo-dijkstra", "True"]


def test_a_broken_entry_point_warns_by_name_and_planner_still_imports(tmp_path: Path) -> None:
    _distribution(tmp_path, "iastar_broken_plugin", "raise RuntimeError('kaputt')\n", "")
    info = tmp_path / "iastar_broken_plugin-0.1.dist-info" / "entry_points.txt"
    info.write_text(
        "[iastar.algorithms]\nbroken = iastar_broken_plugin\nmissing = no_such_module_here\n"
    )
    done = _python(tmp_path, "import planner; print(sorted(planner.ALGORITHMS))")
    assert done.returncode == 0, done.stderr
    assert "'broken'" in done.stderr and "kaputt" in done.stderr
    assert "'missing'" in done.stderr and "no_such_module_here" in done.stderr
    assert "ia-star" in done.stdout


def test_import_planner_scans_no_entry_points_and_the_first_listing_scans_once(
    tmp_path: Path,
) -> None:
    _distribution(
        tmp_path,
        "iastar_late_plugin",
        """
        import planner

        def search(grid, start, goal, **options):
            yield from planner.search(grid, start, goal, "astar", **options)

        planner.register("late-astar", search)
        """,
        "late = iastar_late_plugin",
    )
    done = _python(
        tmp_path,
        textwrap.dedent(
            """
            import importlib.metadata, sys
            scans = []
            real = importlib.metadata.entry_points
            def counting(**kwargs):
                scans.append(kwargs)
                return real(**kwargs)
            importlib.metadata.entry_points = counting
            import planner
            print(len(scans), "iastar_late_plugin" in sys.modules)
            print("late-astar" in planner.ALGORITHMS, len(scans))
            names = list(planner.ALGORITHMS)
            print(names[-1], len(scans))
            """
        ),
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["0", "False", "True", "1", "late-astar", "1"]


def test_import_planner_survives_an_entry_point_scan_that_would_raise(tmp_path: Path) -> None:
    code = textwrap.dedent(
        """
        import importlib.metadata
        def refuse(**kwargs):
            raise RuntimeError("scanned at import")
        importlib.metadata.entry_points = refuse
        import planner
        print("imported")
        print(sorted(planner.ALGORITHMS)[0])
        """
    )
    done = _python(tmp_path, code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["imported", "aco"]
    # the scan ran once, at the listing, and its failure was a warning (not at import)
    assert done.stderr.count("scanned at import") == 1
    assert "could not list the iastar.algorithms entry points" in done.stderr


def test_threads_that_look_at_once_all_see_a_slow_entry_point_loaded_once(
    tmp_path: Path,
) -> None:
    _distribution(
        tmp_path,
        "iastar_slow_plugin",
        """
        import time
        import planner

        time.sleep(0.3)  # the other threads ask meanwhile
        planner.register("slow-astar", lambda grid, start, goal, **o: planner.search(
            grid, start, goal, "astar", **o))
        print("loaded", flush=True)
        """,
        "slow = iastar_slow_plugin\nbroken = no_such_module_here",
    )
    code = textwrap.dedent(
        """
        import threading
        import planner
        seen = []
        threads = [
            threading.Thread(target=lambda: seen.append("slow-astar" in planner.ALGORITHMS))
            for _ in range(8)
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        for _ in range(3):
            list(planner.ALGORITHMS)
        print(seen.count(True), len(seen))
        """
    )
    done = _python(tmp_path, code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["loaded", "8", "8"]
    # the broken entry point warned exactly once, with eight threads and more lookups
    assert done.stderr.count("skipped the iastar.algorithms entry point 'broken'") == 1
