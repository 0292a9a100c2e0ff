"""The viewer with plugins and traces: dropdowns list registered algorithms, a trace replays
as the live plan did, a plugin that breaks the protocol is refused and the last plan stays,
and a plugin's own smoothing events are what the viewer steps through."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import own_smoothing
import pytest

import planner
from iastar import plugins
from planner.events import Event, NodeExpanded, SearchFinished, SearchStarted, SmoothingFinished
from viewer import planning
from viewer.errors import SessionError
from viewer.session import Session
from viewer.traces import trace_session

REPO = Path(__file__).resolve().parents[2]
plugins.load_plugin(str(REPO / "examples" / "jump_point_search.py"))

OCCUPANCY = np.zeros((10, 12), dtype=bool)
OCCUPANCY[2:8, 5] = True
GRID = planner.GridMap(OCCUPANCY)
S, G = (1, 1), (10, 8)


def _broken(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
    yield SearchStarted("broken", start, goal, None, None)
    yield NodeExpanded(start, 0.0, 0.0, 0.0, None, 0, 0)  # never opened


@pytest.fixture
def broken() -> Iterator[str]:
    planner.register("broken", _broken)
    yield "broken"
    planner.ALGORITHMS.pop("broken", None)


def _frames(session: Session) -> list[tuple[Any, ...]]:
    out = []
    for t in range(session.timeline_length + 1):
        frame = session.frame_at(t)
        out.append(
            (
                frame.phase,
                frame.current,
                frame.open_mask.tobytes(),
                frame.closed_mask.tobytes(),
                tuple(map(tuple, np.asarray(frame.path).tolist())),
            )
        )
    return out


@pytest.mark.parametrize(
    ("algorithm", "options"),
    [("jps", {}), ("astar", {"smoothing": True}), ("ia-star", {}), ("aco", {"ants": 4})],
)
def test_a_trace_replays_frame_for_frame_as_the_live_plan(
    tmp_path: Path, algorithm: str, options: dict[str, Any]
) -> None:
    live = Session(grid=GRID, start=S, goal=G, algorithm=algorithm)
    for name, value in options.items():
        live.set_option(name, value)
    live.wait_idle()
    result = planner.plan(GRID, S, G, algorithm, **options)
    path = planner.save_trace(result, tmp_path / "t.jsonl.gz", grid=GRID, start=S, goal=G)
    replay = trace_session(path)
    try:
        replay.wait_idle()
        assert replay.algorithm == algorithm and replay.source_label == "t.jsonl.gz"
        assert replay.timeline_length == live.timeline_length > 0
        assert _frames(replay) == _frames(live)
    finally:
        replay.close()
        live.close()


def test_a_trace_of_an_unregistered_algorithm_replays_and_edits_replan_with_ia_star(
    tmp_path: Path,
) -> None:
    def mine(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
        yield from planner.search(grid, start, goal, "aco", ants=4, iterations=6)

    planner.register("elsewhere", mine)
    try:
        path = planner.save_trace(
            planner.search(GRID, S, G, "elsewhere"), tmp_path / "t.jsonl", grid=GRID
        )
        reference = Session(grid=GRID, start=S, goal=G, algorithm="elsewhere")
        reference.wait_idle()
        expected = _frames(reference)
        reference.close()
    finally:
        planner.ALGORITHMS.pop("elsewhere")
    notices: list[tuple[str, str]] = []
    session = trace_session(path)
    try:
        session.wait_idle()
        assert session.result.algorithm == "elsewhere" and session.algorithm == "ia-star"
        # the colony's iterations are only in the events: the trace's own are walked
        assert session.timeline_length >= 6 and _frames(session) == expected
        session.subscribe_notices(lambda title, body: notices.append((title, body)))
        session.add_breakpoint("goal")
        session.reset()
        session.run_to_end()
        stopped = session.frame()  # at the first iteration whose best tour reaches G
        assert session.cursor < session.timeline_length and stopped.ant_best_path[-1] == G
        session.paint([(8, 2)], blocked=True)
        session.wait_idle()
        assert session.result.algorithm == "ia-star"
    finally:
        session.close()


def test_a_bad_trace_is_a_trace_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text('{"format": "iastar-trace", "version": 7}\n')
    with pytest.raises(planner.TraceError, match=r"line 1.*'version'"):
        trace_session(path)


def test_a_plugin_that_breaks_the_protocol_is_refused_and_the_last_plan_stays(
    broken: str,
) -> None:
    session = Session(grid=GRID, start=S, goal=G, algorithm="astar")
    try:
        before = session.result
        with pytest.raises(SessionError) as caught:
            session.set_algorithm(broken)
            session.wait_idle()
        assert "NodeExpanded" in str(caught.value) and "never opened" in str(caught.value)
        assert session.result is before and session.algorithm == "astar"
        with pytest.raises(SessionError, match="never opened"):
            session.set_compare(broken)
        assert session.result is before
    finally:
        session.close()


def test_the_dropdowns_offer_registered_algorithms_and_a_plugin_error_is_a_notification(
    broken: str,
) -> None:
    from viewer.app import ViewerApp

    def with_speed(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Any:
        return planner.search(grid, start, goal, "astar")

    speed = planner.ParamInfo("speed", 2.0, "float", minimum=1.0, maximum=5.0, step=0.5)
    planner.register("with-speed", with_speed, params=(speed,))
    app = ViewerApp(session=Session(grid=GRID, start=S, goal=G), port=0)
    try:
        assert "jps" in app.gui.algorithm.options and broken in app.gui.algorithm.options
        assert "jps" in app.gui.compare.options
        shown: list[tuple[str, str]] = []
        app.notify = lambda client, title, body: shown.append((title, body))  # type: ignore[method-assign]
        before = app.session.result
        app.act(None, lambda: app.session.set_algorithm(broken))
        app.session.wait_idle()
        assert shown and "never opened" in shown[0][1]
        assert app.session.result is before
        app.act(None, lambda: app.session.set_algorithm("jps"))
        app.session.wait_idle()
        assert app.session.result.algorithm == "jps" and app.session.result.success
        # a plugin's declared options become controls, by declaration alone
        app.act(None, lambda: app.session.set_algorithm("with-speed"))
        app.session.wait_idle()
        app.wait_rendered(30)
        assert app.session.result.algorithm == "with-speed"
        handle = app.gui.options.handles["speed"]
        assert handle.value == 2.0 and handle.min == 1.0 and handle.max == 5.0
    finally:
        app.stop()
        planner.ALGORITHMS.pop("with-speed", None)


@pytest.fixture
def own() -> Iterator[str]:
    yield own_smoothing.register()
    planner.ALGORITHMS.pop(own_smoothing.NAME, None)


def _smoothing_frames(session: Session) -> list[dict[str, Any]]:
    frames = []
    for t in range(session.timeline_length + 1):
        frame = session.frame_at(t)
        if frame.phase == "smoothing":
            assert frame.segment is not None
            frames.append(
                {
                    "pass_name": frame.smoothing_pass,
                    "anchor": frame.segment.a,
                    "candidate": frame.segment.b,
                    "safe": frame.segment.safe,
                    "kept": frame.kept,
                    "forward_path": frame.forward_path,
                    "turning_points": frame.turning_points,
                }
            )
    return frames


def test_the_viewer_shows_a_plugins_own_smoothing_live_and_from_its_trace(
    tmp_path: Path, own: str
) -> None:
    events = list(planner.search(GRID, S, G, own))
    theirs = next(e for e in events if isinstance(e, SmoothingFinished)).path
    raw = next(e for e in events if isinstance(e, SearchFinished)).raw_path
    assert theirs != planner.smooth_path(GRID, raw)  # what its smoothing options would rebuild
    path = planner.save_trace(iter(events), tmp_path / "own.jsonl", grid=GRID)
    live = Session(grid=GRID, start=S, goal=G, algorithm=own)
    replay = trace_session(path)
    try:
        for session in (live, replay):
            session.wait_idle()
            assert session.result.algorithm == own
            assert _smoothing_frames(session) == own_smoothing.expected_checks(events)
            end = session.frame_at(session.timeline_length)
            assert end.phase == "done"
            assert tuple(map(tuple, end.path.tolist())) == theirs
    finally:
        replay.close()
        live.close()


def test_a_long_plan_with_its_own_smoothing_events_is_replayed_whole_at_once(own: str) -> None:
    corridor = planner.GridMap(np.zeros((3, planning.EAGER_SMOOTHING_CELLS + 20), dtype=bool))
    start, goal = (0, 1), (corridor.width - 1, 1)
    theirs = planner.plan(corridor, start, goal, own, log=True)
    replay, complete = planning.replay_of(theirs)
    assert complete and replay.smoothing_checks > 0
    # a kernel plan's smoothing steps are rebuilt in Python, later
    kernel = planner.plan(corridor, start, goal, "ia-star", log=True)
    assert kernel.engine == "kernel"
    replay, complete = planning.replay_of(kernel)
    assert not complete and replay.smoothing_checks == 0
