"""The viewer's model: a document, the plan for it, a cursor into its replay, and settings.

:class:`Session` is plain Python (it never imports viser), so tests drive it
directly and the panel's callbacks are one line each. It composes:

* the document (:class:`viewer.history.Document`): the map, S and G, undo/redo;
* the planner settings: algorithm, options, the "Compare with" run;
* the committed plan: its :class:`planner.replay.Replay` (the cursor moves in it) and
  the comparison result, for one snapshot of the document;
* the cursor into the replay, playback and breakpoints;
* display settings (:class:`viewer.settings.DisplaySettings`), plain data;
* one :class:`viewer.runner.Runner` for the long work.

Threading
---------
One session serves every browser tab. Short state changes take one
``threading.RLock``. Planning runs *outside* it: an edit is applied to the
document under the lock, the plan is computed without it (with a cancellation
token from the runner, which a newer request cancels), and the plan is
committed under the lock only if no newer change came meanwhile. So a slow plan
never freezes the other tabs' stepping, playback or rendering. An action either
completes or raises a :class:`~viewer.errors.SessionError` and leaves the state as
it was. Subscribers are called after the lock is released with a
:class:`~viewer.frame.Change` naming what changed; short messages for the user
(a restart at the end, a dropped breakpoint) go to notice subscribers.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

import planner
import planner.smoothing
from planner.grid import Cell, GridMap
from planner.replay import Replay
from planner.result import PlanResult
from viewer import breakpoints as bp
from viewer import mapio, planning
from viewer.errors import EditRefused, InvalidAction, MapRejected, OptionRefused, SessionError
from viewer.frame import CellInfo
from viewer.history import EDIT_MODES, MAX_BRUSH, Document, Snapshot, brush_cells, opened
from viewer.playback import Flags, Playback
from viewer.runner import Cancelled, Runner, Token
from viewer.settings import DisplaySettings
from viewer.state import SessionState

log = logging.getLogger(__name__)

DEFAULT_MAP = "paper-exp1"
"""The map a session opens when given none (the paper's experiment 1)."""

DEFAULT_ALGORITHM = "ia-star"
"""The algorithm a session plans with when given none."""

TRACE_DELAY = 0.3
"""Seconds a long path's smoothing steps wait for edits to pause before they are replayed."""


class Session(SessionState):
    """The viewer's model: a map, S and G, a plan, a cursor into its replay, undo and redo.

    Parameters
    ----------
    map : str or path-like, optional
        A built-in map name (``maps.library_names()``) or a map file; it joins the
        Map list. Defaults to :data:`DEFAULT_MAP`, with its own start and goal.
    algorithm : str, optional
        The algorithm to plan with (a key of ``planner.ALGORITHMS``).
    grid : GridMap, optional
        Open this grid instead of ``map`` (with ``start`` and ``goal``).
    start, goal : Cell, optional
        Override the map's start and goal.

    Raises
    ------
    MapRejected
        The map cannot be opened.
    EditRefused
        ``start`` or ``goal`` is off the map or on an obstacle.

    Examples
    --------
    >>> from planner.grid import GridMap
    >>> session = Session(grid=GridMap([[0, 0, 0], [0, 1, 0], [0, 0, 0]]),
    ...                   start=(0, 0), goal=(2, 2))
    >>> session.result.success
    True
    >>> session.reset(); session.cursor
    0
    >>> session.step(); session.frame().expanded
    1
    """

    def __init__(
        self,
        map: str | Path | None = None,
        *,
        algorithm: str = DEFAULT_ALGORITHM,
        grid: GridMap | None = None,
        start: Cell | None = None,
        goal: Cell | None = None,
    ) -> None:
        super().__init__()
        self._version = 0
        self._history_pending = False
        if algorithm not in planner.ALGORITHMS:
            raise OptionRefused(planning.unknown_algorithm(algorithm))
        self._algorithm = algorithm
        self._given: dict[str, dict[str, Any]] = {}
        self._compare: str | None = None
        self._compare_given: dict[str, dict[str, Any]] = {}
        self._edit_mode = "inspect"
        self._brush = 1
        self._display = DisplaySettings()
        self._playback = Playback()
        self._inspected_cell: Cell | None = None
        self._source_label: str | None = None
        self._runner = Runner()
        self._maps = mapio.MapTable(map if grid is None else None)
        if grid is not None:
            loaded = mapio.in_memory(grid)
        else:
            loaded = mapio.open_source(map if map is not None else DEFAULT_MAP)
        self._doc = Document(opened(loaded, start, goal))
        self._plan = planning.compute(
            None, self._doc.snapshot, algorithm, {}, None, None, MapRejected
        )
        self._playback.cursor = self._plan.replay.steps
        self._submit_trace()

    # -- maps -------------------------------------------------------------------------------
    def load_map(self, name: str) -> None:
        """Open a map of the Map list (:attr:`map_names`) with its own S and G (one undo step).

        Raises
        ------
        MapRejected
            The name is not in the list, or the map cannot be opened.
        """
        self.open_map(mapio.MapTable.source(self._maps, name))

    def open_map(self, source: str | Path) -> None:
        """Open a built-in map or a map file (from Python; the panel uses :meth:`load_map`)."""
        loaded = mapio.open_source(source)
        self._edit_to(lambda: opened(loaded), f"load {loaded.name}", MapRejected)

    def load_upload(self, filename: str, content: bytes) -> None:
        """Open an uploaded map file (any format ``maps.load`` reads), one undo step.

        Raises
        ------
        MapRejected
            Too large a file or map, or not a map.
        """
        loaded = mapio.read_upload(filename, content)
        self._edit_to(lambda: opened(loaded), f"upload {loaded.source}", MapRejected)

    def export_map(self, fmt: str) -> tuple[str, bytes]:
        """The current map (with edits) as ``(filename, bytes)`` (see :func:`mapio.download`).

        Raises
        ------
        InvalidAction
            ``maps.save`` cannot write that format as one file.
        """
        with self._lock:
            snapshot = self._doc.snapshot
        return mapio.download(snapshot.loaded, snapshot.grid, snapshot.start, snapshot.goal, fmt)

    def random_map(self, width: int, height: int, density: float, seed: int = 0) -> None:
        """Replace the map by a seeded random one with a random free S and G (one undo step).

        Raises
        ------
        MapRejected
            A size, density or seed out of range, or no two free cells.
        """
        loaded = mapio.random_map(width, height, density, seed)
        self._edit_to(lambda: opened(loaded), f"random {loaded.name}", MapRejected)

    def clear_obstacles(self) -> None:
        """Remove every obstacle and inflated cell (one undo step)."""
        self._edit_to(self._doc.cleared, "clear obstacles", EditRefused)

    # -- edits --------------------------------------------------------------------------------
    def undo(self) -> None:
        """Revert the last edit (paint stroke, marker move, clear, map load).

        Raises
        ------
        HistoryEmpty
            Nothing to undo.
        """
        self._history_step(self._doc.undo, self._doc.redo)

    def redo(self) -> None:
        """Re-apply the last undone edit.

        Raises
        ------
        HistoryEmpty
            Nothing to redo.
        """
        self._history_step(self._doc.redo, self._doc.undo)

    def set_edit_mode(self, mode: str) -> None:
        """Choose what clicking a cell does: one of :data:`~viewer.history.EDIT_MODES`."""
        with self._acting():
            if mode not in EDIT_MODES:
                raise InvalidAction(
                    f"Unknown edit mode {mode!r}; choose one of {', '.join(EDIT_MODES)}."
                )
            if mode != self._edit_mode:
                self._end_stroke()
                self._edit_mode = mode
                self._changed(mode=True)

    def set_brush(self, size: int) -> None:
        """Set the brush to a ``size``×``size`` square of cells (1..:data:`MAX_BRUSH`)."""
        with self._acting():
            if isinstance(size, bool) or not isinstance(size, (int, np.integer, float)):
                raise InvalidAction(f"Brush size must be a whole number of cells; got {size!r}.")
            if float(size) != int(size) or not 1 <= int(size) <= MAX_BRUSH:
                raise InvalidAction(
                    f"Brush size {size!r} is out of range; pick a whole number 1..{MAX_BRUSH}."
                )
            if int(size) != self._brush:
                self._brush = int(size)
                self._changed(mode=True)

    def brush_cells(self, cell: Cell) -> list[Cell]:
        """The cells a brush stroke at ``cell`` covers (clipped to the map)."""
        return brush_cells(self._doc.cell_on_map(cell, "cell"), self._brush, self._doc.grid)

    def click_cell(self, cell: Cell) -> None:
        """Act on ``cell`` by the edit mode: paint or erase a brush square, move S or G, inspect.

        In "inspect" mode a pending "Pause at cell" (:meth:`arm_cell_breakpoint`)
        takes the clicked cell.

        Raises
        ------
        EditRefused
            Off the map, or S/G on an obstacle, or an obstacle on S/G.
        """
        with self._lock:
            cell = self._doc.cell_on_map(cell, "clicked cell")
            mode = self._edit_mode
        if mode == "inspect":
            with self._acting():
                if self._playback.arming:
                    bp.make("cell", cell, self._doc.grid)  # refused before anything changes
                self.inspect(cell)
                if self._playback.arming:
                    self.set_breakpoint("cell", cell)  # and the arming ends
        elif mode in ("add", "erase"):
            self.paint(self.brush_cells(cell), blocked=(mode == "add"))
        elif mode == "start":
            self.set_start(cell)
        else:
            self.set_goal(cell)

    def arm_cell_breakpoint(self) -> None:
        """Make the next cell clicked in "inspect" mode a cell breakpoint ("Pause at cell")."""
        with self._acting():
            self._playback.arming = True
            self._changed(breakpoints=True)

    def begin_stroke(self) -> None:
        """Start a drag stroke: every :meth:`paint` until :meth:`end_stroke` is one undo step."""
        with self._acting():
            self._end_stroke()
            self._doc.begin_stroke()

    def end_stroke(self) -> None:
        """End the drag stroke begun by :meth:`begin_stroke` (records its undo step)."""
        with self._acting():
            self._end_stroke()

    def _end_stroke(self) -> None:
        if self._doc.end_stroke():
            self._changed(history=True)

    def paint(self, cells: Iterable[Cell], blocked: bool = True) -> None:
        """Make ``cells`` obstacles (``blocked=True``) or free; one undo step outside a stroke.

        Raises
        ------
        EditRefused
            No cell is on the map, or an obstacle would cover S or G.
        """
        wanted = list(cells)
        verb = "add" if blocked else "erase"
        self._edit_to(
            lambda: self._doc.paint(wanted, blocked), f"{verb} {len(wanted)} cell(s)", EditRefused
        )

    def set_start(self, cell: Cell) -> None:
        """Move S to ``cell`` (one undo step); refused off the map or on a blocked cell."""
        self._edit_to(lambda: self._doc.moved("start", cell), f"start to {cell}", EditRefused)

    def set_goal(self, cell: Cell) -> None:
        """Move G to ``cell`` (one undo step); refused off the map or on a blocked cell."""
        self._edit_to(lambda: self._doc.moved("goal", cell), f"goal to {cell}", EditRefused)

    # -- planner settings -----------------------------------------------------------------------
    def set_algorithm(self, name: str) -> None:
        """Plan with algorithm ``name`` (options set before for it are kept).

        Raises
        ------
        OptionRefused
            No algorithm of that name.
        """
        with self._acting():
            if name not in planner.ALGORITHMS:
                raise OptionRefused(planning.unknown_algorithm(name))
            if name == self._algorithm:
                return
            before = self._algorithm
            self._algorithm = name

            def revert() -> None:
                self._algorithm = before

            request = self._request(revert, OptionRefused)
        self._fulfil(request)

    def set_option(self, name: str, value: Any) -> None:
        """Set option ``name`` of the current algorithm, checked by its ``ParamInfo``.

        Raises
        ------
        OptionRefused
            No such option, a wrong type, out of range, or ``D`` not above r (Eq. 13).
        """
        with self._acting():
            given = planning.checked_option(
                self._algorithm, self._given, name, value, self._doc.grid
            )
            if given is None:
                return
            before = self._given.get(self._algorithm)
            algorithm = self._algorithm
            self._given[algorithm] = given

            def revert() -> None:
                self._given[algorithm] = before if before is not None else {}

            request = self._request(revert, OptionRefused)
        self._fulfil(request)

    def set_compare(self, algorithm: str | None, **options: Any) -> None:
        """Show ``algorithm``'s run on the same query beside the current one (None: hide it).

        ``options`` are that algorithm's, checked by its ``ParamInfo``; they are
        remembered per algorithm, like the main algorithm's.

        Raises
        ------
        OptionRefused
            An unknown algorithm or option, or a value out of range.
        """
        with self._acting():
            if algorithm is not None and algorithm not in planner.ALGORITHMS:
                raise OptionRefused(planning.unknown_algorithm(algorithm))
            before = (self._compare, dict(self._compare_given))
            if algorithm is not None:
                given = dict(self._compare_given.get(algorithm, {}))
                for name, value in options.items():
                    checked = planning.checked_option(
                        algorithm, {algorithm: given}, name, value, self.grid
                    )
                    given = checked if checked is not None else given
                self._compare_given[algorithm] = given
            elif options:
                raise OptionRefused("Options need an algorithm to compare with; got none.")
            if (algorithm, dict(self._compare_given)) == before:
                return
            self._compare = algorithm

            def revert() -> None:
                self._compare, self._compare_given = before

            request = self._request(revert, OptionRefused)
        self._fulfil(request)

    def show_result(
        self,
        grid: GridMap,
        start: Cell,
        goal: Cell,
        result: PlanResult,
        *,
        source_label: str,
    ) -> None:
        """Show an already computed plan and its replay, without planning (one undo step).

        A later edit replans with ``result.algorithm`` when it is registered,
        otherwise with IA*; a notice says which.

        Raises
        ------
        MapRejected
            The grid is too large for the viewer, or S/G are not free on it.
        """
        plan = planning.recorded(grid, start, goal, result, str(source_label), DEFAULT_ALGORITHM)
        with self._acting():
            self._end_stroke()
            self._doc.apply(plan.snapshot, f"open {source_label}")
            self._version += 1
            self._algorithm = plan.algorithm
            self._given[plan.algorithm] = plan.given
            if self._plan.snapshot.grid is grid:
                plan = dataclasses.replace(plan, compare=self._plan.compare)
            self._install(plan, history=True)
            self._source_label = str(source_label)
            how = f"with {plan.algorithm}"
            if plan.algorithm != result.algorithm:
                how = f"with {plan.algorithm} ({result.algorithm!r} is not registered)"
            self._notice("Showing a recorded plan", f"{source_label}: an edit replans {how}.")

    # -- breakpoints ------------------------------------------------------------------------------
    def add_breakpoint(self, kind: str, value: object = None) -> None:
        """Pause playback and "Run to end" at ``kind``: ``"cell"`` (value ``(x, y)`` or
        ``"x, y"``), ``"goal"``, ``"smoothing"`` or ``"f"`` (value: the f threshold).

        Raises
        ------
        InvalidAction
            An unknown kind, or a value that does not fit it.
        """
        with self._acting():
            self._moved(self._playback.set_breakpoints(bp.make(kind, value, self._doc.grid)))

    def set_breakpoint(self, kind: str, value: object = None, *, on: bool = True) -> None:
        """Make ``kind``'s breakpoint the one given (``on=False``: remove that kind's)."""
        with self._acting():
            new = bp.make(kind, value, self._doc.grid) if on else None
            self._moved(self._playback.set_breakpoints(new, replacing=kind))

    def clear_breakpoints(self) -> None:
        """Remove every breakpoint."""
        with self._acting():
            self._moved(self._playback.set_breakpoints(None, replacing=None))

    # -- playback -------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Move the cursor ``n`` steps (negative: back). A step forward at the end starts again
        from step 0 and takes one step (a notice says so)."""
        with self._acting():
            if not isinstance(n, bool) and isinstance(n, int) and n > 0:
                self._complete(self.cursor + n > self.search_steps)
            self._moved(self._playback.step(self.replay, n))
            if self._playback.restarted:
                self._notice("Replay restarted", "The replay was at its end: stepping from 0.")

    def step_back(self, n: int = 1) -> None:
        """Move the cursor ``n`` steps back."""
        self.step(-n)

    def run_to_end(self) -> None:
        """Move the cursor to the end, or to the first breakpoint hit before it."""
        with self._acting():
            self._complete(True)
            self._moved(self._playback.run_to_end(self.replay))

    def reset(self) -> None:
        """Move the cursor to 0 (nothing expanded yet) and stop playback."""
        with self._acting():
            self._moved(self._playback.reset(self.replay))

    def seek(self, t: int) -> None:
        """Move the cursor to ``t`` (the timeline slider); no search is re-run.

        Raises
        ------
        InvalidAction
            ``t`` is not a whole number in ``0..timeline_length``.
        """
        with self._acting():
            self._moved(self._playback.seek(self.replay, t))

    def play(self) -> None:
        """Start playback (from 0 when the cursor is at the end)."""
        with self._acting():
            self._moved(self._playback.play(self.replay))

    def pause(self) -> None:
        """Stop playback where it is."""
        with self._acting():
            self._moved(self._playback.pause())

    def set_speed(self, speed: float | None) -> None:
        """Playback speed in steps per second; None plays as fast as possible."""
        with self._acting():
            self._moved(self._playback.set_speed(speed))

    def tick(self, dt: float) -> bool:
        """Advance playback by ``speed · dt``; True if the cursor moved or playback stopped."""
        with self._acting():
            self._complete(self.cursor >= self.search_steps)
            flags = self._playback.tick(self.replay, dt)
            self._moved(flags)
            return "cursor" in flags

    def _moved(self, flags: Flags) -> None:
        if flags:
            if "inspect" in flags and self._inspected_cell is None:
                flags = flags - {"inspect"}
            self._changed(**dict.fromkeys(flags, True))

    def set_display(self, **settings: Any) -> None:
        """Change how the plan is drawn (``colour_by``, ``safety_band``, ``footprint``, ``follow``;
        see :class:`~viewer.settings.DisplaySettings`); never undoable, never replans.

        Raises
        ------
        InvalidAction
            An unknown setting or a value that does not fit it.
        """
        with self._acting():
            unknown = set(settings) - {"colour_by", "safety_band", "footprint", "follow"}
            if unknown:
                raise InvalidAction(f"Unknown display setting(s) {', '.join(sorted(unknown))}.")
            new = self._display.updated(**settings)
            if new != self._display:
                self._display = new
                self._changed(display=True)

    # -- inspect and the frame ------------------------------------------------------------------
    def inspect(self, cell: Cell | None) -> CellInfo | None:
        """Select ``cell`` for inspection (None clears it) and return its info as of the cursor."""
        with self._acting():
            if cell is None:
                if self._inspected_cell is not None:
                    self._inspected_cell = None
                    self._changed(inspect=True)
                return None
            cell = self._doc.cell_on_map(cell, "inspected cell")
            if cell != self._inspected_cell:
                self._inspected_cell = cell
                self._changed(inspect=True)
            return self.cell_info(cell)

    # -- planning ---------------------------------------------------------------------------------
    def _edit_to(
        self, propose: Callable[[], Snapshot | None], label: str, refusal: type[SessionError]
    ) -> None:
        with self._acting():
            snapshot = propose()
            if snapshot is None:
                return
            in_stroke = self._doc.in_stroke
            revert = self._doc.apply(snapshot, label)
            request = self._request(revert, refusal)
            self._history_pending = self._history_pending or not in_stroke
        self._fulfil(request)

    def _history_step(self, pop: Callable[[], Snapshot], back: Callable[[], Snapshot]) -> None:
        with self._acting():
            self._end_stroke()
            pop()

            def revert() -> None:
                back()

            request = self._request(revert, EditRefused)
            self._history_pending = True
        self._fulfil(request)

    def _request(self, revert: Callable[[], None], refusal: type[SessionError]) -> planning.Request:
        self._version += 1
        compare = None
        if self._compare is not None:
            compare = (self._compare, dict(self._compare_given.get(self._compare, {})))
        return planning.Request(
            self._version,
            self._doc.snapshot,
            self._algorithm,
            planning.fit(self._given.get(self._algorithm, {}), self._doc.grid),
            compare,
            revert,
            refusal,
            self._runner.token("plan"),
        )

    def _fulfil(self, request: planning.Request) -> None:
        """Plan ``request`` without the lock, then commit it unless a newer change came."""
        try:
            plan = planning.compute(
                self._plan,
                request.snapshot,
                request.algorithm,
                request.given,
                request.compare,
                request.token,
                request.refusal,
            )
        except Cancelled:
            return
        except SessionError:
            with self._acting():
                if request.version == self._version:
                    request.revert()
                    self._version += 1
                    self._changed(history=True, options=True)
            raise
        with self._acting():
            if request.version == self._version:
                self._source_label = None
                self._install(plan)

    def _install(self, plan: planning.Plan, *, history: bool = False) -> None:
        """Make ``plan`` the shown one (under the lock)."""
        history = history or self._history_pending
        self._history_pending = False
        old = self._plan
        at_end = self._playback.cursor >= old.replay.steps
        self._plan = plan
        steps = plan.replay.steps
        self._playback.cursor = steps if at_end else min(self._playback.cursor, steps)
        if self._playback.cursor >= steps:
            self._playback.playing = False
        kept, dropped = bp.still_valid(self._playback.breakpoints, plan.snapshot.grid)
        if dropped:
            self._playback.breakpoints = kept
            names = ", ".join(b.label for b in dropped)
            self._notice("Breakpoint dropped", f"{names}: the map change removed or blocked it.")
        self._changed(
            map=old.snapshot.grid is not plan.snapshot.grid,
            markers=(old.snapshot.start, old.snapshot.goal)
            != (plan.snapshot.start, plan.snapshot.goal),
            search=plan.replay is not old.replay,
            cursor=True,
            compare=plan.compare is not old.compare,
            inspect=True,
            options=True,
            history=history,
            breakpoints=bool(dropped),
        )
        self._submit_trace()

    # -- the background trace ---------------------------------------------------------------------
    def _submit_trace(self) -> None:
        plan = self._plan
        if plan.complete:
            return

        def work(token: Token) -> None:
            # Wait until edits pause: a drag stroke replans many times a second, and this
            # Python work would only compete with drawing the plans it is about to replace.
            if token.wait(TRACE_DELAY):
                return
            replay = planning.complete_replay(plan.replay.result, token)  # Cancelled: dropped
            with self._acting():
                if not token.cancelled and self._plan is plan:
                    self._grow(plan, replay)

        self._runner.submit("trace", work)

    def _complete(self, needed: bool) -> None:
        """Add the smoothing steps now (under the lock) when the cursor needs them first."""
        plan = self._plan
        if needed and not plan.complete:
            self._grow(plan, planning.complete_replay(plan.replay.result), follow_end=False)

    def _grow(self, plan: planning.Plan, replay: Replay, *, follow_end: bool = True) -> None:
        at_end = self._playback.cursor >= plan.replay.steps
        self._plan = dataclasses.replace(plan, replay=replay, complete=True)
        if at_end and follow_end:
            self._playback.cursor = replay.steps
        self._changed(timeline=True, cursor=True)

    def wait_idle(self, timeout: float | None = 10.0) -> bool:
        """Wait until the background trace (if any) is installed; True if it was.

        Do not call this while holding :attr:`lock`: the runner needs the lock to install.
        """
        return self._runner.wait_idle(timeout)

    def close(self) -> None:
        """Stop the runner's threads (the session stays usable; traces then run on demand)."""
        self._runner.close()


__all__ = ["DEFAULT_MAP", "Session"]
