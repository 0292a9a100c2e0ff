"""Taut smoothing: the shortest D-safe polyline in a corridor around the raw path.

An option beyond the paper (``smoothing="taut"``); the paper's bidirectional
smoothing (:mod:`planner.smoothing`) stays the default. The paper's smoothing
only deletes vertices of the raw path, greedily, in two passes; this one lets
the path take any D-safe shortcut the corridor offers and then pulls it tight.

The corridor
    The free cells within :data:`CORRIDOR_CELLS` cells (Chebyshev distance) of
    a cell of the raw path. Every vertex of the taut path lies in one of them;
    its segments may cross any cell, as long as they are D-safe.

Safety
    The smoothing's rule (Eq. 10–13), checked by the same
    :class:`planner.smoothing.SegmentChecker`: a segment is D-safe iff every
    blocked cell centre and every centre of the ring outside the map is
    farther than D from it. Every segment of the result passed that check.

Steps
    1. *Candidates*: S and G; the raw path sampled every ``1/RAW_SAMPLES``
       cell; the vertices of the paper's smoothing of the same raw path (so the
       result is never longer than it, below); and, around each obstacle centre
       within the corridor's reach, :data:`CORNER_DIRECTIONS` points at radius
       ``D / cos(π / CORNER_DIRECTIONS)`` (a circumscribed polygon of the disc
       of radius D, so that a chord between neighbouring points keeps D from its
       own centre), kept when they are D-safe and in the corridor.
    2. *Shortest chain*: lazy A* from S to G over the complete graph of the
       candidates, edge cost the Euclidean length, heuristic the straight
       distance to G. An edge is checked for D-safety only when its entry is
       popped (``SegmentChecked``, pass ``"chain"``); an unsafe one is dropped.
       The first time G is popped the chain is the shortest over D-safe edges.
       Edges that a blocked cell shadows are never pushed: each expansion asks
       :mod:`planner.taut_visibility` which candidates may see the node.
    3. *String pulling*: sweep the interior vertices in order; remove one whose
       neighbours see each other D-safely, else slide it toward its projection
       on its neighbours' chord as far as both new segments stay D-safe
       (bisection over :data:`BISECTION_STEPS` halvings, ``SegmentChecked`` pass
       ``"relax"``). Each move shortens the path (the sum of distances to two
       fixed points is convex along the slide and least on the chord). Stop
       when a sweep gains less than :data:`RELAX_TOLERANCE` of the length, or
       after :data:`MAX_SWEEPS` sweeps.

Guarantees (tested in ``tests/planner/test_taut.py``)
    S and G are kept; the result is deterministic; every segment is D-safe,
    unless no D-safe chain exists, when the paper's smoothing is returned
    (``ChainFound.fallback``) and ``PlanResult.path_is_safe`` says False; when
    the raw path is D-safe, the paper's smoothing of it is a chain of D-safe
    candidate edges, so the taut path is never longer.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Generator, Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from planner.events import ChainFound, Event, SegmentChecked, TautStarted, VertexRelaxed
from planner.grid import Cell, GridMap, Point
from planner.smoothing import SegmentChecker, returned_value, smooth_path
from planner.taut_visibility import candidate_index, visible_candidates

CORRIDOR_CELLS = 3
"""Half-width of the corridor in cells (Chebyshev distance to the raw path)."""
RAW_SAMPLES = 2
"""Samples of the raw path per cell of its length."""
CORNER_DIRECTIONS = 16
"""Points laid around each obstacle centre near the corridor."""
TANGENT_SLACK_RAD = math.radians(30.0)
"""How far from a disc's tangent an edge at one of its corner points may leave it."""
BISECTION_STEPS = 24
"""Halvings of the slide when a vertex cannot reach its neighbours' chord."""
MAX_SWEEPS = 60
"""Most string-pulling sweeps over the path."""
RELAX_TOLERANCE = 1e-9
"""A sweep that shortens the path by less than this fraction of its length ends the pulling."""

