"""Which candidates a taut-chain vertex can see: a bucket index and a visibility sweep.

The taut smoothing's chain search (:mod:`planner.taut`, step 2) joins a vertex
P only to candidates Q whose segment PQ is D-safe. Testing every candidate
costs O(n) per expansion and, on a maze, almost every tested segment is long
and unsafe. This module lists, per expansion, a *superset* of the candidates
with a D-safe segment from P, so the search tests only those.

Why a blocked cell shadows
    ``D > r = res/√2`` (Eq. 13), and every point of a blocked cell's square is
    within ``r`` of its centre; so a segment that meets a blocked square is
    not D-safe. A run of blocked cells in one row, shrunk by :data:`SHRINK`
    cells on each side, keeps every point within ``0.70007·res < r`` of a
    blocked centre (the rounding of any distance here is far below that
    margin), so a segment that meets the shrunk run is not D-safe either.

The sweep
    The plane around P is cut into four cones, ``|side| < forward`` toward +y
    and −y and ``|side| ≤ forward`` toward +x and −x, one for each candidate.
    In a cone the grid's lines across the forward axis (rows for ±y, columns
    for ±x) are visited outward from P's own; a set of disjoint slope intervals
    (``side / forward``) holds the directions not yet shadowed, ``[−1, 1]`` at
    first. In each line, the candidates of the cells that the intervals cross
    are listed when their slope lies in an interval; then each run of blocked
    cells of the line (from the line after P's on) removes the open slope
    interval of its shrunk rectangle, narrowed by :data:`SLOPE_SLACK`. A rectangle of a row strictly
    between P's and Q's lies between them along PQ, so PQ through its interval
    would meet it. The sweep of a cone ends when no interval is left, or at
    the edge of the candidates' bounding box (a ray that leaves the box cannot
    come back to a candidate).

Guarantee (tested against a brute-force scan in ``tests/planner/test_taut_visibility.py``)
    Every candidate Q with a D-safe segment PQ is listed. The list holds
    others too (corner clips, slivers between diagonal blocks); the chain
    search tests those as before.

Cost
    :func:`candidate_index` builds, once per smoothing, over the candidates'
    bounding box only: each line's blocked runs and each line's candidates,
    sorted along the line, for rows and for columns. A line of the sweep then
    costs a binary search plus the runs and candidates in the intervals'
    reach, so the sweep costs the lines it visits and what shadows or lies in
    them, not the cells of open space it crosses.

:func:`visible_candidates` is plain Python over numpy arrays, so that the
generator runs it as it is and :mod:`planner.taut_kernel` compiles the same
function with numba.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

SHRINK = 0.01
"""How far (in cells) each blocked run is shrunk on every side before it shadows."""
SLOPE_SLACK = 1e-7
"""How much each shadow's slope interval is narrowed, and the cone widened, against rounding.

Slopes here are computed to about ``3e-13 × (map side in cells)``; this covers
maps up to ~10⁵ cells a side with room to spare.
"""

__all__ = [
    "SHRINK",
    "SLOPE_SLACK",
    "CandidateIndex",
    "Lines",
    "candidate_index",
    "visible_candidates",
]


class Lines(NamedTuple):
    """One orientation's lines (rows, or columns) of the box, in CSR layout.

    ``cand_ptr[l] : cand_ptr[l + 1]`` are line ``l``'s candidates: the position
    of each one's cell along the line in ``cand_at`` (ascending, then by index)
    and its index in ``cand_id``. ``run_ptr`` likewise delimits the line's
    maximal runs of blocked cells ``[run_lo, run_hi]`` (inclusive map positions,
    ascending), clipped to the box.
    """

    cand_ptr: npt.NDArray[np.int64]
    cand_at: npt.NDArray[np.int64]
    cand_id: npt.NDArray[np.int64]
    run_ptr: npt.NDArray[np.int64]
    run_lo: npt.NDArray[np.int64]
    run_hi: npt.NDArray[np.int64]


class CandidateIndex(NamedTuple):
    """The candidates and the blocked runs of their bounding box, line by line."""

    x0: int
    """Column of the box's first cell."""
    y0: int
    """Row of the box's first cell."""
    width: int
    height: int
    rows: Lines
    """Line ``y − y0``; positions along it are columns ``x``."""
    cols: Lines
    """Line ``x − x0``; positions along it are rows ``y``."""


