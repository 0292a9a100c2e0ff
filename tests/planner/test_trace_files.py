"""Trace files: the round trip gives the live plan back, and bad files give TraceError by line."""

from __future__ import annotations

import dataclasses
import gzip
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import own_smoothing
import pytest

import planner
from iastar import plugins
from planner import trace as tracefile
from planner.events import SmoothingFinished
from planner.result import PlanResult

REPO = Path(__file__).resolve().parents[2]
JPS = REPO / "examples" / "jump_point_search.py"


@pytest.fixture(scope="module", autouse=True)
def jps() -> Iterator[None]:
    plugins.load_plugin(str(JPS))
    yield


def _map() -> planner.GridMap:
    occupancy = np.zeros((12, 15), dtype=bool)
    occupancy[2:10, 6] = True
    occupancy[7, 1:6] = True
    inflated = np.zeros_like(occupancy)
    inflated[2:10, 7] = True
    return planner.GridMap(occupancy, 0.5, inflated=inflated)


GRID = _map()
S, G = (1, 1), (13, 10)

CASES: list[tuple[str, dict[str, Any]]] = [
    ("dijkstra", {}),
    ("astar", {"corner_cutting": False}),
    ("astar", {"smoothing": True, "weight": 1.5}),
    ("ia-star", {}),
    ("ia-star", {"per_node_p": True}),
    ("theta-star", {}),
    ("aco", {"ants": 5, "iterations": 4}),
    ("jps", {}),
    ("astar", {"max_expansions": 7}),
]


def _same_record(a: PlanResult, b: PlanResult) -> None:
    for name in ("g", "h", "f"):
        np.testing.assert_array_equal(getattr(a.record, name), getattr(b.record, name))
    for name in (
        "cell_array",
        "parent",
        "state",
        "expansion_index",
        "opened_at",
        "expansion_order",
    ):
        np.testing.assert_array_equal(getattr(a.record, name), getattr(b.record, name))


@pytest.mark.parametrize(("algorithm", "options"), CASES)
@pytest.mark.parametrize("suffix", [".jsonl", ".jsonl.gz"])
def test_round_trip_gives_the_live_record_and_measures(
    tmp_path: Path, algorithm: str, options: dict[str, Any], suffix: str
) -> None:
    live = planner.plan(GRID, S, G, algorithm, **options)
    path = planner.save_trace(live, tmp_path / f"t{suffix}", grid=GRID, start=S, goal=G)
    if suffix.endswith(".gz"):
        assert path.read_bytes()[:2] == b"\x1f\x8b"
    loaded = planner.load_trace(path)
    assert loaded.grid == GRID and loaded.grid.inflated is not None
    assert (loaded.start, loaded.goal, loaded.algorithm) == (S, G, algorithm)
    for name in options:
        assert loaded.options[name] == live.options[name]  # resolved (True → "paper")
    replayed = loaded.result()
    assert replayed.algorithm == live.algorithm and replayed.status is live.status
    assert replayed.raw_path == live.raw_path
    np.testing.assert_array_equal(replayed.path, live.path)
    assert replayed.obstacle_rate == live.obstacle_rate and replayed.weight == live.weight
    zero = dataclasses.replace(live.metrics, time_s=0.0)
    assert dataclasses.replace(replayed.metrics, time_s=0.0) == zero
    assert replayed.metrics.time_s == live.metrics.time_s  # the header keeps the writer's time
    _same_record(replayed, live)
    # and the events are the generator's, one for one
    assert list(loaded.events) == list(planner.search(GRID, S, G, algorithm, **options))


def test_saving_the_generator_stream_itself(tmp_path: Path) -> None:
    events = planner.search(GRID, S, G, "astar")
    path = planner.save_trace(events, tmp_path / "t.jsonl", grid=GRID, options={"k": 1.0})
    loaded = planner.load_trace(path)
    assert loaded.options == {"k": 1.0} and loaded.time_s is None
    assert np.isnan(loaded.result().metrics.time_s)
    header = json.loads(path.read_text().splitlines()[0])
    assert header["format"] == "iastar-trace" and header["version"] == tracefile.TRACE_VERSION
    assert header["events_version"] == planner.EVENTS_VERSION
    assert header["map"]["encoding"] == "packbits-base64"
    assert header["package_version"] not in ("", None)


def _good_lines(tmp_path: Path) -> list[str]:
    path = planner.save_trace(
        planner.plan(GRID, S, G, "astar"), tmp_path / "good.jsonl", grid=GRID, start=S, goal=G
    )
    return path.read_text().splitlines(keepends=True)


def _write(tmp_path: Path, lines: list[str], name: str = "bad.jsonl") -> Path:
    path = tmp_path / name
    path.write_text("".join(lines))
    return path


def _edit(line: str, **changes: Any) -> str:
    obj = json.loads(line)
    for key, value in changes.items():
        target = obj
        *parents, leaf = key.split("__")
        for parent in parents:
            target = target[parent]
        target[leaf] = value
    return json.dumps(obj) + "\n"


