"""What the compiled search hands back: the path, the record of the touched cells, the log.

Every array is O(touched) or O(events), never O(H·W); cells leave the kernel
as int32 ``(n, 2)`` rows of ``(x, y)`` (``(-1, -1)`` for none), the path as
flat indices ``y·W + x``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.kernel.event_buffer import Events
from planner.kernel.heap import Heap
from planner.kernel.heuristic import heuristic_m
from planner.kernel.types import S_OPEN, SearchOut, Work


@njit(cache=True, nogil=True, inline="always")
def put_xy(out: np.ndarray, row: int, flat: int, width: int) -> None:
    """Row ``row`` of ``out`` becomes cell ``flat`` as ``(x, y)``; ``(-1, -1)`` for -1."""
    if flat < 0:
        out[row, 0] = -1
        out[row, 1] = -1
    else:
        y = flat // width
        out[row, 0] = flat - y * width
        out[row, 1] = y


@njit(cache=True, nogil=True)
def xy_rows(flat: np.ndarray, width: int) -> np.ndarray:
    """Flat cell indices as an int32 ``(n, 2)`` array of ``(x, y)``; -1 gives ``(-1, -1)``."""
    out = np.empty((flat.shape[0], 2), dtype=np.int32)
    for i in range(flat.shape[0]):
        put_xy(out, i, flat[i], width)
    return out


@njit(cache=True, nogil=True)
def trace_path(parent: np.ndarray, start: int, goal: int) -> np.ndarray:
    """Flat indices S..G by parent links from the goal."""
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    path = np.empty(length, dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        path[i] = node
        if i > 0:
            node = parent[node]
    return path


@njit(cache=True, nogil=True)
def search_out(
    status: int,
    expanded: int,
    generated: int,
    path: np.ndarray,
    work: Work,
    heap: Heap,
    touch: np.ndarray,
    touched: int,
    order: np.ndarray,
    e_f: np.ndarray,
    e_opened: np.ndarray,
    want_record: bool,
    ev: Events,
    ne: int,
    width: int,
    hcode: int,
    gx: int,
    gy: int,
    res: float,
) -> SearchOut:
    """The :data:`SearchOut` of a finished search, read from its scratch (left untouched).

    ``touch[:touched]`` are the cells in the order first opened, ``order`` the
    expansion order; with ``want_record``, ``e_f[i]`` is the f expansion ``i``
    popped with and ``e_opened[e]`` the expansion that opened touched cell ``e``
    (-1 for S). ``ev[:ne]`` is the log (empty without it).
    """
    state = work.state
    g = work.g
    parent = work.parent
    nt = touched if want_record else 0
    r_state = np.empty(nt, dtype=np.uint8)
    r_g = np.empty(nt)
    r_h = np.empty(nt)
    r_f = np.empty(nt)
    r_cell = np.empty((nt, 2), dtype=np.int32)
    r_parent = np.empty((nt, 2), dtype=np.int32)
    r_index = np.empty(nt, dtype=np.int32)
    for e in range(nt):
        c = touch[e]
        yc = c // width
        s = state[c]
        r_state[e] = s
        r_g[e] = g[c]
        r_h[e] = heuristic_m(hcode, c - yc * width, yc, gx, gy, res)
        r_cell[e, 0] = c - yc * width
        r_cell[e, 1] = yc
        put_xy(r_parent, e, parent[c], width)
        r_index[e] = -1
        if s == S_OPEN:
            # An open cell's f is its heap entry's, the f of its last open or improvement.
            r_f[e] = heap.f[heap.pos[c]]
    if want_record:
        for i in range(expanded):
            e = work.entry[order[i]]
            r_index[e] = i
            r_f[e] = e_f[i]  # the f it was popped with
    return SearchOut(
        status,
        expanded,
        generated,
        path,
        r_cell,
        r_state,
        r_g,
        r_h,
        r_f,
        r_parent,
        r_index,
        e_opened[:nt].copy(),
        xy_rows(order[: expanded if want_record else 0], width),
        ev.kind[:ne].copy(),
        xy_rows(ev.node[:ne], width),
        xy_rows(ev.parent[:ne], width),
        ev.g[:ne].copy(),
        ev.h[:ne].copy(),
        ev.f[:ne].copy(),
        ev.old_g[:ne].copy(),
        ev.index[:ne].copy(),
        ev.open_size[:ne].copy(),
    )
