"""The ordered log of a search's steps, in compact arrays: O(events), whichever engine ran.

``plan(..., log=True)`` returns one in ``PlanResult.log``. The compiled
kernel writes it directly; the reference engine folds its events into it. On
the same query the two logs are equal entry for entry (``EventLog.equals``),
so a replay of a kernel plan needs no second search.

Entry ``i`` has a ``kind`` and the fields of that event:

==========  =====================================================================
kind        fields used
==========  =====================================================================
OPENED      ``cell``, ``g``, ``h``, ``f``, ``parent`` (``(-1, -1)`` for S)
IMPROVED    ``cell``, ``g``, ``h``, ``f``, ``parent``, ``old_g``
EXPANDED    ``cell``, ``g``, ``h``, ``f``, ``parent``, ``index``, ``open_size``
LOS         ``parent`` (A, the candidate parent), ``cell`` (B), ``index`` (1: visible)
ANT         ``index`` (the iteration); the event itself in ``iterations``
REPAIR      ``index`` (``expanded_before``); the ``RouteRepairStarted`` itself in ``repairs``
==========  =====================================================================

Unused fields hold -1 (ints) or nan (floats).

The events after ``SearchFinished`` (smoothing, ``PlanFinished``) are kept as
they were yielded in :attr:`EventLog.tail` when the log was folded from a
stream (the generator's, a registered plugin's, a trace file's). The kernel
logs none (its smoothing ran compiled): its ``tail`` is None, and
:mod:`planner.replay` rebuilds the smoothing from the raw path and the options.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from planner.events import (
    AntIteration,
    Event,
    LineOfSightChecked,
    NodeExpanded,
    NodeImproved,
    NodeOpened,
    RouteRepairStarted,
    SearchFinished,
)
from planner.grid import Cell

OPENED = 0
"""``EventLog.kind``: a ``NodeOpened``."""
IMPROVED = 1
"""``EventLog.kind``: a ``NodeImproved``."""
EXPANDED = 2
"""``EventLog.kind``: a ``NodeExpanded``."""
LOS = 3
"""``EventLog.kind``: a ``LineOfSightChecked``."""
ANT = 4
"""``EventLog.kind``: an ``AntIteration``."""

REPAIR = 5
"""``kind`` of a :class:`~planner.events.RouteRepairStarted` (IA*'s route repair)."""

LOGGED_EVENTS = (
    NodeOpened,
    NodeImproved,
    NodeExpanded,
    LineOfSightChecked,
    AntIteration,
    RouteRepairStarted,
)
"""The event types a log holds (the search phase; the rest follow from the result)."""


@dataclass(frozen=True, eq=False)
class EventLog:
    """A search's events as parallel arrays, one row per event, in the order they happened."""

    kind: npt.NDArray[np.int8]
    cell: npt.NDArray[np.int32]
    """Shape (n, 2): the event's cell ``(x, y)``."""
    parent: npt.NDArray[np.int32]
    """Shape (n, 2): the parent ``(x, y)``, or A of a line of sight; ``(-1, -1)`` for none."""
    g: npt.NDArray[np.float64]
    h: npt.NDArray[np.float64]
    f: npt.NDArray[np.float64]
    old_g: npt.NDArray[np.float64]
    index: npt.NDArray[np.int64]
    open_size: npt.NDArray[np.int64]
    iterations: tuple[AntIteration, ...] = ()
    repairs: tuple[RouteRepairStarted, ...] = ()
    tail: tuple[Event, ...] | None = None
    """The events after ``SearchFinished``, ``PlanFinished`` last, as the stream yielded them;
    None when none were logged (the kernel's log)."""

    def __post_init__(self) -> None:
        for array in (
            self.kind,
            self.cell,
            self.parent,
            self.g,
            self.h,
            self.f,
            self.old_g,
            self.index,
            self.open_size,
        ):
            array.setflags(write=False)

    def __len__(self) -> int:
        return int(self.kind.shape[0])

    @classmethod
    def from_events(cls, events: Iterable[Event]) -> EventLog:
        """The log of the search events in ``events``; what follows a ``SearchFinished`` is the
        :attr:`tail` (None when the events hold no ``SearchFinished``)."""
        kind: list[int] = []
        cell: list[Cell] = []
        parent: list[Cell] = []
        g: list[float] = []
        h: list[float] = []
        f: list[float] = []
        old_g: list[float] = []
        index: list[int] = []
        open_size: list[int] = []
        iterations: list[AntIteration] = []
        repairs: list[RouteRepairStarted] = []
        nan = math.nan
        none = (-1, -1)
        tail: list[Event] | None = None
        for event in events:
            if tail is not None:
                tail.append(event)
            elif isinstance(event, SearchFinished):
                tail = []
            elif isinstance(event, NodeExpanded):
                kind.append(EXPANDED)
                cell.append(event.cell)
                parent.append(event.parent if event.parent is not None else none)
                g.append(event.g)
                h.append(event.h)
                f.append(event.f)
                old_g.append(nan)
                index.append(event.index)
                open_size.append(event.open_size)
            elif isinstance(event, (NodeOpened, NodeImproved)):
                improved = isinstance(event, NodeImproved)
                kind.append(IMPROVED if improved else OPENED)
                cell.append(event.cell)
                parent.append(event.parent if event.parent is not None else none)
                g.append(event.g)
                h.append(event.h)
                f.append(event.f)
                old_g.append(event.old_g if isinstance(event, NodeImproved) else nan)
                index.append(-1)
                open_size.append(-1)
            elif isinstance(event, LineOfSightChecked):
                kind.append(LOS)
                cell.append(event.b)
                parent.append(event.a)
                g.append(nan)
                h.append(nan)
                f.append(nan)
                old_g.append(nan)
                index.append(1 if event.visible else 0)
                open_size.append(-1)
            elif isinstance(event, AntIteration):
                kind.append(ANT)
                cell.append(none)
                parent.append(none)
                g.append(nan)
                h.append(nan)
                f.append(nan)
                old_g.append(nan)
                index.append(event.iteration)
                open_size.append(-1)
                iterations.append(event)
            elif isinstance(event, RouteRepairStarted):
                kind.append(REPAIR)
                cell.append(none)
                parent.append(none)
                g.append(nan)
                h.append(nan)
                f.append(nan)
                old_g.append(nan)
                index.append(event.expanded_before)
                open_size.append(-1)
                repairs.append(event)
        return cls(
            kind=np.array(kind, dtype=np.int8),
            cell=np.array(cell, dtype=np.int32).reshape(-1, 2),
            parent=np.array(parent, dtype=np.int32).reshape(-1, 2),
            g=np.array(g, dtype=np.float64),
            h=np.array(h, dtype=np.float64),
            f=np.array(f, dtype=np.float64),
            old_g=np.array(old_g, dtype=np.float64),
            index=np.array(index, dtype=np.int64),
            open_size=np.array(open_size, dtype=np.int64),
            iterations=tuple(iterations),
            repairs=tuple(repairs),
            tail=None if tail is None else tuple(tail),
        )

    def event(self, i: int) -> Event:
        """Entry ``i`` as its event object."""
        kind = int(self.kind[i])
        cell = (int(self.cell[i, 0]), int(self.cell[i, 1]))
        px, py = int(self.parent[i, 0]), int(self.parent[i, 1])
        parent = None if px < 0 else (px, py)
        if kind == ANT:
            return self.iterations[int(np.count_nonzero(self.kind[:i] == ANT))]
        if kind == REPAIR:
            return self.repairs[int(np.count_nonzero(self.kind[:i] == REPAIR))]
        if kind == LOS:
            assert parent is not None
            return LineOfSightChecked(parent, cell, bool(self.index[i]))
        g, h, f = float(self.g[i]), float(self.h[i]), float(self.f[i])
        if kind == OPENED:
            return NodeOpened(cell, g, h, f, parent)
        if kind == IMPROVED:
            assert parent is not None
            return NodeImproved(cell, g, h, f, parent, float(self.old_g[i]))
        return NodeExpanded(cell, g, h, f, parent, int(self.index[i]), int(self.open_size[i]))

    def events(self) -> Iterator[Event]:
        """The entries as event objects, in order."""
        ants = iter(self.iterations)
        for i in range(len(self)):
            yield next(ants) if int(self.kind[i]) == ANT else self.event(i)

    def equals(self, other: EventLog) -> bool:
        """Whether two logs hold the same search entries in the same order (nan equal to nan).

        The :attr:`tail` is left out: the kernel's log has none to compare.
        """
        pairs = (
            (self.kind, other.kind),
            (self.cell, other.cell),
            (self.parent, other.parent),
            (self.g, other.g),
            (self.h, other.h),
            (self.f, other.f),
            (self.old_g, other.old_g),
            (self.index, other.index),
            (self.open_size, other.open_size),
        )
        same = all(
            a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
            for a, b in pairs
        )
        return same and self.iterations == other.iterations and self.repairs == other.repairs
