"""Undo and redo for the viewer's document: the map, its start and goal.

The session records one :class:`Edit` per user action (a paint stroke, a marker
move, a clear, a map load). Each edit holds the document before and after as
:class:`Document` snapshots. Snapshots are cheap because a
:class:`planner.grid.GridMap` is immutable: two snapshots of an unchanged map
share one grid object, so only edited grids cost memory.

Why snapshots rather than diffs: ``GridMap.with_cells`` drops inflation from
edited cells, so undoing a paint by painting back would not restore an
inflated band; swapping back the old grid object does, exactly.

The history is bounded by the number of map cells it keeps alive (a
1000×1000 grid is 1 MB of booleans), so many edits on a big map cannot exhaust
memory: the oldest edits are forgotten first.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from planner.grid import Cell, GridMap
from viewer.errors import HistoryEmpty

DEFAULT_MAX_EDITS = 200
"""Most edits kept for undo."""

DEFAULT_MAX_CELLS = 64_000_000
"""Most grid cells kept alive by the undo history (64 edits of a 1000×1000 map)."""


@dataclass(frozen=True)
class Document:
    """What undo and redo restore: the map as loaded, the current grid, start and goal.

    Attributes
    ----------
    loaded : maps.LoadedMap
        The map as it was loaded (name, description, start/goal pairs).
    grid : GridMap
        The current grid, after any edits.
    start, goal : Cell
        The query's start S and goal G cells.
    """

    loaded: Any
    grid: GridMap
    start: Cell
    goal: Cell


@dataclass(frozen=True)
class Edit:
    """One undoable step: the document before and after, and a label for the GUI."""

    label: str
    """What the user did, e.g. ``"paint 3 cells"`` or ``"load paper-exp1"``."""
    before: Document
    """The document before the step."""
    after: Document
    """The document after the step."""

    def cells(self) -> int:
        """Grid cells this edit keeps alive (a grid shared by both sides counts once)."""
        size = self.before.grid.width * self.before.grid.height
        if self.after.grid is not self.before.grid:
            size += self.after.grid.width * self.after.grid.height
        return size


class History:
    """A bounded undo/redo stack of :class:`Edit` records.

    Parameters
    ----------
    max_edits : int, optional
        Most edits kept for undo; the oldest is forgotten first.
    max_cells : int, optional
        Most grid cells the undo stack keeps alive (see :meth:`Edit.cells`).

    Examples
    --------
    >>> from planner.grid import GridMap
    >>> empty, wall = GridMap([[0, 0]]), GridMap([[0, 1]])
    >>> history = History()
    >>> history.record(Edit("paint", Document(None, empty, (0, 0), (0, 0)),
    ...                     Document(None, wall, (0, 0), (0, 0))))
    >>> history.undo().grid is empty
    True
    >>> history.redo().grid is wall
    True
    """

    def __init__(
        self, *, max_edits: int = DEFAULT_MAX_EDITS, max_cells: int = DEFAULT_MAX_CELLS
    ) -> None:
        self._max_edits = max_edits
        self._max_cells = max_cells
        self._undo: deque[Edit] = deque()
        self._redo: list[Edit] = []

    @property
    def can_undo(self) -> bool:
        """Whether :meth:`undo` has something to undo."""
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        """Whether :meth:`redo` has something to redo."""
        return bool(self._redo)

    @property
    def undo_label(self) -> str | None:
        """Label of the edit :meth:`undo` would revert, or None."""
        return self._undo[-1].label if self._undo else None

    @property
    def redo_label(self) -> str | None:
        """Label of the edit :meth:`redo` would re-apply, or None."""
        return self._redo[-1].label if self._redo else None

    def __len__(self) -> int:
        return len(self._undo)

    def record(self, edit: Edit) -> None:
        """Push ``edit`` as the newest undo step and forget everything that could be redone."""
        self._undo.append(edit)
        self._redo.clear()
        self._trim()

    def undo(self) -> Document:
        """Pop the newest edit and return the document to restore (its ``before``).

        Raises
        ------
        HistoryEmpty
            There is nothing to undo.
        """
        if not self._undo:
            raise HistoryEmpty("Nothing to undo: no edit has been made since the history began.")
        edit = self._undo.pop()
        self._redo.append(edit)
        return edit.before

    def redo(self) -> Document:
        """Re-apply the most recently undone edit and return its ``after`` document.

        Raises
        ------
        HistoryEmpty
            There is nothing to redo (nothing was undone, or an edit was made since).
        """
        if not self._redo:
            raise HistoryEmpty(
                "Nothing to redo: nothing was undone, or a new edit was made after the undo."
            )
        edit = self._redo.pop()
        self._undo.append(edit)
        return edit.after

    def clear(self) -> None:
        """Forget every edit."""
        self._undo.clear()
        self._redo.clear()

    def _trim(self) -> None:
        # Count cells over the whole stack; drop the oldest first. The newest edit is always
        # kept, even alone over the budget, so the last action can be undone.
        total = sum(edit.cells() for edit in self._undo)
        while len(self._undo) > 1 and (
            len(self._undo) > self._max_edits or total > self._max_cells
        ):
            total -= self._undo.popleft().cells()
