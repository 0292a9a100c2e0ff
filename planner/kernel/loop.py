"""The best-first loop, compiled: :func:`planner.search.best_first_events` without the events.

Dijkstra, A*, IA* and Theta* run this one loop, as they run the generator's;
``docs/ARCHITECTURE.md`` ("Search semantics") says what both do, and the
package docstring (:mod:`planner.kernel`) what the compiled one does
differently without changing any result.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.kernel.event_buffer import new_events, put_event
from planner.kernel.heap import lower_key, new_heap, push, sift_down
from planner.kernel.heuristic import heuristic_m
from planner.kernel.los import box_free, los_padded
from planner.kernel.output import search_out, trace_path
from planner.kernel.segment import segment_safe
from planner.kernel.types import (
    CANCEL_EVERY,
    EV_EXPANDED,
    EV_IMPROVED,
    EV_LOS,
    EV_OPENED,
    F_CORNER_CUTTING,
    F_LOG,
    F_RECORD,
    F_THETA,
    F_WEIGHT_GRID,
    H_EUCLIDEAN,
    MOVE_DX,
    MOVE_DY,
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
from planner.moves import SQRT2

NAN = np.nan


@njit(cache=True, nogil=True)
def best_first(
    free: np.ndarray,
    sat: np.ndarray,
    blocked: np.ndarray,
    work: Work,
    weight_grid: np.ndarray,
    q: KernelQuery,
) -> SearchOut:
    """Best-first grid search (Dijkstra, A*, IA*, Theta*): the generators' loop, compiled.

    Parameters
    ----------
    free : ndarray of uint8, shape ((H + 2) * (W + 2),)
        The padded free mask of the map (``GridMap.padded_free``, cached per map).
    sat : ndarray of int32, shape ((H + 1) * (W + 1),), or empty
        The summed-area table of blocked cells (``GridMap.blocked_sat``): lets
        Theta* answer a line of sight whose bounding box holds no blocked
        cell without walking it. Empty: always walk (the answer is the same).
    blocked : ndarray of bool, shape (H, W)
        The map's blocked cells (``GridMap.blocked``), read only by Theta*'s
        clearance test (``KernelQuery.clearance > 0``).
    work : Work
        Per-cell scratch of length ``H*W`` reused across calls: ``state``
        must be all ``S_UNREACHED`` on entry and is left so on return (the
        search resets only the cells it touched); ``g``, ``parent``, ``entry``
        and ``heap_pos`` are read only where this search wrote them, so they
        need no cleaning.
    weight_grid : ndarray of float64, shape (H, W) (any shape without ``F_WEIGHT_GRID``)
        The per-node ``w`` (computed once in Python, never here).
    q : KernelQuery
        Start, goal, cell size, heuristic code, ``w``, the expansion limit
        (-1: none), the ``F_*`` flags, Theta*'s clearance (metres, 0: none) and the
        cancel flag (read every ``CANCEL_EVERY`` expansions: ``ST_CANCELLED``).

    Returns
    -------
    SearchOut
        Status and counts; the path as flat indices S..G; with ``F_RECORD``
        the touched cells' entries in the order first opened (``touched``,
        ``state``, ``g``, ``h``, ``f``, ``parent``, ``expansion_index``,
        ``opened_at``) and the expansion order; with ``F_LOG`` the ordered
        events (``ev_*``; unused fields -1 or nan, as in ``planner.log``).
        Every array is O(touched) or O(events), never O(H·W).
    """
    height = q.height
    width = q.width
    n = height * width
    g = work.g
    parent = work.parent
    state = work.state
    entry = work.entry
    flags = q.flags
    corner_cutting = (flags & F_CORNER_CUTTING) != 0
    use_weight_grid = (flags & F_WEIGHT_GRID) != 0
    want_record = (flags & F_RECORD) != 0
    want_log = (flags & F_LOG) != 0
    theta = (flags & F_THETA) != 0
    res = q.res
    hcode = q.hcode
    weight = q.weight
    gx = q.gx
    gy = q.gy
    max_expansions = q.max_expansions
    clearance = q.clearance
    # OPEN as an indexed binary heap, one entry per open cell (work.heap_pos: its place).
    heap = new_heap(n, work.heap_pos)
    hf, hg, hs, hn, hpos = heap
    touch = np.empty(n, dtype=np.int64)  # cells in the order first opened
    order = np.empty(n, dtype=np.int64)  # cells in expansion order
    nr = n if want_record else 0
    e_f = np.empty(nr)
    e_opened = np.empty(nr, dtype=np.int32)
    # Room for the worst case, reserved once: one expansion writes at most 9 events
    # (itself and eight opens or improvements), 17 with Theta*'s eight line-of-sight
    # tests. np.empty maps pages only as they are written, so the resident memory is
    # O(events); growing the arrays inside the loop instead makes every expansion of
    # every search slower, log or not.
    most = n if max_expansions < 0 else min(n, max_expansions)
    ev = new_events(1 + (17 if theta else 9) * most if want_log else 0)
    ne = 0

    wp = width + 2
    use_sat = sat.shape[0] > 0
    w1 = width + 1
    off_p = MOVE_DY * wp + MOVE_DX
    off_u = MOVE_DY * width + MOVE_DX
    diagonal = res * SQRT2

    # S is opened first (NodeOpened, parent None); f = g + w * h with g = 0.0.
    sx = q.sx
    sy = q.sy
    start = sy * width + sx
    goal = gy * width + gx
    h0 = heuristic_m(hcode, sx, sy, gx, gy, res)
    w0 = weight_grid[sy, sx] if use_weight_grid else weight
    f0 = 0.0 + w0 * h0
    g[start] = 0.0
    parent[start] = -1
    state[start] = S_OPEN
    entry[start] = 0
    touch[0] = start
    touched = 1
    push(hf, hg, hs, hn, hpos, 0, f0, 0.0, 0, start)  # entry 0, seq 0
    size = 1
    seq = 1  # counts every push
    open_count = 1
    generated = 1
    expanded = 0
    if want_record:
        e_opened[0] = -1
    if want_log:
        ne = put_event(ev, ne, EV_OPENED, start, -1, 0.0, h0, f0, NAN, -1, -1)

    status = ST_NO_PATH
    cancel = q.cancel
    while True:
        if max_expansions >= 0 and expanded >= max_expansions:
            status = ST_STOPPED
            break
        if (expanded & (CANCEL_EVERY - 1)) == 0 and cancel[0] != 0:
            status = ST_CANCELLED  # a newer request wants the core; the scratch is reset below
            break
        if open_count == 0:
            status = ST_NO_PATH
            break
        # Pop the least (f, -g, seq). No stale entries exist (the heap is indexed).
        f_pop = hf[0]
        node = hn[0]
        size -= 1
        if size > 0:
            sift_down(hf, hg, hs, hn, hpos, size)
        state[node] = S_CLOSED
        open_count -= 1
        y = node // width
        x = node - y * width
        node_p = (y + 1) * wp + x + 1
        g_node = g[node]
        p = parent[node]
        if theta and p >= 0:
            px = p % width
            py = p // width
        else:
            px = -1
            py = -1
        index = expanded
        expanded += 1
        order[index] = node
        if want_record:
            e_f[index] = f_pop  # by expansion index: a sequential write
        if want_log:
            h_node = heuristic_m(hcode, x, y, gx, gy, res)
            ne = put_event(
                ev, ne, EV_EXPANDED, node, p, g_node, h_node, f_pop, NAN, index, open_count
            )
        if node == goal:
            status = ST_FOUND
            break
        for k in range(8):
            # Off the map or blocked: the padded free mask says both at once.
            if free[node_p + off_p[k]] == 0:
                continue
            child = node + off_u[k]
            child_state = state[child]
            if child_state == S_CLOSED:
                continue
            dx = MOVE_DX[k]
            dy = MOVE_DY[k]
            diagonal_move = dx != 0 and dy != 0
            # No corner cutting (docs/ALGORITHM.md §5): both cardinal cells beside the diagonal.
            if (
                diagonal_move
                and not corner_cutting
                and (free[node_p + dx] == 0 or free[node_p + dy * wp] == 0)
            ):
                continue
            seen = child_state == S_OPEN
            nx = x + dx
            ny = y + dy
            new_parent = node
            visible = False
            path2_g = 0.0
            if px >= 0:
                # Theta* modification (path 2): the expanded cell's parent may see the child.
                # Skip the walk when neither path could improve an open child, exactly as
                # the generator does.
                path2_g = g[p] + heuristic_m(H_EUCLIDEAN, px, py, nx, ny, res)
                path1_g = g_node + (diagonal if diagonal_move else res)
                if seen and not path2_g < g[child] and not path1_g < g[child]:
                    continue
                if use_sat and box_free(sat, w1, px, py, nx, ny):
                    visible = True  # every cell the walk could touch is free
                else:
                    # Walked from the child back to p: the same cells and answer (the
                    # test is symmetric), and an obstacle that hides c tends to lie near c.
                    visible = los_padded(free, wp, node_p + off_p[k], px - nx, py - ny)
                if visible and clearance > 0.0:
                    # The line of sight with clearance: the segment between the two cells'
                    # centres also keeps more than `clearance` from every obstacle centre
                    # (and the ring outside the map), the smoothing's rule.
                    visible = segment_safe(
                        blocked,
                        res,
                        (px + 0.5) * res,
                        (py + 0.5) * res,
                        (nx + 0.5) * res,
                        (ny + 0.5) * res,
                        clearance,
                    )
                if want_log:
                    seen_by = 1 if visible else 0
                    ne = put_event(ev, ne, EV_LOS, child, p, NAN, NAN, NAN, NAN, seen_by, -1)
            if visible:
                new_g = path2_g
                new_parent = p
            elif diagonal_move:
                new_g = g_node + diagonal
            else:
                new_g = g_node + res
            if seen and not new_g < g[child]:
                continue
            h_child = heuristic_m(hcode, nx, ny, gx, gy, res)
            w_child = weight_grid[ny, nx] if use_weight_grid else weight
            f_child = new_g + w_child * h_child
            old_g = g[child] if seen else NAN
            g[child] = new_g
            parent[child] = new_parent
            if not seen:
                push(hf, hg, hs, hn, hpos, size, f_child, new_g, seq, child)
                size += 1
                state[child] = S_OPEN
                open_count += 1
                generated += 1
                entry[child] = touched
                touch[touched] = child
                if want_record:
                    e_opened[touched] = index
                touched += 1
            else:
                # One entry per cell, holding its smallest key: the generator's
                # order without its stale entries (heap.lower_key says why).
                lower_key(hf, hg, hs, hn, hpos, child, f_child, new_g, seq)
            seq += 1
            if want_log:
                kind = EV_IMPROVED if seen else EV_OPENED
                ne = put_event(
                    ev, ne, kind, child, new_parent, new_g, h_child, f_child, old_g, -1, -1
                )

    path = trace_path(parent, start, goal) if status == ST_FOUND else np.empty(0, np.int64)
    out = search_out(
        status,
        expanded,
        generated,
        path,
        work,
        heap,
        touch,
        touched,
        order,
        e_f,
        e_opened,
        want_record,
        ev,
        ne,
        width,
        hcode,
        gx,
        gy,
        res,
    )
    # Leave the scratch clean for the next call: only the touched cells changed.
    for e in range(touched):
        state[touch[e]] = S_UNREACHED
    return out
