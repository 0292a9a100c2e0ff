"""The compiled search's event log while it runs: parallel arrays reserved once, filled in order.

The rows are :mod:`planner.log`'s entries (``planner.fast`` wraps the trimmed
arrays in an :class:`~planner.log.EventLog`); unused fields hold -1 or nan.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

Events = namedtuple(
    "Events", ["kind", "node", "parent", "g", "h", "f", "old_g", "index", "open_size"]
)
"""One array per field of the log, ``cap`` rows; cells as flat indices (-1: none)."""


@njit(cache=True, nogil=True, inline="always")
def new_events(cap: int) -> Events:
    """Room for ``cap`` events (``np.empty``: pages are mapped only as they are written)."""
    return Events(
        np.empty(cap, dtype=np.int8),
        np.empty(cap, dtype=np.int64),
        np.empty(cap, dtype=np.int64),
        np.empty(cap),
        np.empty(cap),
        np.empty(cap),
        np.empty(cap),
        np.empty(cap, dtype=np.int64),
        np.empty(cap, dtype=np.int64),
    )


@njit(cache=True, nogil=True)
def put_event(
    ev: Events,
    row: int,
    kind: int,
    node: int,
    parent: int,
    g: float,
    h: float,
    f: float,
    old_g: float,
    index: int,
    open_size: int,
) -> int:
    """Write event ``row``; returns the next row."""
    ev.kind[row] = kind
    ev.node[row] = node
    ev.parent[row] = parent
    ev.g[row] = g
    ev.h[row] = h
    ev.f[row] = f
    ev.old_g[row] = old_g
    ev.index[row] = index
    ev.open_size[row] = open_size
    return row + 1