def _by_line(
    line: npt.NDArray[np.int64], at: npt.NDArray[np.int64], lines: int
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Candidates grouped by ``line``, ascending ``at`` within a line: (ptr, at, ids)."""
    ids = np.lexsort((np.arange(line.size), at, line)).astype(np.int64)
    ptr = np.zeros(lines + 1, dtype=np.int64)
    np.cumsum(np.bincount(line, minlength=lines), out=ptr[1:])
    return ptr, at[ids], ids


def _runs(
    box: npt.NDArray[np.bool_], first: int
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Each row of ``box``'s maximal runs of True, as map positions ``first + j``: (ptr, lo, hi)."""
    lines, length = box.shape
    edges = np.zeros((lines, length + 2), dtype=np.int8)
    edges[:, 1:-1] = box
    step = np.diff(edges, axis=1)
    begin_line, begin = np.nonzero(step == 1)  # row-major: by line, then along it
    _, end = np.nonzero(step == -1)
    ptr = np.zeros(lines + 1, dtype=np.int64)
    np.cumsum(np.bincount(begin_line, minlength=lines), out=ptr[1:])
    return ptr, (begin + first).astype(np.int64), (end - 1 + first).astype(np.int64)


def candidate_index(
    px: npt.NDArray[np.float64],
    py: npt.NDArray[np.float64],
    blocked: npt.NDArray[np.bool_],
    res: float,
) -> CandidateIndex:
    """Index the candidates ``(px[i], py[i])`` (metres, on the map) and the blocked cells near them.

    O(candidates + cells of their bounding box), once per smoothing.
    """
    cx = np.floor(px / res).astype(np.int64)
    cy = np.floor(py / res).astype(np.int64)
    x0, y0 = int(cx.min()), int(cy.min())
    width, height = int(cx.max()) - x0 + 1, int(cy.max()) - y0 + 1
    box = blocked[y0 : y0 + height, x0 : x0 + width]
    rows = Lines(*_by_line(cy - y0, cx, height), *_runs(box, x0))
    cols = Lines(*_by_line(cx - x0, cy, width), *_runs(box.T, y0))
    return CandidateIndex(x0, y0, width, height, rows, cols)


def visible_candidates(
    node: int,
    px: npt.NDArray[np.float64],
    py: npt.NDArray[np.float64],
    res: float,
    index: CandidateIndex,
    stamp: npt.NDArray[np.int64],
    out: npt.NDArray[np.int64],
) -> int:
    """Write to ``out`` the candidates that may see candidate ``node``; return how many.

    A superset of those with a D-safe segment to ``node``, for any ``D > res/√2``
    (see the module docstring), in no particular order, without repeats and
    without ``node``. ``stamp`` (one entry per candidate) marks what this call
    listed with the value ``node``: pass an array of −1, and each node once.
    ``out`` must hold one entry per candidate.
    """
    ox = px[node]
    oy = py[node]
    found = 0
    cap = 2 * (index.width + index.height) + 8
    lo = np.empty(cap)
    hi = np.empty(cap)
    next_lo = np.empty(cap)
    next_hi = np.empty(cap)
    for cone in range(4):
        vertical = cone < 2  # forward along y (cones 0, 1: lines are rows) or along x
        sign = 1 if cone % 2 == 0 else -1
        if vertical:
            f0, s0, line0, lines = oy, ox, index.y0, index.height
            at_first, at_last = index.x0, index.x0 + index.width - 1
            table = index.rows
        else:
            f0, s0, line0, lines = ox, oy, index.x0, index.width
            at_first, at_last = index.y0, index.y0 + index.height - 1
            table = index.cols
        cand_ptr, cand_at, cand_id = table.cand_ptr, table.cand_at, table.cand_id
        run_ptr, run_lo, run_hi = table.run_ptr, table.run_lo, table.run_hi
        own = math.floor(f0 / res)
        lo[0] = -1.0 - SLOPE_SLACK
        hi[0] = 1.0 + SLOPE_SLACK
        count = 1
        j = 0
        while count > 0:
            row = own + sign * j
            line = row - line0
            if line < 0 or line >= lines:
                break
            # The line's forward extent [v0, v1] from the vertex, and the shrunk runs' [w0, w1].
            if sign > 0:
                v0 = max(row * res - f0, 0.0)
                v1 = (row + 1) * res - f0
            else:
                v0 = max(f0 - (row + 1) * res, 0.0)
                v1 = f0 - row * res
            w0 = v0 + SHRINK * res
            w1 = v1 - SHRINK * res
            c_first, c_end = cand_ptr[line], cand_ptr[line + 1]
            r_first, r_end = run_ptr[line], run_ptr[line + 1]
            kept = 0
            for k in range(count):
                a = lo[k]
                b = hi[k]
                c_lo = max(math.floor((s0 + min(a * v0, a * v1)) / res) - 1, at_first)
                c_hi = min(math.floor((s0 + max(b * v0, b * v1)) / res) + 1, at_last)
                if c_lo > c_hi:
                    continue  # every direction left here has left the box
                e = c_first + np.searchsorted(cand_at[c_first:c_end], c_lo)
                while e < c_end and cand_at[e] <= c_hi:
                    i = cand_id[e]
                    e += 1
                    if stamp[i] == node:
                        continue
                    dx = px[i] - ox
                    dy = py[i] - oy
                    if vertical:
                        u = dx
                        v = dy * sign
                        inside = v > 0.0 and abs(u) < v
                    else:
                        u = dy
                        v = dx * sign
                        inside = v > 0.0 and abs(u) <= v
                    if inside and a <= u / v <= b:
                        stamp[i] = node
                        out[found] = i
                        found += 1
                # What of [a, b] the line's blocked runs leave (none in the vertex's own line).
                cur = a
                r = r_first + np.searchsorted(run_hi[r_first:r_end], c_lo) if j > 0 else r_end
                while r < r_end and run_lo[r] <= c_hi:
                    first = max(run_lo[r], c_lo)
                    last = min(run_hi[r], c_hi)
                    r += 1
                    u0 = first * res - s0 + SHRINK * res
                    u1 = (last + 1) * res - s0 - SHRINK * res
                    s_lo = (u0 / w1 if u0 >= 0.0 else u0 / w0) + SLOPE_SLACK
                    s_hi = (u1 / w0 if u1 >= 0.0 else u1 / w1) - SLOPE_SLACK
                    if s_lo >= s_hi:
                        continue
                    if s_lo > cur and cur <= b:
                        if kept == next_lo.shape[0]:
                            next_lo = np.concatenate((next_lo, np.empty(kept)))
                            next_hi = np.concatenate((next_hi, np.empty(kept)))
                        next_lo[kept] = cur
                        next_hi[kept] = min(s_lo, b)
                        kept += 1
                    cur = max(cur, s_hi)
                if cur <= b:
                    if kept == next_lo.shape[0]:
                        next_lo = np.concatenate((next_lo, np.empty(kept)))
                        next_hi = np.concatenate((next_hi, np.empty(kept)))
                    next_lo[kept] = cur
                    next_hi[kept] = b
                    kept += 1
            lo, next_lo = next_lo, lo
            hi, next_hi = next_hi, hi
            count = kept
            j += 1
    return found
