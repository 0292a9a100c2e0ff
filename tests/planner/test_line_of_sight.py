"""line_of_sight against an exact brute-force oracle: segment vs closed square, in Fractions."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.errors import InvalidCell, InvalidGrid
from planner.grid import Cell
from planner.line_of_sight import line_of_sight, supercover_cells


def _segment_touches_square(a: Cell, b: Cell, c: Cell) -> bool:
    """Liang–Barsky clipping in exact rationals: does the closed segment meet the closed square?

    Independent of the traversal under test: it never walks cells, it intersects
    the parameter intervals of both slabs of one square.
    """
    lo, hi = Fraction(0), Fraction(1)
    for axis in (0, 1):
        p = Fraction(2 * a[axis] + 1, 2)
        d = Fraction(b[axis] - a[axis])
        low, high = Fraction(c[axis]), Fraction(c[axis] + 1)
        if d == 0:
            if not low <= p <= high:
                return False
            continue
        t0, t1 = (low - p) / d, (high - p) / d
        if t0 > t1:
            t0, t1 = t1, t0
        lo, hi = max(lo, t0), min(hi, t1)
    return lo <= hi


def _oracle(blocked: npt.NDArray[np.bool_], a: Cell, b: Cell) -> bool:
    ys, xs = np.nonzero(blocked)
    return not any(
        _segment_touches_square(a, b, (int(x), int(y))) for x, y in zip(xs, ys, strict=True)
    )


@st.composite
def grid_and_cells(draw: st.DrawFn) -> tuple[npt.NDArray[np.bool_], Cell, Cell]:
    width = draw(st.integers(1, 12))
    height = draw(st.integers(1, 12))
    density = draw(st.sampled_from([0.0, 0.05, 0.15, 0.3, 0.6]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((height, width)) < density
    a = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    b = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    return blocked, a, b


@given(grid_and_cells())
def test_matches_exact_oracle(case: tuple[npt.NDArray[np.bool_], Cell, Cell]) -> None:
    blocked, a, b = case
    assert line_of_sight(blocked, a, b) is _oracle(blocked, a, b)


@given(grid_and_cells())
def test_symmetric(case: tuple[npt.NDArray[np.bool_], Cell, Cell]) -> None:
    blocked, a, b = case
    assert line_of_sight(blocked, a, b) is line_of_sight(blocked, b, a)


@given(st.integers(-9, 9), st.integers(-9, 9), st.integers(-9, 9), st.integers(-9, 9))
def test_supercover_is_exactly_the_touched_cells(ax: int, ay: int, bx: int, by: int) -> None:
    a, b = (ax, ay), (bx, by)
    cells = supercover_cells(a, b)
    assert len(cells) == len(set(cells)), "no repeats"
    assert cells[0] == a and cells[-1] == b
    box = [
        (x, y)
        for x in range(min(ax, bx) - 1, max(ax, bx) + 2)
        for y in range(min(ay, by) - 1, max(ay, by) + 2)
    ]
    assert set(cells) == {c for c in box if _segment_touches_square(a, b, c)}


@given(grid_and_cells(), st.sampled_from([(-1, 1), (0, 1), (1, 1), (1, 0)]))
def test_neighbours_see_each_other_iff_the_step_cuts_no_corner(
    case: tuple[npt.NDArray[np.bool_], Cell, Cell], offset: tuple[int, int]
) -> None:
    blocked, a, _ = case
    height, width = blocked.shape
    b = (a[0] + offset[0], a[1] + offset[1])
    if not (0 <= b[0] < width and 0 <= b[1] < height):
        return
    cells = [a, b]
    if offset[0] and offset[1]:
        cells += [(a[0] + offset[0], a[1]), (a[0], a[1] + offset[1])]  # the two side cells
    expected = not any(blocked[y, x] for x, y in cells)
    assert line_of_sight(blocked, a, b) is expected


def test_every_touched_cell_blocks_alone() -> None:
    # Each cell of the supercover, blocked alone, must break the line: the corner cases included.
    for b in [(3, 3), (5, 1), (3, 1), (4, 2), (0, 5), (6, 0)]:
        for cell in supercover_cells((0, 0), b):
            blocked = np.zeros((7, 7), dtype=bool)
            blocked[cell[1], cell[0]] = True
            assert not line_of_sight(blocked, (0, 0), b), (b, cell)


def test_corner_squeeze_is_blocked_but_row_of_centres_is_clear() -> None:
    blocked = np.zeros((4, 4), dtype=bool)
    blocked[2, 1] = True  # cell (1, 2)
    blocked[1, 2] = True  # cell (2, 1): touches (1, 2) at the corner (2, 2)
    assert not line_of_sight(blocked, (0, 3), (3, 0))  # passes through that corner
    assert not line_of_sight(blocked, (1, 1), (2, 2))  # diagonal step between them
    assert line_of_sight(blocked, (0, 0), (3, 0))  # the bottom row's centres
    assert line_of_sight(blocked, (0, 0), (0, 3))
    # A shallow line passing just below a corner of (2, 1) without touching it.
    assert line_of_sight(blocked, (0, 0), (3, 1)) is _oracle(blocked, (0, 0), (3, 1))


def test_blocked_endpoint_and_same_cell() -> None:
    blocked = np.zeros((2, 2), dtype=bool)
    assert line_of_sight(blocked, (1, 1), (1, 1))
    blocked[1, 1] = True
    assert not line_of_sight(blocked, (0, 0), (1, 1))
    assert not line_of_sight(blocked, (1, 1), (1, 1))


def test_bad_input_raises_named_errors() -> None:
    blocked = np.zeros((3, 4), dtype=bool)
    with pytest.raises(InvalidCell, match=r"\(4, 0\).*0\.\.3"):
        line_of_sight(blocked, (0, 0), (4, 0))
    with pytest.raises(InvalidCell, match="off the"):
        line_of_sight(blocked, (0, -1), (0, 0))
    with pytest.raises(InvalidGrid, match="2-D"):
        line_of_sight(np.zeros(4, dtype=bool), (0, 0), (0, 0))
