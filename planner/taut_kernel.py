"""The taut smoothing compiled: :mod:`planner.taut`'s steps 2 and 3 as numba kernels.

Step 1 (the candidates) is the reference's own numpy code,
:func:`planner.taut._candidates`, run once per smoothing on the paper
smoothing's compiled result (:func:`planner.fast.kernel_smooth`, the same
points as :func:`planner.smoothing.smooth_path`). The kernels here then do
what the generator does, in the same order:

* ``_chain``: the lazy A* over the candidates, with the same heap key
  ``(f, −g, seq)``, the same pushes in the same order (the candidates
  :func:`planner.taut_visibility.visible_candidates` lists, compiled from the
  same source, by index; the tangent filter written term for term) and the
  safety test of the paper's kernel (:func:`planner.kernel.segment_safe`,
  whose decision equals :class:`planner.smoothing.SegmentChecker`'s);
* ``_relax``: the string pulling, with the same sweeps, bisection and
  acceptance rule.

Both read a :class:`planner.cancel.CancelFlag`'s array every
:data:`CANCEL_EVERY` heap pops (the chain) or vertices (the pulling) and give
up when it is set; :func:`kernel_taut` then raises
:class:`~planner.cancel.PlanCancelled`.

Every length and distance is ``√(dx² + dy²)`` in both engines (never
``hypot``, whose last bit differs between libraries), summed left to right, so
the two agree bit for bit on the tested maps. The contract and the tests ask
only for agreement within 1e-9 m: one decision here compares two lengths that
can be equal to the last bit (``moved`` shorter than the old vertex), and a
safety test at exactly ``d == D`` is decided by the last bit of a square root,
so a different libm or compiler could in principle move a vertex by one
bisection step; the tests would then show it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from planner import taut
from planner.cancel import CANCELLED, CancelFlag, PlanCancelled, check_cancel
from planner.fast import kernel_smooth
from planner.grid import Cell, GridMap, Point
from planner.kernel import segment_safe
from planner.taut_visibility import CandidateIndex, candidate_index, visible_candidates

__all__ = ["CANCEL_EVERY", "kernel_taut", "warm_up"]

CANCEL_EVERY = 256
"""Heap pops of the chain search (and vertices of the pulling) between two reads of the flag."""

CHAIN_FOUND, CHAIN_NONE, CHAIN_CANCELLED = 0, 1, 2
"""``_chain``'s outcomes."""

_visible = njit(cache=True, nogil=True)(visible_candidates)


@njit(cache=True, nogil=True)
def _before(f1: float, g1: float, s1: int, f2: float, g2: float, s2: int) -> bool:
    if f1 != f2:
        return f1 < f2
    if g1 != g2:
        return g1 < g2
    return s1 < s2


@njit(cache=True, nogil=True, inline="always")
def _swap(
    hf: np.ndarray, hg: np.ndarray, hs: np.ndarray, hn: np.ndarray, hv: np.ndarray, i: int, j: int
) -> None:
    """Swap heap entries ``i`` and ``j`` (all five arrays)."""
    hf[i], hf[j] = hf[j], hf[i]
    hg[i], hg[j] = hg[j], hg[i]
    hs[i], hs[j] = hs[j], hs[i]
    hn[i], hn[j] = hn[j], hn[i]
    hv[i], hv[j] = hv[j], hv[i]


class ChainGraph(NamedTuple):
    """The candidates as the chain search reads them (index 0 = S, 1 = G)."""

    px: np.ndarray
    py: np.ndarray
    rx: np.ndarray
    """Unit vector from a corner point's obstacle centre (x); 0 for the other candidates."""
    ry: np.ndarray
    corner: np.ndarray
    """Whether each candidate is a corner point."""
    raw_pos: np.ndarray
    paper_pos: np.ndarray
    to_goal: np.ndarray
    """``√(dx² + dy²)`` to G: the heuristic."""


def chain_graph(found: taut.Candidates) -> ChainGraph:
    """The chain search's view of ``found`` (contiguous arrays)."""
    pts = np.asarray(found.points, dtype=np.float64)
    px, py = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
    rx, ry = np.ascontiguousarray(found.radial[:, 0]), np.ascontiguousarray(found.radial[:, 1])
    ex, ey = px - px[1], py - py[1]
    to_goal = np.sqrt(ex * ex + ey * ey)
    corner = (rx != 0.0) | (ry != 0.0)
    return ChainGraph(px, py, rx, ry, corner, found.raw_pos, found.paper_pos, to_goal)


