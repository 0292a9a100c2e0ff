"""One replay model for every plan: the state of a finished plan at any step t.

After OMPL's Planner / PlannerData split, a plan is run once (``planner.plan``)
and what it did is kept as data: the sparse :class:`~planner.record.SearchRecord`
and the ordered :class:`~planner.log.EventLog`. A :class:`Replay` answers
questions about that data and never searches again when the result carries its
log (``plan(..., log=True)``).

Steps are defined by event types, never by an algorithm's name:

* one step per ``NodeExpanded`` or ``AntIteration`` of the log, in order
  (``search_steps`` of them);
* then one step per ``SegmentChecked`` of the smoothing, if the plan smoothed;
* then one final step, the finished plan.

The smoothing steps are the events the plan's own stream yielded after
``SearchFinished`` when its log kept them (``EventLog.tail``: the generator's,
a plugin's, a trace file's), whatever smoothing they describe; only a log
without them (the kernel's) has them rebuilt from the raw path and the
smoothing options (:func:`post_search_events`).

Position ``t`` runs from 0 to ``steps``: 0 is "S is in OPEN, nothing expanded";
``t ≤ search_steps`` is the search after ``t`` steps, including the children
those steps opened; ``search_steps + j`` is the j-th smoothing check;
``steps`` is the end, with the final path.

Examples
--------
>>> import planner
>>> grid = planner.GridMap([[False] * 4] * 3)
>>> result = planner.plan(grid, (0, 0), (3, 2), "astar", log=True)
>>> replay = Replay.from_result(result)
>>> replay.search_steps == result.metrics.expanded, replay.at(replay.steps).phase
(True, 'done')
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
import numpy.typing as npt

from planner.cancel import CancelFlag, check_cancel
from planner.errors import InvalidParameter
from planner.events import (
    AntIteration,
    Event,
    PathNodeKept,
    SearchFinished,
    SearchStatus,
    SegmentChecked,
    SmoothingStarted,
)
from planner.final_path import final_path_events
from planner.grid import Cell, Point
from planner.log import ANT, EXPANDED, IMPROVED, OPENED, EventLog
from planner.plan import search
from planner.record import CellRecord, SearchRecord
from planner.result import PlanResult

Phase = Literal["search", "smoothing", "done"]


@dataclass(frozen=True, slots=True)
class SmoothingState:
    """The smoothing at one check (paper §3.4, Eq. 10–13)."""

    pass_name: str
    """``"forward"`` or ``"backward"``."""
    anchor: Point
    """The anchor A of the segment tried, in metres."""
    candidate: Point
    """The candidate B, in metres."""
    safe: bool
    """Whether every obstacle centre is farther than D from AB."""
    kept: tuple[Point, ...]
    """The nodes this pass kept so far (the anchor last)."""
    nearest_obstacle: Cell | None
    """The obstacle cell nearest to AB (None when none is near)."""
    distance: float
    """Its distance to AB in metres (inf when none)."""
    turning_points: tuple[Point, ...] = ()
    """S, the raw path's turning points and G (step 1)."""
    forward_path: tuple[Point, ...] = ()
    """The forward pass's result, once the backward pass runs."""


@dataclass(frozen=True, eq=False)
class ReplayState:
    """Everything a view draws at step t."""

    t: int
    """The position, 0..``Replay.steps``."""
    phase: Phase
    """``"search"`` up to ``search_steps``, then ``"smoothing"``, then ``"done"``."""
    open_cells: npt.NDArray[np.int32]
    """Cells ``(x, y)`` in OPEN after ``min(t, search_steps)`` search steps, shape (n, 2)."""
    closed_cells: npt.NDArray[np.int32]
    """Cells closed by then, in expansion order, shape (m, 2)."""
    current: Cell | None
    """The cell expanded at step t (search phase only)."""
    label: str
    """One line saying what step t did."""
    best_path: tuple[Cell, ...]
    """ACO's best tour so far, or the parent chain S..current; the raw path once searched."""
    smoothing: SmoothingState | None
    """The smoothing check at step t (smoothing phase only)."""
    status: SearchStatus | None
    """How the search ended, from ``search_steps`` on."""
    raw_path: tuple[Cell, ...]
    """The raw grid path, from ``search_steps`` on (empty before)."""
    path: npt.NDArray[np.float64]
    """The final path in metres at the last step (empty before)."""

    @property
    def expanded(self) -> int:
        """Cells closed by then."""
        return int(self.closed_cells.shape[0])

    @property
    def open_size(self) -> int:
        """Cells in OPEN by then."""
        return int(self.open_cells.shape[0])


