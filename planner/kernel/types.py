"""The compiled search's named inputs, outputs, flags and codes (numba namedtuples and ints).

Everything the Python side (:mod:`planner.fast`) and the kernels exchange is
named here, once: the query (:data:`KernelQuery`), the reused per-cell scratch
(:data:`Work`), the result (:data:`SearchOut`), the ``F_*`` flags of
``KernelQuery.flags`` and the heuristic, status, cell-state and event codes.
The last two are ``planner.record``'s and ``planner.log``'s own values, so
the kernel's arrays need no translation.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from planner.log import EXPANDED, IMPROVED, LOS, OPENED
from planner.moves import MOVES
from planner.record import CLOSED, OPEN, UNREACHED

# The move table of planner.moves, in the paper's order 1..8: the order children are generated in.
MOVE_DX = np.array([move.dx for move in MOVES], dtype=np.int64)
MOVE_DY = np.array([move.dy for move in MOVES], dtype=np.int64)

# Flags of KernelQuery.flags.
F_CORNER_CUTTING = 1
"""A diagonal needs only its target free (else both cardinal cells beside it too)."""
F_WEIGHT_GRID = 2
"""Read ``w`` of a child from the per-node weight grid instead of ``KernelQuery.weight``."""
F_RECORD = 4
"""Return the touched cells' entries and the expansion order."""
F_LOG = 8
"""Return the ordered event log."""
F_THETA = 16
"""Theta*: a child may take the expanded cell's parent as its parent when that parent sees it."""

KernelQuery = namedtuple(
    "KernelQuery",
    [
        "width",
        "height",
        "sx",
        "sy",
        "gx",
        "gy",
        "res",
        "hcode",
        "weight",
        "max_expansions",
        "flags",
        "clearance",
        "cancel",
    ],
)
"""One search's inputs: map size, S, G, cell size, heuristic, ``w``, limit (-1: none), flags,
Theta*'s clearance in metres (0: plain line of sight), and ``cancel``, a one-element
``uint8`` array (``planner.cancel.CancelFlag.array``) the loop reads every
:data:`CANCEL_EVERY` expansions."""

Work = namedtuple("Work", ["g", "parent", "state", "entry", "heap_pos"])
"""Per-cell scratch of length H·W, reused across calls (see :func:`planner.kernel.best_first`)."""

SearchOut = namedtuple(
    "SearchOut",
    [
        "status",
        "expanded",
        "generated",
        "path",
        "touched",
        "state",
        "g",
        "h",
        "f",
        "parent",
        "expansion_index",
        "opened_at",
        "order",
        "ev_kind",
        "ev_node",
        "ev_parent",
        "ev_g",
        "ev_h",
        "ev_f",
        "ev_old_g",
        "ev_index",
        "ev_open",
    ],
)
"""What :func:`planner.kernel.best_first` returns. Cells are int32 ``(n, 2)`` arrays of
``(x, y)`` (``(-1, -1)`` for none), except ``path``: flat indices ``y·W + x``, S..G."""

# Heuristic codes; planner.fast maps the names to these.
H_ZERO = 0
H_EUCLIDEAN = 1
H_MANHATTAN = 2
H_CHEBYSHEV = 3
H_OCTILE = 4

# Outcome codes; planner.fast maps them to SearchStatus.
ST_FOUND = 0
ST_NO_PATH = 1
ST_STOPPED = 2
ST_CANCELLED = 3

CANCEL_EVERY = 1024
"""Expansions between two reads of ``KernelQuery.cancel`` (a power of two: a mask test)."""

# Per-cell states: planner.record's values.
S_UNREACHED = UNREACHED
S_OPEN = OPEN
S_CLOSED = CLOSED

# Event kinds of the log: planner.log's values.
EV_OPENED = OPENED
EV_IMPROVED = IMPROVED
EV_EXPANDED = EXPANDED
EV_LOS = LOS