@njit(cache=True, nogil=True)
def edge_step(graph: ChainGraph, node: int, other: int, slack: float) -> float:
    """The length of the chain edge node → other, or −1 where the tangent rule leaves it out.

    :func:`planner.taut._shortest_chain`'s filter, term for term.
    """
    px, py, rx, ry, corner = graph.px, graph.py, graph.rx, graph.ry, graph.corner
    raw_pos, paper_pos = graph.raw_pos, graph.paper_pos
    dx = px[other] - px[node]
    dy = py[other] - py[node]
    step = math.sqrt(dx * dx + dy * dy)
    scale = slack * step
    ok = abs(dx * rx[other] + dy * ry[other]) <= scale or not corner[other]
    if corner[node]:
        ok = ok and abs(dx * rx[node] + dy * ry[node]) <= scale
    elif node > 1:
        ok = ok and (
            corner[other]
            or other < 2
            or (raw_pos[node] >= 0 and abs(raw_pos[other] - raw_pos[node]) == 1)
            or (paper_pos[node] >= 0 and abs(paper_pos[other] - paper_pos[node]) == 1)
        )
    return step if ok else -1.0


@njit(cache=True, nogil=True)
def _chain(
    blocked: np.ndarray,
    res: float,
    graph: ChainGraph,
    D: float,
    slack: float,
    index: CandidateIndex,
    cancel: np.ndarray,
) -> tuple[int, np.ndarray]:
    """Lazy A* from candidate 0 to candidate 1: (outcome, each closed candidate's parent).

    When the outcome is ``CHAIN_FOUND``, :func:`planner.taut.chain_to_goal` reads the chain.
    """
    px, py, to_goal = graph.px, graph.py, graph.to_goal
    n = px.shape[0]
    closed = np.zeros(n, dtype=np.bool_)
    parent = np.full(n, -1, dtype=np.int64)
    stamp = np.full(n, -1, dtype=np.int64)
    seen = np.empty(n, dtype=np.int64)
    cap = 1024
    hf = np.empty(cap)
    hg = np.empty(cap)
    hs = np.empty(cap, dtype=np.int64)
    hn = np.empty(cap, dtype=np.int64)
    hv = np.empty(cap, dtype=np.int64)
    size = 1
    hf[0] = to_goal[0]
    hg[0] = -0.0
    hs[0] = 0
    hn[0] = 0
    hv[0] = -1
    seq = 1
    pops = 0
    while size > 0:
        pops += 1
        if pops % CANCEL_EVERY == 0 and cancel[0] != 0:
            return CHAIN_CANCELLED, parent
        # Pop the root.
        g_top, node, via = hg[0], hn[0], hv[0]
        size -= 1
        if size > 0:
            hf[0], hg[0], hs[0], hn[0], hv[0] = hf[size], hg[size], hs[size], hn[size], hv[size]
            i = 0
            while True:
                left = 2 * i + 1
                if left >= size:
                    break
                best = left
                right = left + 1
                if right < size and _before(
                    hf[right], hg[right], hs[right], hf[left], hg[left], hs[left]
                ):
                    best = right
                if not _before(hf[best], hg[best], hs[best], hf[i], hg[i], hs[i]):
                    break
                _swap(hf, hg, hs, hn, hv, i, best)
                i = best
        if closed[node]:
            continue
        if via >= 0 and not segment_safe(blocked, res, px[via], py[via], px[node], py[node], D):
            continue
        closed[node] = True
        parent[node] = via
        if node == 1:
            return CHAIN_FOUND, parent
        g = -g_top
        listed = _visible(node, px, py, res, index, stamp, seen)
        for other in np.sort(seen[:listed]):
            if closed[other]:
                continue
            step = edge_step(graph, node, other, slack)
            if step < 0.0:
                continue
            new_g = g + step
            if size == cap:
                cap *= 2
                hf = np.concatenate((hf, np.empty(cap - size)))
                hg = np.concatenate((hg, np.empty(cap - size)))
                hs = np.concatenate((hs, np.empty(cap - size, dtype=np.int64)))
                hn = np.concatenate((hn, np.empty(cap - size, dtype=np.int64)))
                hv = np.concatenate((hv, np.empty(cap - size, dtype=np.int64)))
            i = size
            hf[i] = new_g + to_goal[other]
            hg[i] = -new_g
            hs[i] = seq
            hn[i] = other
            hv[i] = node
            size += 1
            seq += 1
            while i > 0:
                up = (i - 1) // 2
                if not _before(hf[i], hg[i], hs[i], hf[up], hg[up], hs[up]):
                    break
                _swap(hf, hg, hs, hn, hv, i, up)
                i = up
    return CHAIN_NONE, parent


@njit(cache=True, nogil=True)
def _length(xs: np.ndarray, ys: np.ndarray, n: int) -> float:
    total = 0.0
    for i in range(n - 1):
        dx = xs[i + 1] - xs[i]
        dy = ys[i + 1] - ys[i]
        total += math.sqrt(dx * dx + dy * dy)
    return total