def post_search_events(
    result: PlanResult, log: EventLog | None = None, *, cancel: CancelFlag | None = None
) -> list[Event]:
    """The events the plan yielded after ``SearchFinished`` (smoothing and ``PlanFinished``).

    The recorded ones when the log (``log``, else ``result.log``) kept them
    (``EventLog.tail``: the stream's own, be it the generator's, a registered
    plugin's or a trace file's), so a replay shows what the planner did. Otherwise
    (the kernel's log has none, its smoothing ran compiled) they are rebuilt from the
    raw path and the smoothing options (:mod:`planner.final_path`). No search is run.
    A rebuild checks ``cancel`` between events (a long path's taut smoothing yields
    hundreds of thousands) and raises :class:`~planner.cancel.PlanCancelled` once it is set.
    """
    log = result.log if log is None else log
    if log is not None and log.tail is not None:
        return list(log.tail)
    query = result.query
    if query is None:
        return []
    options = dict(result.options)
    finished = SearchFinished(
        result.status, result.raw_path, result.metrics.expanded, result.metrics.generated
    )
    events = final_path_events(
        query.grid,
        finished,
        smoothing=options.get("smoothing", "off"),
        k=options.get("k", 1.0),
        D=options.get("D"),
    )
    rebuilt: list[Event] = []
    for event in events:
        check_cancel(cancel)
        rebuilt.append(event)
    return rebuilt


def rebuilds_post_search(result: PlanResult) -> bool:
    """Whether :func:`post_search_events` rebuilds the tail (the log kept none)."""
    return result.log is None or result.log.tail is None


