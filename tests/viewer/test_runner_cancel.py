"""A superseded plan's token reaches the planner as a CancelFlag, so compiled work stops too."""

from __future__ import annotations

import numpy as np
import pytest

import maps
from planner.grid import GridMap
from viewer.errors import EditRefused
from viewer.history import Snapshot
from viewer.planning import complete_replay, run_plan
from viewer.runner import Cancelled, Runner


def _snapshot() -> Snapshot:
    occupancy = np.zeros((24, 24), dtype=bool)
    occupancy[2:-2:3, 2:-2:3] = True
    grid = GridMap(occupancy)
    return Snapshot(maps.LoadedMap(grid, "pillars", ""), grid, (0, 0), (23, 23))


def test_a_newer_token_sets_the_older_ones_flag() -> None:
    runner = Runner()
    try:
        older = runner.token("plan")
        assert not older.flag.is_set()
        newer = runner.token("plan")
        assert older.flag.is_set() and not newer.flag.is_set()
    finally:
        runner.close()


def test_a_cancelled_taut_plan_is_cancelled_not_returned() -> None:
    runner = Runner()
    try:
        token = runner.token("plan")
        given = {"smoothing": "taut"}
        assert run_plan(_snapshot(), "ia-star", given, token, EditRefused).success
        runner.token("plan")  # a newer request supersedes it
        with pytest.raises(Cancelled):
            run_plan(_snapshot(), "ia-star", given, token, EditRefused)
    finally:
        runner.close()


def test_a_superseded_trace_job_stops_rebuilding_the_smoothing_steps() -> None:
    """The trace lane replays a kernel plan's smoothing as events; a newer job stops it."""
    runner = Runner()
    try:
        plan_token = runner.token("plan")
        result = run_plan(_snapshot(), "ia-star", {"smoothing": "taut"}, plan_token, EditRefused)
        token = runner.token("trace")
        assert complete_replay(result, token).smoothing_checks > 0
        runner.token("trace")  # a newer trace job supersedes it
        with pytest.raises(Cancelled):
            complete_replay(result, token)
    finally:
        runner.close()
