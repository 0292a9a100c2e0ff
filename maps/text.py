"""The plain text grid (``.txt``): ``#`` obstacle, ``.`` free, ``S``/``G`` start and goal.

The top row of the file is the top row of the map (``y = height - 1``), so rows
are flipped on the way in and out (docs/ALGORITHM.md §1). ``S`` and ``G`` are free
cells; when both are present they form the map's ``default`` start/goal pair.
Trailing spaces and a missing final newline are accepted; blank lines at the
end of the file are ignored. A text grid carries no resolution: pass
``resolution=`` (metres per cell, default 1).

Examples
--------
>>> loaded = parse("#..\\n.S.\\n..G\\n")
>>> loaded.grid.is_free((0, 2)), loaded.default_pair.start, loaded.default_pair.goal
(False, (1, 1), (2, 0))
>>> print(format_grid(loaded.grid, loaded.default_pair), end="")
#..
.S.
..G
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from maps.errors import MapFormatError
from maps.limits import DEFAULT_MAX_CELLS, check_cell_count, decode_text
from maps.model import LoadedMap, StartGoal
from planner.grid import Cell, GridMap

FREE = "."
OBSTACLE = "#"
START = "S"
GOAL = "G"
_ALPHABET = f"'{OBSTACLE}', '{FREE}', '{START}' or '{GOAL}'"


def parse(
    text: str,
    path: Path | None = None,
    *,
    resolution: float = 1.0,
    max_cells: int = DEFAULT_MAX_CELLS,
) -> LoadedMap:
    """Parse a text grid.

    Parameters
    ----------
    text : str
        The file's content.
    path : Path, optional
        Named in errors and kept as ``source``.
    resolution : float, optional
        Metres per cell (the format has none).
    max_cells : int, optional
        Refuse grids with more cells.

    Returns
    -------
    LoadedMap
        With a ``default`` pair when the grid marks both ``S`` and ``G``.

    Raises
    ------
    MapFormatError
        No rows, a row of the wrong width, an unknown character, more than
        one ``S`` or ``G``, or only one of them.
    """
    rows = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    rows = [row.rstrip(" \t") for row in rows]
    while rows and rows[-1] == "":
        rows.pop()
    if not rows:
        raise MapFormatError(path, 1, found="an empty file", expected=f"rows of {_ALPHABET}")
    width = len(rows[0])
    if width == 0:
        raise MapFormatError(path, 1, 1, found="an empty first row", expected=f"{_ALPHABET}")
    check_cell_count(path, width, len(rows), max_cells, line=1)
    height = len(rows)
    # The file is read in order, so the first problem in reading order is the one reported:
    # the characters of the rows before a row of the wrong width come first.
    short = next((index for index, row in enumerate(rows) if len(row) != width), height)
    chars = _char_codes(rows[:short], width)
    _check_chars(chars, path)
    if short < height:
        row = rows[short]
        raise MapFormatError(
            path,
            short + 1,
            min(len(row), width) + 1,
            found=f"a row of {len(row)} characters",
            expected=f"{width} characters, as in row 1",
        )
    chars = chars[::-1]  # the top row of the file is the top row of the map
    occupancy = chars == ord(OBSTACLE)
    marks: dict[str, Cell] = {}
    for mark in (START, GOAL):
        ys, xs = np.nonzero(chars == ord(mark))
        if len(xs):
            marks[mark] = (int(xs[0]), int(ys[0]))
    pairs: tuple[StartGoal, ...] = ()
    if len(marks) == 1:
        (only,) = marks
        other = GOAL if only == START else START
        raise MapFormatError(
            path, found=f"'{only}' without '{other}'", expected="both 'S' and 'G', or neither"
        )
    if marks:
        pairs = (StartGoal("default", marks[START], marks[GOAL]),)
    grid = _grid(occupancy, resolution, path)
    name = path.stem if path is not None else "text"
    return LoadedMap(grid, name, "", pairs, source=None if path is None else str(path))


def _char_codes(rows: list[str], width: int) -> npt.NDArray[np.uint8] | npt.NDArray[np.uint32]:
    """The rows' characters as an ``(len(rows), width)`` array of code points, in one pass.

    One byte per cell for an ASCII file (the usual case), four otherwise.
    """
    text = "".join(rows)
    if text.isascii():
        codes: npt.NDArray[Any] = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    else:  # surrogatepass: a lone surrogate is reported as an unknown character, not a crash
        codes = np.frombuffer(text.encode("utf-32-le", "surrogatepass"), dtype="<u4")
    return codes.reshape(len(rows), width)


def _check_chars(chars: npt.NDArray[Any], path: Path | None) -> None:
    """Raise for the first unknown character or second ``S``/``G``, in reading order."""
    flat = chars.ravel()
    problems: list[tuple[int, str, str]] = []  # (index in reading order, found, expected)
    known = np.isin(flat, [ord(c) for c in (FREE, OBSTACLE, START, GOAL)])
    if not known.all():
        index = int(np.argmin(known))
        problems.append((index, repr(chr(flat[index])), _ALPHABET))
    for mark in (START, GOAL):
        at = np.flatnonzero(flat == ord(mark))
        if len(at) > 1:
            problems.append((int(at[1]), f"a second '{mark}'", f"one '{mark}'"))
    if problems:
        index, found, expected = min(problems)
        width = chars.shape[1]
        raise MapFormatError(
            path, index // width + 1, index % width + 1, found=found, expected=expected
        )


def _grid(occupancy: np.ndarray, resolution: float, path: Path | None) -> GridMap:
    try:
        return GridMap(occupancy, resolution)
    except ValueError as error:  # a bad resolution option, reported against the file
        raise MapFormatError(path, found=str(error), expected="a valid resolution") from None


def from_bytes(
    data: bytes, path: Path, *, resolution: float = 1.0, max_cells: int = DEFAULT_MAX_CELLS
) -> LoadedMap:
    """A ``.txt`` grid from the file's bytes (UTF-8); see :func:`parse`."""
    return parse(decode_text(path, data), path, resolution=resolution, max_cells=max_cells)


