"""The kernel's line of sight and batch-array reuse against independent checks.

- ``planner.kernel.line_of_sight`` (the incremental walk on the padded mask) against the
  reference :func:`planner.line_of_sight.line_of_sight`, on random grids and segments;
- ``planner.kernel.los.box_free`` (the summed-area early exit) against a direct count;
- batch queries that reuse the cleaned arrays against fresh-array queries, query after
  query on one map (a cell left dirty by a search would change a later result).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import fast
from planner import kernel as _k
from planner.grid import GridMap
from planner.kernel.los import box_free
from planner.line_of_sight import line_of_sight as reference_los


@st.composite
def grid_and_segment(draw: st.DrawFn) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    width = draw(st.integers(1, 14))
    height = draw(st.integers(1, 14))
    density = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6]))
    seed = draw(st.integers(0, 2**31 - 1))
    blocked = np.random.default_rng(seed).random((height, width)) < density
    a = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    b = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    return blocked, a, b


@settings(max_examples=400, deadline=None)
@given(grid_and_segment())
def test_kernel_line_of_sight_equals_reference(case: tuple) -> None:
    blocked, a, b = case
    expected = reference_los(blocked, a, b)
    assert _k.line_of_sight(blocked, a[0], a[1], b[0], b[1]) is expected
    assert _k.line_of_sight(blocked, b[0], b[1], a[0], a[1]) is expected


def test_kernel_line_of_sight_corner_and_axis_cases() -> None:
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[1, 0] = True  # (0, 1): beside the corner the diagonal (0,0)-(1,1) passes through
    assert not _k.line_of_sight(blocked, 0, 0, 1, 1)
    assert _k.line_of_sight(blocked, 1, 0, 1, 2)  # along a column beside it
    assert not _k.line_of_sight(blocked, 0, 0, 0, 2)  # through it
    assert not _k.line_of_sight(blocked, 0, 1, 0, 1)  # a blocked cell does not see itself


@settings(max_examples=300, deadline=None)
@given(grid_and_segment())
def test_box_free_counts_the_rectangle(case: tuple) -> None:
    blocked, a, b = case
    sat = GridMap(blocked).blocked_sat.reshape(-1)
    x0, x1 = sorted((a[0], b[0]))
    y0, y1 = sorted((a[1], b[1]))
    expected = not blocked[y0 : y1 + 1, x0 : x1 + 1].any()
    assert box_free(sat, blocked.shape[1] + 1, a[0], a[1], b[0], b[1]) is expected
    # An empty box means visible: the early exit can never contradict the walk.
    if expected:
        assert reference_los(blocked, a, b)


@pytest.mark.parametrize("theta", [False, True])
def test_reused_scratch_gives_fresh_results_query_after_query(theta: bool) -> None:
    rng = np.random.default_rng(11)
    grid = GridMap(rng.random((30, 40)) < 0.25)
    free = np.argwhere(~grid.blocked)
    pairs = [
        ((int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0])))
        for i, j in rng.integers(0, len(free), size=(40, 2))
    ]
    search = fast.kernel_theta_star if theta else fast.kernel_best_first
    extra = {} if theta else {"weight": 1.5, "corner_cutting": False}
    for index, (start, goal) in enumerate(pairs):
        limit = 25 if index % 5 == 0 else None  # STOPPED searches leave open cells too
        reused = search(
            grid,
            start,
            goal,
            heuristic="euclidean",
            max_expansions=limit,
            want_record=True,
            **extra,
        )
        # A scratch nobody used before: what the reused one must match.
        fast._SCRATCH.work = None
        fresh = search(
            grid,
            start,
            goal,
            heuristic="euclidean",
            max_expansions=limit,
            want_record=True,
            **extra,
        )
        assert (reused.status, reused.raw_path, reused.expanded) == (
            fresh.status,
            fresh.raw_path,
            fresh.expanded,
        )
        assert reused.record is not None and fresh.record is not None
        assert reused.record.equals(fresh.record)
        # The scratch is clean again after the query: every cell unreached.
        work = fast._SCRATCH.work
        assert work is not None
        assert not work.state.any()


@pytest.mark.parametrize("resolution", [1.0, 0.05, 0.3, 7.0 / 3.0])
def test_centres_equal_cell_center_bit_for_bit(resolution: float) -> None:
    rng = np.random.default_rng(5)
    grid = GridMap(rng.random((60, 70)) < 0.2, resolution)
    free = np.argwhere(~grid.blocked)
    start = (int(free[0][1]), int(free[0][0]))
    goal = (int(free[-1][1]), int(free[-1][0]))
    for theta in (False, True):
        if theta:
            found = fast.kernel_theta_star(
                grid, start, goal, heuristic="euclidean", max_expansions=None, want_record=False
            )
        else:
            found = fast.kernel_best_first(
                grid,
                start,
                goal,
                heuristic="euclidean",
                weight=1.0,
                corner_cutting=False,
                max_expansions=None,
                want_record=False,
            )
        assert len(found.raw_path) > 10  # a real path, so the comparison means something
        expected = np.array([grid.cell_center(c) for c in found.raw_path]).reshape(-1, 2)
        assert found.centres.shape == expected.shape
        assert found.centres.tobytes() == expected.tobytes()
