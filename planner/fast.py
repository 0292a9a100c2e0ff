"""Python wrappers over the compiled kernels of :mod:`planner.kernel`.

``planner.plan(..., engine="kernel")`` calls these. Each wrapper takes cells
checked by :mod:`planner.query` (or checks them there), hands the kernel the
map's cached tables (``GridMap.padded_free``, ``GridMap.blocked_sat``) and a
reused per-thread scratch, and turns the kernel's arrays back into the
planner's types: a :class:`KernelSearch` whose sparse
:class:`~planner.record.SearchRecord` and :class:`~planner.log.EventLog`
equal those the reference generator gives on the same query, entry for entry
(``g``, ``h`` and ``f`` too, since the kernel does the same float operations
in the same order).

Compilation is cached on disk (``cache=True``); :func:`warm_up` compiles (or
loads) every kernel once per process and says how long that took, so callers
can report compile time apart from query time.

References
----------
Processes 2024, 12(5), 855, §2.2, §3.2–3.5. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import math
import mmap
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from planner import kernel as _k
from planner.cancel import CANCELLED, CancelFlag, PlanCancelled
from planner.clearance import min_clearance
from planner.errors import InvalidParameter
from planner.events import SearchStatus
from planner.grid import Cell, GridMap, Point
from planner.log import EventLog
from planner.query import check_endpoint, check_max_expansions
from planner.record import SearchRecord
from planner.smoothing import resolve_safety_distance
from planner.theta_star import ALGORITHM as THETA_STAR
from planner.theta_star import CLEARANCE_PARAM

HEURISTIC_CODES: dict[str, int] = {
    "zero": _k.H_ZERO,
    "euclidean": _k.H_EUCLIDEAN,
    "manhattan": _k.H_MANHATTAN,
    "chebyshev": _k.H_CHEBYSHEV,
    "octile": _k.H_OCTILE,
}
"""The built-in heuristics the kernel knows, by name (a callable needs the generator)."""

_STATUS = {
    _k.ST_FOUND: SearchStatus.FOUND,
    _k.ST_NO_PATH: SearchStatus.NO_PATH,
    _k.ST_STOPPED: SearchStatus.STOPPED,
}

_NOT_CANCELLED = np.zeros(1, dtype=np.uint8)
"""The cancel flag of a search nobody can cancel (never set)."""

# A 1×1 stand-in for the per-node weight array when w is one float: the kernel
# always takes an array, so it compiles once for both cases.
_NO_WEIGHT_GRID = np.zeros((1, 1), dtype=np.float64)
_NO_WEIGHT_GRID.setflags(write=False)

MAX_KERNEL_CELLS = 2**31
"""The kernel indexes cells and parents with int32: maps must have fewer cells."""

_NO_SAT = np.zeros(0, dtype=np.int32)
_NO_SAT.setflags(write=False)


@dataclass(frozen=True)
class KernelSearch:
    """What a compiled grid search returns.

    Attributes
    ----------
    status : SearchStatus
        FOUND, NO_PATH or STOPPED.
    raw_path : tuple of Cell
        The grid path S..G from parent links; empty unless FOUND.
    expanded : int
        Nodes closed (the paper's search space).
    generated : int
        Distinct nodes ever put in OPEN (S included).
    record : SearchRecord or None
        The touched cells, equal to ``SearchRecord.from_events`` of the
        generator; None without ``want_record``.
    log : EventLog or None
        The ordered events, equal to ``EventLog.from_events`` of the
        generator; None without ``want_log``.
    centres : ndarray of float64, shape (len(raw_path), 2)
        The centres of ``raw_path``'s cells in metres: bit for bit
        ``GridMap.cell_center`` of each cell, computed in one numpy pass.
    """

    status: SearchStatus
    raw_path: tuple[Cell, ...]
    expanded: int
    generated: int
    record: SearchRecord | None
    log: EventLog | None = None
    centres: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))


class _Scratch(threading.local):
    """One per-cell scratch (``kernel.Work``) per thread, reused by every call on that thread."""

    def __init__(self) -> None:
        self.work: _k.Work | None = None


_SCRATCH = _Scratch()


def _lazy_zeros(cells: int, dtype: type[np.generic]) -> npt.NDArray[Any]:
    """A zeroed array whose pages the kernel maps only as it writes them.

    An anonymous mmap: the system hands out zero pages on first touch, in 4 KiB
    pages (numpy's own large arrays ask for 2 MiB huge pages, so one touched cell
    would map 2 MiB of scratch), so a search on a huge map costs the pages it writes.
    """
    size = max(1, cells * np.dtype(dtype).itemsize)
    return np.frombuffer(mmap.mmap(-1, size), dtype=dtype, count=cells)


def _take_work(cells: int) -> _k.Work:
    # Taken out while in use: should a call fail half-way, its scratch (maybe not
    # reset) is dropped and the next call makes one.
    work = _SCRATCH.work
    _SCRATCH.work = None
    if work is None or work.state.shape[0] != cells:
        work = _k.Work(
            g=_lazy_zeros(cells, np.float64),
            parent=_lazy_zeros(cells, np.int32),
            state=_lazy_zeros(cells, np.uint8),
            entry=_lazy_zeros(cells, np.int32),
            heap_pos=_lazy_zeros(cells, np.int64),
        )
    return work


def _heuristic_code(heuristic: object) -> int:
    if not isinstance(heuristic, str) or heuristic not in HEURISTIC_CODES:
        raise InvalidParameter(
            f"the kernel takes heuristic in {', '.join(HEURISTIC_CODES)}; got {heuristic!r}. "
            "A callable heuristic runs on the reference engine (engine='reference')."
        )
    return HEURISTIC_CODES[heuristic]


def _weight_args(
    grid: GridMap, weight: float | npt.NDArray[np.float64]
) -> tuple[float, npt.NDArray[np.float64], int]:
    if isinstance(weight, np.ndarray):
        if weight.shape != grid.shape:
            raise InvalidParameter(
                f"the per-node weight array has shape {weight.shape}; it must match the "
                f"map's (height, width) = {grid.shape}."
            )
        if not np.isfinite(weight).all():
            raise InvalidParameter(
                "the per-node weight array holds non-finite values; every w must be finite."
            )
        view = np.ascontiguousarray(weight, dtype=np.float64).view()
        view.setflags(write=False)
        return 1.0, view, _k.F_WEIGHT_GRID
    if isinstance(weight, bool) or not isinstance(weight, (int, float, np.floating, np.integer)):
        raise InvalidParameter(f"weight must be a number or an (H, W) array; got {weight!r}.")
    value = float(weight)
    if not math.isfinite(value) or value < 0:
        raise InvalidParameter(f"weight={value!r} must be finite and ≥ 0.")
    return value, _NO_WEIGHT_GRID, 0


def _cells(flat: npt.NDArray[np.int64], width: int) -> tuple[Cell, ...]:
    # tolist() gives Python ints in one call, far faster than a loop over numpy scalars.
    return tuple(zip((flat % width).tolist(), (flat // width).tolist(), strict=True))


def _centres(flat: npt.NDArray[np.int64], width: int, resolution: float) -> npt.NDArray[np.float64]:
    # The same float operations as GridMap.cell_center: int -> float, + 0.5, * res.
    centres = np.empty((flat.shape[0], 2))
    centres[:, 0] = flat % width
    centres[:, 1] = flat // width
    centres += 0.5
    centres *= resolution
    return centres


def _record(out: _k.SearchOut, grid: GridMap) -> SearchRecord:
    return SearchRecord(
        shape=grid.shape,
        cell_array=out.touched,
        state=out.state,
        g=out.g,
        h=out.h,
        f=out.f,
        parent=out.parent,
        expansion_index=out.expansion_index,
        opened_at=out.opened_at,
        expansion_order=out.order,
    )


def _log(out: _k.SearchOut, grid: GridMap) -> EventLog:
    return EventLog(
        kind=out.ev_kind,
        cell=out.ev_node,
        parent=out.ev_parent,
        g=out.ev_g,
        h=out.ev_h,
        f=out.ev_f,
        old_g=out.ev_old_g,
        index=out.ev_index,
        open_size=out.ev_open,
    )


def _search(
    grid: GridMap,
    start: object,
    goal: object,
    *,
    heuristic: str,
    weight: float | npt.NDArray[np.float64],
    corner_cutting: bool,
    max_expansions: object,
    want_record: bool,
    want_log: bool,
    theta: bool,
    clearance: float = 0.0,
    cancel: CancelFlag | None = None,
) -> KernelSearch:
    sx, sy = check_endpoint(grid, start, "start")
    gx, gy = check_endpoint(grid, goal, "goal")
    code = _heuristic_code(heuristic)
    w, w_grid, flags = _weight_args(grid, weight)
    limit = check_max_expansions(max_expansions)
    flags |= _k.F_CORNER_CUTTING if corner_cutting else 0
    flags |= _k.F_RECORD if want_record else 0
    flags |= _k.F_LOG if want_log else 0
    flags |= _k.F_THETA if theta else 0
    query = _k.KernelQuery(
        width=grid.width,
        height=grid.height,
        sx=sx,
        sy=sy,
        gx=gx,
        gy=gy,
        res=float(grid.resolution),
        hcode=code,
        weight=w,
        max_expansions=-1 if limit is None else limit,
        flags=flags,
        clearance=float(clearance),
        cancel=_NOT_CANCELLED if cancel is None else cancel.array,
    )
    cells = grid.width * grid.height
    if cells >= MAX_KERNEL_CELLS:
        raise InvalidParameter(
            f"the compiled kernel takes maps of fewer than {MAX_KERNEL_CELLS} cells; this one "
            f"has {grid.width}×{grid.height} = {cells}. Crop or downsample the map."
        )
    work = _take_work(cells)
    sat = grid.blocked_sat.reshape(-1) if theta else _NO_SAT
    out = _k.best_first(grid.padded_free, sat, grid.blocked, work, w_grid, query)
    _SCRATCH.work = work  # the kernel left it clean
    if out.status == _k.ST_CANCELLED:
        raise PlanCancelled(CANCELLED)
    return KernelSearch(
        status=_STATUS[int(out.status)],
        raw_path=_cells(out.path, grid.width),
        expanded=int(out.expanded),
        generated=int(out.generated),
        record=_record(out, grid) if want_record else None,
        log=_log(out, grid) if want_log else None,
        centres=_centres(out.path, grid.width, grid.resolution),
    )


def kernel_best_first(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str,
    weight: float | npt.NDArray[np.float64],
    corner_cutting: bool,
    max_expansions: int | None,
    want_record: bool,
    want_log: bool = False,
    cancel: CancelFlag | None = None,
) -> KernelSearch:
    """Dijkstra, A* or IA*, compiled: the generator's search, same result.

    Parameters
    ----------
    grid : GridMap
        The map; blocked cells (obstacles and inflation) cannot be entered.
    start, goal : Cell
        ``(x, y)`` cells on the map and free (checked by ``planner.query``).
    heuristic : {"zero", "euclidean", "manhattan", "chebyshev", "octile"}
        The heuristic in metres (``"zero"`` is Dijkstra).
    weight : float or ndarray of float64, shape (H, W)
        ``w`` of Eq. 9 (``1 − ln P``, computed in Python), or the per-node
        array of ``planner.obstacle_rate`` (read at the child's cell).
    corner_cutting : bool
        True: a diagonal needs only its target free (the paper's traditional
        A*). False: both cardinal cells beside it too (Fig. 7).
    max_expansions : int or None
        Stop (STOPPED) once this many nodes were expanded.
    want_record : bool
        Build the sparse :class:`SearchRecord`.
    want_log : bool, optional
        Build the :class:`EventLog`.
    cancel : CancelFlag, optional
        Read every ``planner.kernel.CANCEL_EVERY`` expansions; once set, the search stops.

    Returns
    -------
    KernelSearch
        Status, raw path, counts and (optionally) the record and the log.

    Raises
    ------
    PlanCancelled
        ``cancel`` was set during the search.
    StartOutOfBounds, GoalOutOfBounds, StartBlocked, GoalBlocked
        A cell is off the map or blocked.
    InvalidParameter
        An unknown heuristic name (or a callable), a weight array of the wrong
        shape or with non-finite values, a negative weight, a ``max_expansions``
        out of its declared bounds.

    Examples
    --------
    >>> grid = GridMap([[False, False, False], [False, True, False], [False, False, False]])
    >>> found = kernel_best_first(grid, (0, 0), (2, 2), heuristic="euclidean", weight=1.0,
    ...                           corner_cutting=False, max_expansions=None, want_record=False)
    >>> found.status.value, len(found.raw_path)
    ('found', 5)
    """
    return _search(
        grid,
        start,
        goal,
        heuristic=heuristic,
        weight=weight,
        corner_cutting=corner_cutting,
        max_expansions=max_expansions,
        want_record=want_record,
        want_log=want_log,
        theta=False,
        cancel=cancel,
    )


def kernel_theta_star(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str,
    max_expansions: int | None,
    want_record: bool,
    want_log: bool = False,
    clearance: float = 0.0,
    cancel: CancelFlag | None = None,
) -> KernelSearch:
    """Theta* (Nash et al., AAAI 2007), compiled: ``planner.theta_star`` with the same result.

    The shared loop of :func:`kernel_best_first` with the "Theta* modification"
    (path 2 through the expanded cell's parent when it sees the child, by the
    exact integer line of sight), no corner cutting and ``w = 1``. ``raw_path``
    holds the any-angle path's vertex cells; consecutive vertices need not be
    neighbours. The log also holds the line-of-sight tests.

    With ``clearance > 0`` (metres) the parent sees the child only if the
    segment between their centres also keeps more than ``clearance`` from
    every obstacle centre and every centre of the ring outside the map: the
    smoothing's safety rule (``planner.kernel.segment_safe``, whose decision
    is ``SegmentChecker.clearance``'s), as in ``planner.theta_star``.

    Raises
    ------
    InvalidParameter
        Besides :func:`kernel_best_first`'s (``PlanCancelled`` included): ``clearance``
        outside its declared bounds (``planner.theta_star.CLEARANCE_PARAM``).

    Examples
    --------
    >>> grid = GridMap([[False] * 6] * 4)
    >>> kernel_theta_star(grid, (0, 0), (5, 3), heuristic="euclidean", max_expansions=None,
    ...                   want_record=False).raw_path
    ((0, 0), (5, 3))
    >>> occupancy = np.zeros((5, 7), dtype=bool)
    >>> occupancy[2, 3] = True  # one obstacle cell, (3, 2)
    >>> for clearance in (0.0, 0.8):
    ...     print(kernel_theta_star(GridMap(occupancy), (0, 0), (6, 4), heuristic="euclidean",
    ...                             max_expansions=None, want_record=False,
    ...                             clearance=clearance).raw_path)
    ((0, 0), (5, 2), (6, 4))
    ((0, 0), (4, 1), (6, 4))
    """
    return _search(
        grid,
        start,
        goal,
        heuristic=heuristic,
        weight=1.0,
        corner_cutting=False,
        max_expansions=max_expansions,
        want_record=want_record,
        want_log=want_log,
        theta=True,
        clearance=CLEARANCE_PARAM.check(clearance, THETA_STAR),
        cancel=cancel,
    )


def kernel_smooth(
    grid: GridMap, raw_path: tuple[Cell, ...], k: float, D: float | None
) -> tuple[Point, ...]:
    """Bidirectional smoothing (§3.4), compiled: the path ``planner.smoothing.smooth_path`` returns.

    Same candidates (every ``k`` cells along each segment, then its end),
    same safety rule (every blocked cell centre and every centre of the ring
    just outside the map farther than ``D`` from the segment, with the
    reference's exact distance expression), same fallback. Each segment test
    only visits the cells that can lie within ``D`` of it, O(length · D).

    Parameters
    ----------
    grid : GridMap
        The map the path was planned on.
    raw_path : tuple of Cell
        The grid path S..G (at least one cell).
    k : float
        Candidate step in cells (> 0; the paper: 1).
    D : float or None
        Safety distance in metres (> ``res/√2``, Eq. 13); None means ``0.8 × res``.

    Returns
    -------
    tuple of Point
        The smoothed path S..G in metres.

    Raises
    ------
    InvalidParameter
        ``k ≤ 0``, ``D ≤ r``, or an empty path.

    Examples
    --------
    >>> grid = GridMap([[False] * 4] * 3)
    >>> kernel_smooth(grid, ((0, 0), (1, 0), (2, 1), (3, 2)), 1.0, None)
    ((0.5, 0.5), (3.5, 2.5))
    """
    distance = resolve_safety_distance(grid, k, D)
    if len(raw_path) == 0:
        raise InvalidParameter("smoothing needs a path of at least one cell; got an empty path.")
    cells = np.asarray(raw_path, dtype=np.int64).reshape(-1, 2)
    xs, ys = _k.smooth(
        grid.blocked,
        float(grid.resolution),
        np.ascontiguousarray(cells[:, 0]),
        np.ascontiguousarray(cells[:, 1]),
        float(k),
        float(distance),
    )
    return tuple((float(x), float(y)) for x, y in zip(xs, ys, strict=True))


_WARM: dict[str, float] = {}
_WARM_LOCK = threading.Lock()


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel ``planner.plan`` can reach, once.

    Runs, on a tiny map, each path ``plan(..., engine="kernel")`` takes: the
    best-first kernel with a scalar and with a per-node weight array, with
    and without the record and the log, Theta* (with and without clearance),
    smoothing, and the final path's clearance (:mod:`planner.clearance`); so
    no timed query of the process pays compilation. Every argument has the
    types real calls use, so numba compiles one specialisation per kernel and
    later calls reuse it
    (``tests/planner/test_kernel_warm_up.py`` checks that no plan adds a
    signature afterwards). Later calls return at once.

    Returns
    -------
    float
        The seconds the first call took (compilation, or loading it from the disk cache).
    """
    with _WARM_LOCK:
        if "seconds" in _WARM:
            return _WARM["seconds"]
        began = time.perf_counter()
        grid = GridMap(
            np.array([[False, False, False], [False, True, False], [False, False, False]])
        )
        for w in (1.0, np.ones(grid.shape)):
            for flags in ((True, True), (False, False)):
                kernel_best_first(
                    grid,
                    (0, 0),
                    (2, 2),
                    heuristic="euclidean",
                    weight=w,
                    corner_cutting=False,
                    max_expansions=None,
                    want_record=flags[0],
                    want_log=flags[1],
                )
        for clearance in (0.0, 0.8):
            kernel_theta_star(
                grid,
                (0, 0),
                (2, 2),
                heuristic="euclidean",
                max_expansions=None,
                want_record=True,
                clearance=clearance,
            )
        kernel_smooth(grid, ((0, 0), (0, 1), (0, 2), (1, 2), (2, 2)), 1.0, None)
        _k.line_of_sight(grid.blocked, 0, 0, 2, 2)
        min_clearance(grid, ((0.5, 0.5), (2.5, 2.5)))  # every plan's min_clearance_m
        _WARM["seconds"] = time.perf_counter() - began
        return _WARM["seconds"]


__all__ = [
    "HEURISTIC_CODES",
    "KernelSearch",
    "kernel_best_first",
    "kernel_smooth",
    "kernel_theta_star",
    "warm_up",
]