def format_grid(grid: GridMap, pair: StartGoal | None = None, *, inflated: str = "") -> str:
    """The text grid of ``grid``, top row first, one ``\\n`` per row.

    Parameters
    ----------
    grid : GridMap
        Its obstacles become ``#``.
    pair : StartGoal, optional
        Marked ``S`` and ``G`` (both must be free cells on the map).
    inflated : str, optional
        One character for inflated cells (e.g. ``"+"`` for display). The
        default ``""`` writes them as free, so the file keeps only the real
        obstacles (inflation is recomputed with ``maps.inflate``).

    Raises
    ------
    ValueError
        ``pair`` lies off the map or on an obstacle.
    """
    chars = np.full(grid.shape, FREE, dtype="<U1")
    if inflated and grid.inflated is not None:
        chars[grid.inflated] = inflated
    chars[grid.occupancy] = OBSTACLE
    if pair is not None:
        for role, cell, mark in (("start", pair.start, START), ("goal", pair.goal, GOAL)):
            if not grid.in_bounds(cell) or grid.occupancy[cell[1], cell[0]]:
                raise ValueError(
                    f"the {role} {cell} of pair {pair.name!r} is not a free cell of the "
                    f"{grid.width} × {grid.height} map; pick a free cell or drop the pair."
                )
            chars[cell[1], cell[0]] = mark
    return "".join("".join(row) + "\n" for row in chars[::-1])


def to_bytes(loaded: LoadedMap) -> bytes:
    """``loaded`` as a text grid (UTF-8), with its default pair as ``S``/``G`` if it has one."""
    return format_grid(loaded.grid, loaded.default_pair).encode("utf-8")