class Replay:
    """A finished plan, steppable: the state at any step, a cell's values as of any step.

    Build one with :meth:`from_result`. Every question is answered from the
    record and the log: O(touched) for the sets at a step, O(log n) for a cell.
    """

    def __init__(
        self,
        result: PlanResult,
        log: EventLog,
        post_search: list[Event],
    ) -> None:
        self.result = result
        self.record: SearchRecord = result.record
        self.log = log
        self._post = post_search
        kinds = log.kind
        is_step = (kinds == EXPANDED) | (kinds == ANT)
        self._step_pos = np.flatnonzero(is_step)
        # The step each log entry belongs to: a step's own event and what follows it
        # (the children its expansion opened) until the next step; 0 before the first.
        self._step_of = np.cumsum(is_step)
        self._checks = [i for i, e in enumerate(post_search) if isinstance(e, SegmentChecked)]
        self.search_steps = int(self._step_pos.shape[0])
        """Steps of the search: expansions, or ACO iterations."""
        self.smoothing_checks = len(self._checks)
        """Steps of the smoothing: segment checks."""
        self.steps = self.search_steps + self.smoothing_checks + 1
        """The last position: the finished plan."""
        if result.query is not None:
            self.goal: Cell | None = result.query.goal
        else:
            self.goal = result.raw_path[-1] if result.raw_path else None

    @classmethod
    def from_result(cls, result: PlanResult, *, cancel: CancelFlag | None = None) -> Replay:
        """The replay of ``result``; runs no search when ``result.log`` exists.

        Without a log (``plan(..., log=False)``) the query is searched once more
        on the reference engine to get the events, which needs ``result.query``.
        ``cancel`` stops the rebuilding of the smoothing steps (:func:`post_search_events`).

        Raises
        ------
        InvalidParameter
            The result has neither a log nor its query.
        PlanCancelled
            ``cancel`` was set while the smoothing steps were rebuilt.
        """
        log = result.log
        if log is None:
            query = result.query
            if query is None:
                raise InvalidParameter(
                    "this PlanResult has no log and no query to rebuild it from; "
                    "plan with planner.plan(..., log=True) to replay it."
                )
            events = search(
                query.grid, query.start, query.goal, query.algorithm, **dict(query.options)
            )
            log = EventLog.from_events(events)
        return cls(result, log, post_search_events(result, log, cancel=cancel))

    # -- the state at t -------------------------------------------------------------------------
    def phase_at(self, t: int) -> Phase:
        """Which phase position ``t`` is in."""
        t = self._clip(t)
        if t >= self.steps:
            return "done"
        return "search" if t <= self.search_steps else "smoothing"

    def _clip(self, t: int) -> int:
        return max(0, min(int(t), self.steps))

    def current_at(self, t: int) -> Cell | None:
        """The cell expanded at step ``t`` (None outside the search, and for ACO's steps)."""
        t = self._clip(t)
        if not 0 < t <= self.search_steps:
            return None
        i = int(self._step_pos[t - 1])
        if int(self.log.kind[i]) != EXPANDED:
            return None
        return (int(self.log.cell[i, 0]), int(self.log.cell[i, 1]))

    def at(self, t: int) -> ReplayState:
        """The state at position ``t`` (clipped to 0..``steps``)."""
        t = self._clip(t)
        ts = min(t, self.search_steps)
        open_cells, closed_cells = self.record.sets_after(ts)
        phase = self.phase_at(t)
        current = self.current_at(t)
        searched = t >= self.search_steps
        result = self.result
        best: tuple[Cell, ...]
        iteration = self._iteration_at(ts)
        if searched and result.raw_path:
            best = result.raw_path
        elif iteration is not None:
            best = iteration.best_path
        elif current is not None:
            best = tuple(reversed(self.record.parent_chain(current)))
        else:
            best = ()
        smoothing = self.smoothing_at(t - self.search_steps) if phase == "smoothing" else None
        return ReplayState(
            t=t,
            phase=phase,
            open_cells=open_cells,
            closed_cells=closed_cells,
            current=current,
            label=self._label(t, current, iteration, smoothing),
            best_path=best,
            smoothing=smoothing,
            status=result.status if searched else None,
            raw_path=result.raw_path if searched else (),
            path=np.asarray(result.path, dtype=np.float64).reshape(-1, 2)
            if t >= self.steps
            else np.zeros((0, 2)),
        )

    def _iteration_at(self, ts: int) -> AntIteration | None:
        if ts <= 0:
            return None
        i = int(self._step_pos[ts - 1])
        if int(self.log.kind[i]) != ANT:
            return None
        event = self.log.event(i)
        assert isinstance(event, AntIteration)
        return event

    def _label(
        self,
        t: int,
        current: Cell | None,
        iteration: AntIteration | None,
        smoothing: SmoothingState | None,
    ) -> str:
        if t >= self.steps:
            return f"done: {self.result.status.value}"
        if smoothing is not None:
            verdict = "safe" if smoothing.safe else "unsafe"
            j = t - self.search_steps
            checks = self.smoothing_checks
            return f"{smoothing.pass_name} smoothing, check {j} of {checks}: {verdict}"
        if t == 0:
            return "start: S in OPEN"
        if current is not None:
            i = int(self._step_pos[t - 1])
            return f"step {t}: expanded {current}, f = {float(self.log.f[i]):.3f}"
        if iteration is not None:
            return (
                f"step {t}: iteration {iteration.iteration}, "
                f"{iteration.ants_arrived} ants arrived, best {iteration.best_length:.3f} m"
            )
        return f"step {t}"

    def smoothing_at(self, j: int) -> SmoothingState | None:
        """The smoothing state at check ``j`` (1..``smoothing_checks``), else None."""
        if not 1 <= j <= self.smoothing_checks:
            return None
        end = self._checks[j - 1] + 1
        turning: tuple[Point, ...] = ()
        kept: list[Point] = []
        forward: tuple[Point, ...] = ()
        current_pass = "forward"
        checked: SegmentChecked | None = None
        for event in self._post[:end]:
            if isinstance(event, SmoothingStarted):
                turning = tuple(event.turning_points)
            elif isinstance(event, (SegmentChecked, PathNodeKept)):
                if event.pass_name != current_pass:
                    if current_pass == "forward":
                        forward = tuple(kept)
                    kept = []
                    current_pass = event.pass_name
                if isinstance(event, SegmentChecked):
                    checked = event
                else:
                    kept.append(event.point)
        assert checked is not None
        return SmoothingState(
            pass_name=checked.pass_name,
            anchor=checked.a,
            candidate=checked.b,
            safe=checked.safe,
            kept=tuple(kept),
            nearest_obstacle=checked.nearest_obstacle,
            distance=checked.distance,
            turning_points=turning,
            forward_path=forward,
        )

    # -- one cell as of t ------------------------------------------------------------------------
    @cached_property
    def _cell_index(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        # The node entries (opened, improved, expanded) sorted by cell, log order kept within
        # a cell: a cell's history is one binary search away.
        kinds = self.log.kind
        nodes = np.flatnonzero((kinds == OPENED) | (kinds == IMPROVED) | (kinds == EXPANDED))
        width = self.record.shape[1]
        keys = self.log.cell[nodes, 1].astype(np.int64) * width + self.log.cell[nodes, 0]
        order = np.argsort(keys, kind="stable")
        return keys[order], nodes[order]

    def _history(self, cell: Cell) -> npt.NDArray[np.int64]:
        height, width = self.record.shape
        x, y = int(cell[0]), int(cell[1])
        if not (0 <= x < width and 0 <= y < height):
            return np.zeros(0, dtype=np.int64)
        keys, positions = self._cell_index
        key = y * width + x
        lo = int(np.searchsorted(keys, key, side="left"))
        hi = int(np.searchsorted(keys, key, side="right"))
        return positions[lo:hi]

    def cell_at(self, cell: Cell, t: int) -> CellRecord | None:
        """The cell's values as of position ``t`` (None if not reached by then)."""
        t = self._clip(t)
        ts = min(t, self.search_steps)
        history = self._history(cell)
        # The state after ts steps holds every entry before the (ts+1)-th step's event.
        limit = int(self._step_pos[ts]) if ts < self.search_steps else len(self.log)
        history = history[history < limit]
        if history.shape[0] == 0:
            return None
        log = self.log
        last = int(history[-1])
        first = int(history[0])
        px, py = int(log.parent[last, 0]), int(log.parent[last, 1])
        closed = int(log.kind[last]) == EXPANDED
        return CellRecord(
            cell=(int(cell[0]), int(cell[1])),
            state="closed" if closed else "open",
            g=float(log.g[last]),
            h=float(log.h[last]),
            f=float(log.f[last]),
            parent=None if px < 0 else (px, py),
            expansion_index=int(log.index[last]) if closed else None,
            opened_at=int(self._step_of[first]) - 1,
        )

    # -- breakpoints -----------------------------------------------------------------------------
    def first_step_touching(self, cell: Cell, after: int = 0) -> int | None:
        """The first step after ``after`` that opens, improves or expands ``cell``."""
        steps = self._step_of[self._history(cell)]
        later = steps[steps > after]
        return int(later[0]) if later.shape[0] else None

    def first_step_with_f_at_least(self, f: float, after: int = 0) -> int | None:
        """The first search step after ``after`` that expands a node with ``f`` ≥ ``f``."""
        fs = self.log.f[self._step_pos]
        steps = np.arange(1, self.search_steps + 1)
        hits = np.flatnonzero((steps > after) & (fs >= f))
        return int(steps[hits[0]]) if hits.shape[0] else None

    @property
    def goal_step(self) -> int | None:
        """The step that expands G, or the first iteration with a tour to G; None if none."""
        kinds = self.log.kind[self._step_pos]
        if self.goal is not None:
            cells = self.log.cell[self._step_pos]
            hits = np.flatnonzero(
                (kinds == EXPANDED) & (cells[:, 0] == self.goal[0]) & (cells[:, 1] == self.goal[1])
            )
            if hits.shape[0]:
                return int(hits[0]) + 1
        for j, iteration in enumerate(self.log.iterations):
            if iteration.best_path:
                return int(np.flatnonzero(kinds == ANT)[j]) + 1
        return None

    @property
    def smoothing_step(self) -> int | None:
        """The first smoothing step, or None when the plan did not smooth."""
        return self.search_steps + 1 if self.smoothing_checks else None

    def states(self) -> Iterator[ReplayState]:
        """The state at every position 0..``steps``, in order."""
        for t in range(self.steps + 1):
            yield self.at(t)