def test_bad_traces_name_the_line_and_the_field(tmp_path: Path) -> None:
    lines = _good_lines(tmp_path)
    n = len(lines)

    def refused(bad: list[str], *needles: str) -> None:
        with pytest.raises(planner.TraceError) as caught:
            planner.load_trace(_write(tmp_path, bad))
        for needle in needles:
            assert needle in str(caught.value), str(caught.value)

    refused(lines[: n // 2], f"after line {n // 2} ", "truncated", "PlanFinished")
    refused([*lines[:-1], lines[-1][:-5]], f"line {n}", "truncated")
    refused([_edit(lines[0], version=99), *lines[1:]], "line 1", "'version'", "99")
    refused([_edit(lines[0], format="other"), *lines[1:]], "line 1", "'format'")
    refused([_edit(lines[0], events_version=0), *lines[1:]], "line 1", "'events_version'")
    refused([_edit(lines[0], map__width=3), *lines[1:]], "line 1", "'map.occupancy'")
    refused([_edit(lines[0], start=[6, 5]), *lines[1:]], "line 1", "'start'", "not a free cell")
    refused([lines[0], "{not json\n", *lines[2:]], "line 2", "not valid JSON")
    refused([*lines[:3], _edit(lines[3], g="x"), *lines[4:]], "line 4", "field 'g'")
    refused([*lines[:3], _edit(lines[3], type="NodeTeleported"), *lines[4:]], "line 4", "'type'")
    refused([*lines[:3], _edit(lines[3], colour=1), *lines[4:]], "line 4", "no field 'colour'")
    refused([lines[0], _edit(lines[1], algorithm="other"), *lines[2:]], "line 2", "'algorithm'")
    # events that contradict the header map: block a cell the search opened, in the header only
    opened = next(
        json.loads(line)
        for line in lines[1:]
        if json.loads(line)["type"] == "NodeOpened" and json.loads(line)["parent"] is not None
    )
    x, y = opened["cell"]
    occupancy = GRID.occupancy.copy()
    occupancy[y, x] = True
    encoded = tracefile.encode_layer(occupancy)
    where = next(i for i, line in enumerate(lines) if json.loads(line) == opened) + 1
    refused(
        [_edit(lines[0], map__occupancy=encoded), *lines[1:]],
        f"line {where}",
        f"({x}, {y}) is an obstacle",
    )


def test_a_line_over_the_size_limit_is_refused(tmp_path: Path) -> None:
    lines = _good_lines(tmp_path)
    huge = json.dumps({"type": "NodeOpened", "pad": "x" * (tracefile.MAX_LINE_BYTES + 10)})
    with pytest.raises(planner.TraceError, match=r"line 3 is longer than the 16,777,216-byte"):
        planner.load_trace(_write(tmp_path, [*lines[:2], huge + "\n", *lines[2:]]))


def test_a_truncated_gzip_file_is_a_trace_error(tmp_path: Path) -> None:
    path = planner.save_trace(
        planner.search(GRID, S, G, "dijkstra"), tmp_path / "t.jsonl.gz", grid=GRID
    )
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(planner.TraceError, match="truncated"):
        planner.load_trace(path)
    path.write_bytes(gzip.compress(b""))
    with pytest.raises(planner.TraceError, match="empty"):
        planner.load_trace(path)


def test_every_event_field_type_has_a_codec() -> None:
    from planner.protocol import EVENT_TYPES

    for event_type in EVENT_TYPES:
        tracefile._codecs(event_type)  # raises TypeError naming the field otherwise


@pytest.mark.parametrize(("algorithm", "options"), CASES)
def test_a_result_with_a_log_is_traced_from_its_log_without_searching_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, algorithm: str, options: dict[str, Any]
) -> None:
    live = planner.plan(GRID, S, G, algorithm, log=True, **options)
    assert live.log is not None

    def no_search(*args: object, **kwargs: object) -> None:
        raise AssertionError("save_trace searched again although the result has its log")

    monkeypatch.setattr(tracefile, "search", no_search)
    path = planner.save_trace(live, tmp_path / "t.jsonl.gz", grid=GRID)
    replayed = planner.load_trace(path).result()
    assert replayed.raw_path == live.raw_path
    np.testing.assert_array_equal(replayed.path, live.path)
    assert dataclasses.replace(replayed.metrics, time_s=0.0) == dataclasses.replace(
        live.metrics, time_s=0.0
    )
    assert replayed.log is not None and replayed.log.equals(live.log)
    _same_record(replayed, live)


@pytest.fixture
def own() -> Iterator[str]:
    yield own_smoothing.register()
    planner.ALGORITHMS.pop(own_smoothing.NAME, None)


@pytest.mark.parametrize("source", ["result", "stream"])
def test_a_plugins_own_smoothing_survives_the_round_trip_into_the_replay(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, own: str, source: str
) -> None:
    events = list(planner.search(GRID, S, G, own))
    live = planner.plan(GRID, S, G, own, log=True)

    def no_search(*args: object, **kwargs: object) -> None:
        raise AssertionError("save_trace searched again although the result has its log")

    monkeypatch.setattr(tracefile, "search", no_search)
    saved = live if source == "result" else iter(events)
    path = planner.save_trace(saved, tmp_path / "t.jsonl.gz", grid=GRID, start=S, goal=G)
    trace = planner.load_trace(path)
    assert list(trace.events) == events
    replay = planner.Replay.from_result(trace.result())
    expected = own_smoothing.expected_checks(events)
    assert replay.smoothing_checks == len(expected) > 0
    for j, want in enumerate(expected, start=1):
        state = replay.smoothing_at(j)
        assert state is not None
        assert {name: getattr(state, name) for name in want} == want
    theirs = next(e for e in events if isinstance(e, SmoothingFinished)).path
    assert tuple(map(tuple, replay.at(replay.steps).path.tolist())) == theirs
