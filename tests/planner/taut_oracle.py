"""The taut smoothing's searches by brute force, as oracles of the indexed ones.

* :func:`brute_chain`: the chain search of ``planner.taut`` as it was before
  the visibility index (:mod:`planner.taut_visibility`): the same lazy A* over
  the same candidates, the same heap key ``(f, −g, seq)`` and the same tangent
  filter, but the pushes go to *every* open candidate that passes the filter,
  and the D-safety of each edge is only tested when it is popped.
* :func:`brute_safe_points`: a point's D-safety measured against every
  obstacle centre of the map (and the ring outside it).

The indexed versions must give the very same answers
(tests/planner/test_taut_visibility.py); ``benchmarks/bench_taut.py`` times
these as the "before".
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

from planner import taut
from planner.grid import GridMap
from planner.kernel import segment_safe


@njit(cache=True)
def _brute_chain(
    blocked: np.ndarray,
    res: float,
    px: np.ndarray,
    py: np.ndarray,
    rx: np.ndarray,
    ry: np.ndarray,
    raw_pos: np.ndarray,
    paper_pos: np.ndarray,
    D: float,
    slack: float,
) -> np.ndarray:
    n = px.shape[0]
    corner = np.zeros(n, dtype=np.bool_)
    to_goal = np.empty(n)
    for i in range(n):
        corner[i] = rx[i] != 0.0 or ry[i] != 0.0
        ex = px[i] - px[1]
        ey = py[i] - py[1]
        to_goal[i] = math.sqrt(ex * ex + ey * ey)
    closed = np.zeros(n, dtype=np.bool_)
    parent = np.full(n, -1, dtype=np.int64)
    heap = [(to_goal[0], -0.0, 0, 0, -1)]
    seq = 1
    while len(heap) > 0:
        _, neg_g, _, node, via = heapq.heappop(heap)
        if closed[node]:
            continue
        if via >= 0 and not segment_safe(blocked, res, px[via], py[via], px[node], py[node], D):
            continue
        closed[node] = True
        parent[node] = via
        if node == 1:
            chain = [1]
            while parent[chain[-1]] >= 0:
                chain.append(parent[chain[-1]])
            return np.array(chain[::-1], dtype=np.int64)
        g = -neg_g
        for other in range(n):
            if closed[other]:
                continue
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
            if ok:
                new_g = g + step
                heapq.heappush(heap, (new_g + to_goal[other], -new_g, seq, other, node))
                seq += 1
    return np.empty(0, dtype=np.int64)


def brute_chain(blocked: np.ndarray, res: float, found: taut.Candidates, D: float) -> list[int]:
    """The chain's candidate indices S..G (empty if no D-safe chain), scanning every candidate."""
    pts = np.asarray(found.points, dtype=np.float64)
    chain = _brute_chain(
        np.ascontiguousarray(blocked),
        float(res),
        np.ascontiguousarray(pts[:, 0]),
        np.ascontiguousarray(pts[:, 1]),
        np.ascontiguousarray(found.radial[:, 0]),
        np.ascontiguousarray(found.radial[:, 1]),
        found.raw_pos,
        found.paper_pos,
        float(D),
        math.sin(taut.TANGENT_SLACK_RAD),
    )
    return [int(i) for i in chain]


def brute_safe_points(
    grid: GridMap, px: np.ndarray, py: np.ndarray, D: float, chunk: int = 512
) -> np.ndarray:
    """Whether each point is farther than D from every obstacle centre (ring included)."""
    rows, cols = np.nonzero(grid.padded_blocked)
    cx = (cols - 1 + 0.5) * grid.resolution
    cy = (rows - 1 + 0.5) * grid.resolution
    nearest = np.full(px.shape, np.inf)
    for lo in range(0, cx.size, chunk):
        dx = px[:, None] - cx[None, lo : lo + chunk]
        dy = py[:, None] - cy[None, lo : lo + chunk]
        d = np.hypot(dx, dy)
        nearest = np.minimum(nearest, d.min(axis=1))
    return nearest > D