__all__ = ["CORRIDOR_CELLS", "corridor_mask", "taut_events", "taut_path"]


def corridor_mask(grid: GridMap, raw_path: Sequence[Cell]) -> npt.NDArray[np.bool_]:
    """The corridor as a ``[y, x]`` mask: free cells within ``CORRIDOR_CELLS`` of the raw path.

    Only the path's bounding box grown by the corridor is touched; the mask has
    the map's shape (one boolean a cell, built once per smoothing).
    """
    mask = np.zeros(grid.shape, dtype=np.bool_)
    cells = np.asarray(raw_path, dtype=np.int64).reshape(-1, 2)
    r = CORRIDOR_CELLS
    for dy in range(-r, r + 1):
        ys = np.clip(cells[:, 1] + dy, 0, grid.height - 1)
        for dx in range(-r, r + 1):
            xs = np.clip(cells[:, 0] + dx, 0, grid.width - 1)
            mask[ys, xs] = True
    mask &= ~grid.blocked
    return mask


def _raw_samples(grid: GridMap, raw_path: Sequence[Cell]) -> list[Point]:
    """The raw path's cell centres, with ``RAW_SAMPLES − 1`` points between consecutive ones."""
    centres = [grid.cell_center(cell) for cell in raw_path]
    points: list[Point] = [centres[0]]
    for (px, py), (qx, qy) in itertools.pairwise(centres):
        steps = max(1, math.ceil(math.hypot(qx - px, qy - py) / grid.resolution * RAW_SAMPLES))
        for j in range(1, steps):
            points.append((px + (qx - px) * j / steps, py + (qy - py) * j / steps))
        points.append((qx, qy))
    return points


def _corner_points(
    grid: GridMap, corridor: npt.NDArray[np.bool_], D: float
) -> list[tuple[Point, Point]]:
    """Points just outside each obstacle disc near the corridor, D-safe and in the corridor."""
    res = grid.resolution
    ys, xs = np.nonzero(corridor)
    if xs.size == 0:
        return []
    reach = math.ceil(D / res) + 1
    x_lo, x_hi = int(xs.min()) - reach, int(xs.max()) + reach
    y_lo, y_hi = int(ys.min()) - reach, int(ys.max()) + reach
    # Obstacle centres (blocked cells and the outer ring) in the corridor's box grown by D.
    padded = grid.padded_blocked
    wx0, wx1 = max(x_lo, -1), min(x_hi, grid.width)
    wy0, wy1 = max(y_lo, -1), min(y_hi, grid.height)
    window = padded[wy0 + 1 : wy1 + 2, wx0 + 1 : wx1 + 2]
    oy, ox = np.nonzero(window)
    cx = (ox + wx0 + 0.5) * res
    cy = (oy + wy0 + 0.5) * res
    if cx.size == 0:
        return []
    radius = D / math.cos(math.pi / CORNER_DIRECTIONS) * (1.0 + 1e-9)
    angles = np.arange(CORNER_DIRECTIONS) * (2.0 * math.pi / CORNER_DIRECTIONS)
    ux = np.broadcast_to(np.cos(angles)[None, :], (cx.size, angles.size)).ravel()
    uy = np.broadcast_to(np.sin(angles)[None, :], (cx.size, angles.size)).ravel()
    px = (cx[:, None] + radius * np.cos(angles)[None, :]).ravel()
    py = (cy[:, None] + radius * np.sin(angles)[None, :]).ravel()
    # In the corridor: the point's cell is a corridor cell.
    cell_x = np.floor(px / res).astype(np.int64)
    cell_y = np.floor(py / res).astype(np.int64)
    on_map = (cell_x >= 0) & (cell_x < grid.width) & (cell_y >= 0) & (cell_y < grid.height)
    inside = np.zeros(px.shape, dtype=np.bool_)
    inside[on_map] = corridor[cell_y[on_map], cell_x[on_map]]
    px, py, ux, uy = px[inside], py[inside], ux[inside], uy[inside]
    keep = safe_points(grid, px, py, D)
    return [
        ((float(x), float(y)), (float(a), float(b)))
        for x, y, a, b in zip(px[keep], py[keep], ux[keep], uy[keep], strict=True)
    ]


