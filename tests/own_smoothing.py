"""A plugin that smooths its own way and logs it: A* without corner cutting, then a
"smoothing" that keeps every other cell centre of the raw path (and G).

It declares the paper's smoothing options (``smoothing="paper"`` by default), so a
replay that rebuilt the paper's smoothing from them would show another path: the
tests use it to check that a replay shows the events the plugin yielded.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from itertools import pairwise
from typing import Any

import planner
from planner.events import (
    Event,
    PathNodeKept,
    PlanFinished,
    SearchFinished,
    SegmentChecked,
    SmoothingFinished,
    SmoothingStarted,
)
from planner.grid import Point
from planner.smoothing import smoothing_params

NAME = "own-smoothing"


def every_other(points: tuple[Point, ...]) -> tuple[Point, ...]:
    """The plugin's smoothed path: points 0, 2, 4, … and the last."""
    kept = points[::2]
    return kept if kept[-1] == points[-1] else (*kept, points[-1])


def own_smoothing(grid: planner.GridMap, start: Any, goal: Any, **options: Any) -> Iterator[Event]:
    """A*'s search events, then a forward pass keeping every other centre and a backward
    pass that keeps all of the forward result."""
    finished: SearchFinished | None = None
    for event in planner.search(
        grid,
        start,
        goal,
        "astar",
        corner_cutting=False,
        max_expansions=options["max_expansions"],
        should_stop=options["should_stop"],
    ):
        if isinstance(event, PlanFinished):
            break
        yield event
        if isinstance(event, SearchFinished):
            finished = event
    assert finished is not None
    centres = tuple(grid.cell_center(cell) for cell in finished.raw_path)
    if not centres or options["smoothing"] == "off":
        yield PlanFinished(finished.status, centres)
        return
    forward = every_other(centres)
    yield SmoothingStarted(centres, 2.0, float(options["D"]))
    for pass_name, points in (("forward", forward), ("backward", forward[::-1])):
        yield PathNodeKept(pass_name, points[0], False)
        for a, b in pairwise(points):
            yield SegmentChecked(pass_name, a, b, True, None, math.inf)
            yield PathNodeKept(pass_name, b, False)
    yield SmoothingFinished(forward)
    yield PlanFinished(finished.status, forward)


def register() -> str:
    """Register the plugin; returns its name (``planner.ALGORITHMS.pop(NAME)`` undoes it)."""
    planner.register(NAME, own_smoothing, params=smoothing_params("paper"))
    return NAME


def expected_checks(events: list[Event]) -> list[dict[str, Any]]:
    """What a replay must show at each smoothing check, folded from ``events`` by brute force:
    the check's pass, anchor, candidate and verdict, the nodes its pass kept before it, the
    forward pass's nodes once the backward pass runs, and the step-1 points."""
    started = next(e for e in events if isinstance(e, SmoothingStarted))
    out = []
    for position, event in enumerate(events):
        if not isinstance(event, SegmentChecked):
            continue
        before = events[:position]
        kept = [
            e.point
            for e in before
            if isinstance(e, PathNodeKept) and e.pass_name == event.pass_name
        ]
        forward = (
            [e.point for e in before if isinstance(e, PathNodeKept) and e.pass_name == "forward"]
            if event.pass_name == "backward"
            else []
        )
        out.append(
            {
                "pass_name": event.pass_name,
                "anchor": event.a,
                "candidate": event.b,
                "safe": event.safe,
                "kept": tuple(kept),
                "forward_path": tuple(forward),
                "turning_points": started.turning_points,
            }
        )
    return out
