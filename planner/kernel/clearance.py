"""How close a polyline comes to the obstacle centres, compiled (``min_clearance_m``).

:func:`planner.clearance.min_clearance` is the wrapper; this module only
measures. The distance from a centre C to a segment AB is the smoothing's
expression term for term (:func:`planner.smoothing.point_segment_distances`:
the projection clamped to ``[0, 1]``, ``t = 0`` when A = B), measured against
every segment of the path as it is, so each value is bit for bit the one the
smoothing's safety rule (Eq. 10–13) compares with D, and the minimum is bit
for bit the brute-force minimum over every blocked centre and ring centre.

Which centres are measured (the exactness argument). A pass with margin
``M`` cells sets ``limit = M · res``; each segment scans, row by row, only
the cells whose centre can lie within ``reach = min(limit, best) + res`` of
it, where ``best`` is the smallest distance found so far (the same row-range
rule as :func:`planner.kernel.segment.segment_safe`): the nearest point P of
AB to a centre C at distance ``δ`` has ``|P_y − C_y| ≤ δ`` and
``|P_x − C_x| ≤ δ``, so C's row and column are in the scanned range whenever
``δ ≤ reach``, and the extra cell of ``reach`` (plus one cell at each end of
the range) absorbs the rounding of the range itself. So every centre within
``min(limit, best)`` of a segment is measured. If the pass ends with
``best ≤ limit``, no centre is nearer than ``best`` (it would have been
measured and lowered ``best``): the answer is exact. Otherwise no centre lies
within ``limit`` and the margin grows fourfold; the pass that first reaches
the nearest centre (a ring centre at worst, so the loop ends) is exact.
Skipping centres farther than ``best`` never changes a minimum.

Cost: O(L · M) cells for a path of L cells whose clearance is about ``M``
cells, and no temporary arrays: it grows with the path's neighbourhood, not
with the map.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planner.kernel.segment import centre_distance, row_span


@njit(cache=True, nogil=True)
def segment_min(
    padded: np.ndarray,
    res: float,
    ax: float,
    ay: float,
    bx: float,
    by: float,
    limit: float,
    best: float,
) -> float:
    """``min(best, distance from AB to each obstacle centre within min(limit, best))``.

    ``padded[y + 1, x + 1]`` is cell ``(x, y)``, inside a ring of obstacle
    cells (``GridMap.padded_blocked``); cells ``x`` in ``[-1, W]``, ``y`` in
    ``[-1, H]``. Centres farther than ``min(limit, best)`` may or may not be
    measured; nearer ones always are (module docstring).
    """
    rows, cols = padded.shape
    abx = bx - ax
    aby = by - ay
    length2 = abx * abx + aby * aby
    first = min(limit, best) + res
    y_lo = max(math.floor((min(ay, by) - first) / res - 0.5) - 1, -1)
    y_hi = min(math.ceil((max(ay, by) + first) / res - 0.5) + 1, rows - 2)
    for y in range(y_lo, y_hi + 1):
        reach = min(limit, best) + res  # shrinks as nearer centres are found
        cy = (y + 0.5) * res
        near, x_lo, x_hi = row_span(ax, ay, abx, aby, cy, reach, res)
        if not near:
            continue
        for x in range(max(x_lo, -1), min(x_hi, cols - 2) + 1):
            if not padded[y + 1, x + 1]:
                continue
            d = centre_distance(ax, ay, abx, aby, length2, (x + 0.5) * res, cy)
            if d < best:
                best = d
    return best


@njit(cache=True, nogil=True)
def polyline_clearance(
    padded: np.ndarray, res: float, points: np.ndarray, start_margin: int
) -> float:
    """The smallest distance from the polyline ``points`` (``(n, 2)``, n ≥ 1) to an obstacle centre.

    One point is the segment from it to itself. ``padded`` is
    ``GridMap.padded_blocked`` (the outer ring counts as obstacle). Margins
    ``start_margin``, ×4, ×16, … cells until a pass is exact (module docstring);
    the points must be finite.
    """
    n = points.shape[0]
    limit = start_margin * res
    while True:
        best = math.inf
        if n == 1:
            best = segment_min(
                padded, res, points[0, 0], points[0, 1], points[0, 0], points[0, 1], limit, best
            )
        for i in range(n - 1):
            best = segment_min(
                padded,
                res,
                points[i, 0],
                points[i, 1],
                points[i + 1, 0],
                points[i + 1, 1],
                limit,
                best,
            )
        if best <= limit:
            return best
        limit *= 4.0  # exact: (start_margin · 4^k) · res