def safe_points(
    grid: GridMap, px: npt.NDArray[np.float64], py: npt.NDArray[np.float64], D: float
) -> npt.NDArray[np.bool_]:
    """Which points ``(px[i], py[i])`` (on the map) are farther than D from every obstacle centre.

    A centre within D of a point lies within ``⌈D/res⌉ + 1`` cells of the
    point's own cell, so only those centres (blocked cells and the ring
    outside the map) are measured: O(points · (D/res)²), whatever the map.
    """
    res = grid.resolution
    padded = grid.padded_blocked
    reach = math.ceil(D / res) + 1
    cell_x = np.floor(px / res).astype(np.int64)
    cell_y = np.floor(py / res).astype(np.int64)
    keep = np.ones(px.shape, dtype=np.bool_)
    for step_y in range(-reach, reach + 1):
        near_y = cell_y + step_y
        for step_x in range(-reach, reach + 1):
            near_x = cell_x + step_x
            near = (near_x >= -1) & (near_x <= grid.width)
            near &= (near_y >= -1) & (near_y <= grid.height)
            near[near] = padded[near_y[near] + 1, near_x[near] + 1]
            centre_x = (near_x[near] + 0.5) * res
            centre_y = (near_y[near] + 0.5) * res
            keep[near] &= np.hypot(px[near] - centre_x, py[near] - centre_y) > D
    return keep


class Candidates(NamedTuple):
    """The candidate vertices of one taut smoothing (0 = S, 1 = G)."""

    points: list[Point]
    """The candidates in metres."""
    radial: npt.NDArray[np.float64]
    """``(n, 2)``: unit vector from a corner point's obstacle centre; zero for the others."""
    raw_pos: npt.NDArray[np.int64]
    """Position among the raw path's samples, −1 if the point is not one."""
    paper_pos: npt.NDArray[np.int64]
    """Position among the paper smoothing's vertices, −1 if the point is not one."""


def _candidates(
    grid: GridMap, raw_path: Sequence[Cell], paper: Sequence[Point], D: float
) -> Candidates:
    """S, G, the raw samples, the paper's vertices, the corner points (no repeats)."""
    start, goal = grid.cell_center(raw_path[0]), grid.cell_center(raw_path[-1])
    corridor = corridor_mask(grid, raw_path)
    index: dict[Point, int] = {}
    out: list[Point] = []
    radial: list[Point] = []
    samples = _raw_samples(grid, raw_path)
    for point in [start, goal, *samples, *paper]:
        if point not in index:
            index[point] = len(out)
            out.append(point)
            radial.append((0.0, 0.0))
    for point, direction in _corner_points(grid, corridor, D):
        if point not in index:
            index[point] = len(out)
            out.append(point)
            radial.append(direction)
    raw_pos = np.full(len(out), -1, dtype=np.int64)
    paper_pos = np.full(len(out), -1, dtype=np.int64)
    for position, point in enumerate(samples):
        raw_pos[index[point]] = position
    for position, point in enumerate(paper):
        paper_pos[index[point]] = position
    return Candidates(out, np.asarray(radial, dtype=np.float64), raw_pos, paper_pos)


