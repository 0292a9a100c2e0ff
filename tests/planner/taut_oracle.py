"""The taut smoothing's searches by brute force, as oracles of the indexed ones.

* :func:`brute_chain`: the chain search of ``planner.taut`` without the
  visibility index (:mod:`planner.taut_visibility`), written eagerly: the same
  A* over the same candidates, heap key ``(f, −g, seq)`` and tangent filter,
  scanning *every* open candidate at each expansion and pushing, in index
  order, exactly those whose edge is D-safe. The lazy search pushes more and
  drops the unsafe entries when popped, which changes nothing else (the kept
  pushes keep their order), so both give the same chain.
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
from planner.taut_kernel import ChainGraph, chain_graph, edge_step


@njit(cache=True)
def _brute_chain(
    blocked: np.ndarray, res: float, graph: ChainGraph, D: float, slack: float
) -> np.ndarray:
    px, py, to_goal = graph.px, graph.py, graph.to_goal
    n = px.shape[0]
    closed = np.zeros(n, dtype=np.bool_)
    parent = np.full(n, -1, dtype=np.int64)
    heap = [(to_goal[0], -0.0, 0, 0, -1)]
    seq = 1
    while len(heap) > 0:
        _, neg_g, _, node, via = heapq.heappop(heap)
        if not closed[node]:
            closed[node] = True
            parent[node] = via
            if node == 1:
                return parent
            for other in range(n):  # every open candidate; only D-safe edges are pushed
                step = -1.0 if closed[other] else edge_step(graph, node, other, slack)
                if step >= 0.0 and segment_safe(
                    blocked, res, px[node], py[node], px[other], py[other], D
                ):
                    new_g = -neg_g + step
                    heapq.heappush(heap, (new_g + to_goal[other], -new_g, seq, other, node))
                    seq += 1
    return np.empty(0, dtype=np.int64)  # no D-safe chain


def brute_chain(blocked: np.ndarray, res: float, found: taut.Candidates, D: float) -> list[int]:
    """The chain's candidate indices S..G (empty if no D-safe chain), scanning every candidate."""
    graph = chain_graph(found)
    parent = _brute_chain(
        np.ascontiguousarray(blocked), float(res), graph, float(D), math.sin(taut.TANGENT_SLACK_RAD)
    )
    return taut.chain_to_goal(parent) if parent.size else []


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
