"""The text grid: flip, S/G, errors that name line and column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from maps_oracles import read_text_grid

import maps
from maps import text
from maps.errors import MapFormatError

# An asymmetric map: the only obstacle is in the top-left corner of the file.
ASYMMETRIC = "#...\n....\n.S.G\n"


def test_top_row_of_file_is_top_row_of_map() -> None:
    loaded = text.parse(ASYMMETRIC)
    grid = loaded.grid
    assert grid.shape == (3, 4)
    # Row 0 of the array is the bottom row: the obstacle is at (0, height - 1).
    assert np.argwhere(grid.occupancy).tolist() == [[2, 0]]
    assert not grid.is_free((0, 2))
    assert grid.is_free((0, 0))
    assert loaded.default_pair is not None
    assert loaded.default_pair.start == (1, 0)
    assert loaded.default_pair.goal == (3, 0)


def test_write_then_read_gives_same_text(tmp_path: Path) -> None:
    loaded = text.parse(ASYMMETRIC)
    target = tmp_path / "a.txt"
    maps.save(loaded, target)
    assert target.read_text() == ASYMMETRIC
    assert maps.open_map(target).grid == loaded.grid


def test_crlf_trailing_spaces_and_no_final_newline() -> None:
    assert text.parse("#.. \r\n...").grid == text.parse("#..\n...\n").grid


@pytest.mark.parametrize(
    ("content", "line", "column", "found"),
    [
        ("...\n..\n", 2, 3, "a row of 2 characters"),
        ("...\n.x.\n", 2, 2, "'x'"),
        ("S..\n.S.\n..G\n", 2, 2, "a second 'S'"),
        ("", 1, None, "an empty file"),
    ],
)
def test_errors_name_line_column_and_what_was_found(
    content: str, line: int, column: int | None, found: str
) -> None:
    with pytest.raises(MapFormatError) as caught:
        text.parse(content, Path("bad.txt"))
    error = caught.value
    assert (error.path, error.line, error.column, error.found) == ("bad.txt", line, column, found)
    assert str(error).startswith(f"bad.txt:{line}")


def test_start_without_goal_is_refused() -> None:
    with pytest.raises(MapFormatError, match="'S' without 'G'"):
        text.parse("S..\n...\n")


@st.composite
def text_grids(draw: st.DrawFn) -> str:
    """Mostly well-formed grids (some with S and G), with now and then one flaw: a stray or
    non-ASCII character, a second S or G, a row of another width."""
    width, height = draw(st.integers(1, 9)), draw(st.integers(1, 8))
    cells = [draw(st.lists(st.sampled_from(".#"), min_size=width, max_size=width))]
    cells += [draw(st.lists(st.sampled_from(".#"), min_size=width, max_size=width))
              for _ in range(height - 1)]  # fmt: skip
    spots = st.tuples(st.integers(0, height - 1), st.integers(0, width - 1))
    for mark in draw(st.sampled_from(["", "SG", "S", "SGS", "SGG"])):
        y, x = draw(spots)
        cells[y][x] = mark
    if draw(st.booleans()):
        y, x = draw(spots)
        cells[y][x] = draw(st.sampled_from(["x", " ", "é", "\ud800"]))
    rows = ["".join(row) for row in cells]
    if height > 1 and draw(st.booleans()):
        y = draw(st.integers(1, height - 1))
        rows[y] = rows[y][: draw(st.integers(0, width))] + draw(st.sampled_from(["", ".."]))
    return "\n".join(rows) + "\n"


@settings(max_examples=400, deadline=None)
@given(text_grids())
def test_parse_agrees_with_reading_cell_by_cell(content: str) -> None:
    if not content.split("\n")[0].rstrip(" \t"):
        return  # an empty first row has its own message (tested above)
    expected = read_text_grid(content)
    try:
        loaded = text.parse(content, Path("t.txt"))
    except MapFormatError as error:
        if "without" in error.found:
            assert isinstance(expected[0], np.ndarray)  # a lone S or G: checked after the cells
            assert len(expected[1]) == 1  # type: ignore[arg-type]
            return
        assert (error.line, error.column, error.found) == expected
        return
    occupancy, marks = expected
    assert isinstance(occupancy, np.ndarray)
    np.testing.assert_array_equal(loaded.grid.occupancy, occupancy)
    pair = loaded.default_pair
    assert (None if pair is None else {"S": pair.start, "G": pair.goal}) == (marks or None)
