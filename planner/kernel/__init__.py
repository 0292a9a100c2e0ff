"""Compiled kernels of the planner: ``@njit`` functions, arrays in and arrays out.

Every function here does *exactly* what the reference generator does
(``docs/ARCHITECTURE.md``, "Search semantics" and "Smoothing"), only compiled:
the same move order, the same float operations in the same order (so ``g`` and
``f`` are bit-identical), the same tie-break and the same safety rule. The
Python wrappers that validate input and build results live in
:mod:`planner.fast`; nothing here checks user input.

One module per concern, imported one way (``types`` ← the rest; ``loop`` on top):

=================  ==================================================================
module             holds
=================  ==================================================================
``types``          the named inputs and outputs (``KernelQuery``, ``Work``,
                   ``SearchOut``), the ``F_*`` flags and the codes
``heuristic``      ``heuristic_m``, the heuristics in metres
``heap``           OPEN, the indexed binary heap keyed ``(f, -g, seq)``
``los``            Theta*'s line of sight and its summed-area shortcut
``segment``        ``segment_safe``, the safety rule of a segment (Eq. 10–13)
``smoothing``      the bidirectional smoothing (§3.4)
``clearance``      ``polyline_clearance``, a path's distance to the obstacle centres
``event_buffer``   the event log's arrays while a search runs
``output``         the path, record and log a search returns
``loop``           ``best_first``, the best-first loop itself
=================  ==================================================================

Conventions shared by all kernels:

* cells are flattened to ``i = y * W + x`` (arrays are indexed ``[y, x]`` with
  row 0 at the bottom, docs/ALGORITHM.md §1);
* the move table is the paper's numbering 1..8 (docs/ALGORITHM.md §5): upper-left,
  up, upper-right, right, lower-right, down, lower-left, left;
* the heap key is ``(f, -g, seq)`` (docs/ALGORITHM.md §2): ties in ``f`` prefer the
  larger ``g``, then the earlier push; ``seq`` counts every push;
* no ``fastmath``: reassociating ``g + w * h`` or contracting it to an FMA
  could change a last bit and flip a tie, so both engines would disagree;
* every kernel is ``@njit(cache=True, nogil=True)``. Numba's on-disk cache is
  invalidated by a change of the function's *own* file only, not of the files
  of the kernels it calls (a documented limitation of numba): after editing one
  of these modules, delete ``planner/kernel/__pycache__`` (or touch its callers'
  files) before trusting a run.

One implementation choice differs from the generator without changing any
result: OPEN is an *indexed* heap (one entry per open cell, updated in place
when the cell improves) where the generator pushes a second entry and skips
the stale one later. The entry always holds the smallest key the cell was
pushed with, which is the key the generator pops it at, so the expansion
order, the popped ``f`` and every event are the same (``best_first`` says
why in detail; ``tests/planner/test_kernel_agreement.py`` checks it event for
event). It keeps OPEN at most N entries, so nothing grows during a search.

Three more choices only save time or memory: the padded free mask and, for
Theta*, a summed-area table of blocked cells are built once per map and
cached on the immutable ``GridMap`` (``padded_free``, ``blocked_sat``); a line
of sight whose bounding box holds no blocked cell is visible without walking
it (every cell the walk tests lies in that box), and the walk itself keeps its
integer crossing products incrementally on the flat mask
(:func:`planner.kernel.los.los_padded`); and the per-cell scratch (``Work``)
is reused across calls and reset on the touched cells only, so a query costs
what it touches, never O(H·W).

Where the written spec and the reference code differ, the kernel follows the
code (the code is what both engines are tested against):

* smoothing candidates stop at ``j·k < m − 1e-9`` (``planner/smoothing.py``),
  where docs/ARCHITECTURE.md says ``j·k < m``; the tolerance only keeps a rounding
  error from adding a duplicate of Q;
* the point–segment distance is the reference's exact expression (projection
  clamped to [0, 1], ``t = 0`` for A = B), so ``d == D`` cases round alike;
* when ``max_expansions`` is reached and OPEN is empty at the same time, the
  status is STOPPED (the generator tests the limit first).

References
----------
Processes 2024, 12(5), 855, §2.2, §3.2–3.5. DOI: 10.3390/pr12050855
A. Nash, K. Daniel, S. Koenig, A. Felner, "Theta*: Any-Angle Path Planning on
Grids", AAAI 2007.
"""

from __future__ import annotations

from planner.kernel.clearance import polyline_clearance
from planner.kernel.heuristic import heuristic_m
from planner.kernel.loop import best_first
from planner.kernel.los import line_of_sight
from planner.kernel.segment import segment_safe
from planner.kernel.smoothing import smooth
from planner.kernel.types import (
    EV_EXPANDED,
    EV_IMPROVED,
    EV_LOS,
    EV_OPENED,
    F_CORNER_CUTTING,
    F_LOG,
    F_RECORD,
    F_THETA,
    F_WEIGHT_GRID,
    H_CHEBYSHEV,
    H_EUCLIDEAN,
    H_MANHATTAN,
    H_OCTILE,
    H_ZERO,
    S_CLOSED,
    S_OPEN,
    S_UNREACHED,
    ST_CANCELLED,
    ST_FOUND,
    ST_NO_PATH,
    ST_STOPPED,
    KernelQuery,
    SearchOut,
    Work,
)

__all__ = [
    "EV_EXPANDED",
    "EV_IMPROVED",
    "EV_LOS",
    "EV_OPENED",
    "F_CORNER_CUTTING",
    "F_LOG",
    "F_RECORD",
    "F_THETA",
    "F_WEIGHT_GRID",
    "H_CHEBYSHEV",
    "H_EUCLIDEAN",
    "H_MANHATTAN",
    "H_OCTILE",
    "H_ZERO",
    "ST_CANCELLED",
    "ST_FOUND",
    "ST_NO_PATH",
    "ST_STOPPED",
    "S_CLOSED",
    "S_OPEN",
    "S_UNREACHED",
    "KernelQuery",
    "SearchOut",
    "Work",
    "best_first",
    "heuristic_m",
    "line_of_sight",
    "polyline_clearance",
    "segment_safe",
    "smooth",
]