def _shortest_chain(
    checker: SegmentChecker, blocked: npt.NDArray[np.bool_], found: Candidates, D: float
) -> Generator[Event, None, list[int] | None]:
    """Lazy A* over the candidates (0 = S, 1 = G); the chain's indices, or None.

    An edge that ends at a corner point must leave it nearly along the disc's
    tangent (within :data:`TANGENT_SLACK_RAD`): a shortest path only touches a
    disc, so the other edges cannot be on it, and skipping them keeps the lazy
    search from testing the many long edges that run into the obstacles. Two
    candidates that are not corner points are joined only when one is S or G,
    or they are neighbours along the raw path's samples or along the paper
    smoothing's vertices (which keeps the paper's path a chain of the graph).

    An expansion looks only at the candidates that
    :func:`planner.taut_visibility.visible_candidates` lists (a superset of
    those with a D-safe edge to the node), pushed by index as before. The
    others' edges would fail their test when popped and change nothing, and
    the pushes keep their relative order, so the chain is the same as a scan
    of every candidate would give (tests/planner/taut_oracle.py is that scan).
    """
    candidates = found.points
    raw_pos, paper_pos = found.raw_pos, found.paper_pos
    pts = np.asarray(candidates, dtype=np.float64)
    px, py = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
    index = candidate_index(px, py, blocked, checker.resolution)
    rad = found.radial
    corner = (rad != 0.0).any(axis=1)
    slack = math.sin(TANGENT_SLACK_RAD)
    gx, gy = candidates[1]
    ex, ey = pts[:, 0] - gx, pts[:, 1] - gy
    to_goal = np.sqrt(ex * ex + ey * ey)
    n = len(candidates)
    closed = np.zeros(n, dtype=np.bool_)
    parent = [-1] * n
    stamp = np.full(n, -1, dtype=np.int64)
    seen = np.empty(n, dtype=np.int64)
    # Entries (f, g, seq, node, parent): ties in f prefer larger g, then earlier pushes.
    heap: list[tuple[float, float, int, int, int]] = [(float(to_goal[0]), -0.0, 0, 0, -1)]
    seq = 1
    while heap:
        _, neg_g, _, node, via = heapq.heappop(heap)
        if closed[node]:
            continue
        if via >= 0:
            safe, nearest, distance = checker.clearance(candidates[via], candidates[node], D)
            yield SegmentChecked(
                "chain", candidates[via], candidates[node], safe, nearest, distance
            )
            if not safe:
                continue
        closed[node] = True
        parent[node] = via
        if node == 1:
            return chain_to_goal(parent)
        g = -neg_g
        # Only the candidates that may see the node (a superset of its D-safe edges), by index.
        listed = visible_candidates(node, px, py, checker.resolution, index, stamp, seen)
        open_nodes = np.sort(seen[:listed])
        open_nodes = open_nodes[~closed[open_nodes]]
        dx = pts[open_nodes, 0] - pts[node, 0]
        dy = pts[open_nodes, 1] - pts[node, 1]
        steps = np.sqrt(dx * dx + dy * dy)
        scale = slack * steps
        ok = np.abs(dx * rad[open_nodes, 0] + dy * rad[open_nodes, 1]) <= scale
        ok |= ~corner[open_nodes]
        if corner[node]:
            ok &= np.abs(dx * rad[node, 0] + dy * rad[node, 1]) <= scale
        elif node > 1:
            ok &= (
                corner[open_nodes]
                | (open_nodes < 2)
                | ((raw_pos[node] >= 0) & (np.abs(raw_pos[open_nodes] - raw_pos[node]) == 1))
                | ((paper_pos[node] >= 0) & (np.abs(paper_pos[open_nodes] - paper_pos[node]) == 1))
            )
        open_nodes, steps = open_nodes[ok], steps[ok]
        for other, step in zip(open_nodes.tolist(), steps.tolist(), strict=True):
            new_g = g + step
            heapq.heappush(heap, (new_g + float(to_goal[other]), -new_g, seq, other, node))
            seq += 1
    return None


def chain_to_goal(parent: Sequence[int] | npt.NDArray[np.int64]) -> list[int]:
    """The candidate indices S..G, along ``parent`` links from G (index 1); −1 ends them."""
    chain = [1]
    while parent[chain[-1]] >= 0:
        chain.append(int(parent[chain[-1]]))
    return chain[::-1]


def _both_safe(
    checker: SegmentChecker, a: Point, p: Point, b: Point, D: float
) -> Generator[Event, None, bool]:
    for u, v in ((a, p), (p, b)):
        safe, nearest, distance = checker.clearance(u, v, D)
        yield SegmentChecked("relax", u, v, safe, nearest, distance)
        if not safe:
            return False
    return True