@njit(cache=True, nogil=True)
def _three(ax: float, ay: float, cx: float, cy: float, bx: float, by: float) -> float:
    total = 0.0
    dx = cx - ax
    dy = cy - ay
    total += math.sqrt(dx * dx + dy * dy)
    dx = bx - cx
    dy = by - cy
    total += math.sqrt(dx * dx + dy * dy)
    return total


@njit(cache=True, nogil=True)
def _relax(
    blocked: np.ndarray,
    res: float,
    xs_in: np.ndarray,
    ys_in: np.ndarray,
    D: float,
    max_sweeps: int,
    bisection_steps: int,
    tolerance: float,
    cancel: np.ndarray,
) -> tuple[bool, np.ndarray, np.ndarray]:
    """String pulling, as :func:`planner.taut._relax`: (cancelled, the path's x, its y)."""
    xs = xs_in.copy()
    ys = ys_in.copy()
    n = xs.shape[0]
    visits = 0
    for _ in range(max_sweeps):
        before = _length(xs, ys, n)
        i = 1
        while i < n - 1:
            visits += 1
            if visits % CANCEL_EVERY == 0 and cancel[0] != 0:
                return True, xs[:0].copy(), ys[:0].copy()
            ax, ay = xs[i - 1], ys[i - 1]
            cx, cy = xs[i], ys[i]
            bx, by = xs[i + 1], ys[i + 1]
            if segment_safe(blocked, res, ax, ay, bx, by, D):
                for j in range(i, n - 1):
                    xs[j] = xs[j + 1]
                    ys[j] = ys[j + 1]
                n -= 1
                continue
            abx = bx - ax
            aby = by - ay
            length2 = abx * abx + aby * aby
            t = 0.0 if length2 == 0.0 else ((cx - ax) * abx + (cy - ay) * aby) / length2
            t = min(max(t, 0.0), 1.0)
            tx = ax + t * abx
            ty = ay + t * aby
            lo = 0.0
            hi = 1.0
            for _step in range(bisection_steps):
                mid = 0.5 * (lo + hi)
                qx = cx + mid * (tx - cx)
                qy = cy + mid * (ty - cy)
                if segment_safe(blocked, res, ax, ay, qx, qy, D) and segment_safe(
                    blocked, res, qx, qy, bx, by, D
                ):
                    lo = mid
                else:
                    hi = mid
            if lo > 0.0:
                mx = cx + lo * (tx - cx)
                my = cy + lo * (ty - cy)
                if _three(ax, ay, mx, my, bx, by) < _three(ax, ay, cx, cy, bx, by):
                    xs[i] = mx
                    ys[i] = my
            i += 1
        if before - _length(xs, ys, n) <= tolerance * max(before, 1e-300):
            break
    return False, xs[:n].copy(), ys[:n].copy()


def kernel_taut(
    grid: GridMap,
    raw_path: tuple[Cell, ...],
    k: float,
    D: float,
    cancel: CancelFlag | None = None,
) -> tuple[Point, ...]:
    """The path of :func:`planner.taut.taut_path`, with its search and pulling compiled.

    ``D`` must already be checked (``> res/√2``); ``raw_path`` holds at least one cell.

    Raises
    ------
    PlanCancelled
        ``cancel`` was set before or while it ran.
    """
    flag = cancel.array if cancel is not None else np.zeros(1, dtype=np.uint8)
    paper = kernel_smooth(grid, raw_path, k, D)
    if len(raw_path) == 1:
        return paper
    found = taut._candidates(grid, raw_path, paper, D)
    check_cancel(cancel)
    graph = chain_graph(found)
    blocked = np.ascontiguousarray(grid.blocked)
    res = float(grid.resolution)
    outcome, parent = _chain(
        blocked,
        res,
        graph,
        float(D),
        math.sin(taut.TANGENT_SLACK_RAD),
        candidate_index(graph.px, graph.py, blocked, res),
        flag,
    )
    if outcome == CHAIN_CANCELLED:
        raise PlanCancelled(CANCELLED)
    if outcome == CHAIN_NONE:
        return paper
    chain = taut.chain_to_goal(parent)
    cancelled, xs, ys = _relax(
        blocked,
        res,
        graph.px[chain],
        graph.py[chain],
        float(D),
        taut.MAX_SWEEPS,
        taut.BISECTION_STEPS,
        taut.RELAX_TOLERANCE,
        flag,
    )
    if cancelled:
        raise PlanCancelled(CANCELLED)
    return tuple((float(x), float(y)) for x, y in zip(xs, ys, strict=True))


_WARM: list[bool] = []


def warm_up() -> None:
    """Compile (or load from numba's cache) the taut kernels on a tiny map, once a process."""
    if _WARM:
        return
    _WARM.append(True)
    grid = GridMap(np.array([[False, False, False], [False, True, False], [False, False, False]]))
    kernel_taut(grid, ((0, 0), (0, 1), (0, 2), (1, 2), (2, 2)), 1.0, 0.8)