def _length(path: Sequence[Point]) -> float:
    """Sum of the segment lengths, left to right, each ``√(dx² + dy²)`` (as the kernel sums)."""
    total = 0.0
    for p, q in itertools.pairwise(path):
        dx, dy = q[0] - p[0], q[1] - p[1]
        total += math.sqrt(dx * dx + dy * dy)
    return total


def _relax(
    checker: SegmentChecker, path: list[Point], D: float
) -> Generator[Event, None, list[Point]]:
    """String pulling (step 3): remove or slide interior vertices while the path shortens."""
    for _ in range(MAX_SWEEPS):
        before = _length(path)
        i = 1
        while i < len(path) - 1:
            a, c, b = path[i - 1], path[i], path[i + 1]
            safe, nearest, distance = checker.clearance(a, b, D)
            yield SegmentChecked("relax", a, b, safe, nearest, distance)
            if safe:
                yield VertexRelaxed(i, c, None)
                del path[i]
                continue
            abx, aby = b[0] - a[0], b[1] - a[1]
            length2 = abx * abx + aby * aby
            t = 0.0 if length2 == 0.0 else ((c[0] - a[0]) * abx + (c[1] - a[1]) * aby) / length2
            t = min(max(t, 0.0), 1.0)
            target = (a[0] + t * abx, a[1] + t * aby)
            lo, hi = 0.0, 1.0
            for _ in range(BISECTION_STEPS):
                mid = 0.5 * (lo + hi)
                p = (c[0] + mid * (target[0] - c[0]), c[1] + mid * (target[1] - c[1]))
                if (yield from _both_safe(checker, a, p, b, D)):
                    lo = mid
                else:
                    hi = mid
            if lo > 0.0:
                moved = (c[0] + lo * (target[0] - c[0]), c[1] + lo * (target[1] - c[1]))
                if _length([a, moved, b]) < _length([a, c, b]):
                    yield VertexRelaxed(i, c, moved)
                    path[i] = moved
            i += 1
        if before - _length(path) <= RELAX_TOLERANCE * max(before, 1e-300):
            break
    return path


def taut_events(
    grid: GridMap, raw_path: Sequence[Cell], *, k: float, D: float
) -> Generator[Event, None, tuple[Point, ...]]:
    """Taut smoothing of ``raw_path`` (steps 1–3 of the module docstring), as events.

    ``raw_path`` is the grid (or any-angle vertex) path S..G, at least one
    cell; ``k`` the paper's candidate step (its smoothing supplies
    candidates); ``D`` the safety distance in metres, already checked
    (``> res/√2``). Yields ``TautStarted``, ``SegmentChecked`` (``"chain"``),
    ``ChainFound``, ``SegmentChecked`` (``"relax"``) and ``VertexRelaxed``;
    returns the taut path S..G in metres.
    """
    paper = smooth_path(grid, raw_path, k=k, D=D)
    if len(raw_path) == 1:
        yield TautStarted((paper[0],), CORRIDOR_CELLS, D)
        yield ChainFound(paper, 0.0, False)
        return paper
    checker = SegmentChecker(grid)
    found = _candidates(grid, raw_path, paper, D)
    candidates = found.points
    yield TautStarted(tuple(candidates), CORRIDOR_CELLS, D)
    chain = yield from _shortest_chain(checker, grid.blocked, found, D)
    if chain is None:
        yield ChainFound(paper, _length(paper), True)
        return paper
    path = [candidates[i] for i in chain]
    yield ChainFound(tuple(path), _length(path), False)
    path = yield from _relax(checker, path, D)
    return tuple(path)


def taut_path(grid: GridMap, raw_path: Sequence[Cell], *, k: float, D: float) -> tuple[Point, ...]:
    """The path of :func:`taut_events`, without the events."""
    return returned_value(taut_events(grid, raw_path, k=k, D=D))
