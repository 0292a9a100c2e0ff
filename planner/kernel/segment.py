"""The safety rule of a segment (Eq. 10–13), compiled.

:class:`planner.smoothing.SegmentChecker` is the reference. The compiled
smoothing (:mod:`planner.kernel.smoothing`), the taut smoothing
(``planner/taut_kernel.py``) and, with ``clearance > 0``, Theta*'s line of
sight (:func:`planner.kernel.best_first`) all decide with :func:`segment_safe`;
its row span (:func:`row_span`) and distance (:func:`centre_distance`) also serve
the path's clearance measure (:mod:`planner.kernel.clearance`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def is_obstacle(blocked: np.ndarray, x: int, y: int) -> bool:
    """Blocked, or in the ring just outside the map (outside counts as obstacle)."""
    height, width = blocked.shape
    if x < 0 or x >= width or y < 0 or y >= height:
        return True
    return blocked[y, x]


@njit(cache=True, nogil=True)
def segment_safe(
    blocked: np.ndarray, res: float, ax: float, ay: float, bx: float, by: float, D: float
) -> bool:
    """Whether every obstacle centre (ring included) is farther than ``D`` from segment AB.

    The decision equals ``SegmentChecker.clearance(...)[0]`` of the reference:
    the same distance expression (projection clamped to ``[0, 1]``, ``t = 0``
    when A = B), so boundary cases at exactly ``D`` round alike, and every
    cell the reference could find within ``D`` is measured.

    What differs is only *which far cells are skipped*: the reference measures
    every blocked cell in the bounding box of AB grown by D (plus one cell),
    which is O(L²) cells for a diagonal of length L. Here each row ``y`` of
    that box only scans the x-range where the segment's points with
    ``|y_P − c_y| ≤ D`` lie, widened by ``D`` and by one cell against
    rounding. The nearest point P of AB to a cell centre C within D has
    ``|P_y − C_y| ≤ D`` and ``|P_x − C_x| ≤ D``, so C is in that range: no cell
    that can be within D is skipped, and the work is O(L · D / res).
    """
    height, width = blocked.shape
    abx = bx - ax
    aby = by - ay
    length2 = abx * abx + aby * aby
    y_lo = max(math.floor((min(ay, by) - D) / res - 0.5) - 1, -1)
    y_hi = min(math.ceil((max(ay, by) + D) / res - 0.5) + 1, height)
    x_box_lo = max(math.floor((min(ax, bx) - D) / res - 0.5) - 1, -1)
    x_box_hi = min(math.ceil((max(ax, bx) + D) / res - 0.5) + 1, width)
    reach = D + res  # D plus one cell of slack against rounding in the range itself
    for y in range(y_lo, y_hi + 1):
        cy = (y + 0.5) * res
        near, x_lo, x_hi = row_span(ax, ay, abx, aby, cy, reach, res)
        if not near:
            continue
        for x in range(max(x_lo, x_box_lo), min(x_hi, x_box_hi) + 1):
            if not is_obstacle(blocked, x, y):
                continue
            if not centre_distance(ax, ay, abx, aby, length2, (x + 0.5) * res, cy) > D:
                return False
    return True


@njit(cache=True, nogil=True, inline="always")  # inlined: called per row and per cell
def row_span(
    ax: float, ay: float, abx: float, aby: float, cy: float, reach: float, res: float
) -> tuple[bool, int, int]:
    """``(near, x_lo, x_hi)``: the columns of the row at height ``cy`` that can hold a
    centre within ``reach`` of the segment from A with step ``(abx, aby)``.

    The part of AB with ``|y_P − cy| ≤ reach`` is the parameter range ``[t0, t1]``;
    its x-extent, widened by ``reach`` and one cell each side against rounding, is
    the span. ``near`` is False when that part is empty. Not clamped: each caller
    clamps to its own grid.
    """
    if aby == 0.0:
        if abs(ay - cy) > reach:
            return False, 0, -1
        t0 = 0.0
        t1 = 1.0
    else:
        ta = (cy - reach - ay) / aby
        tb = (cy + reach - ay) / aby
        t0 = max(min(ta, tb), 0.0)
        t1 = min(max(ta, tb), 1.0)
        if t0 > t1:
            return False, 0, -1
    xa = ax + t0 * abx
    xb = ax + t1 * abx
    x_lo = math.floor((min(xa, xb) - reach) / res - 0.5) - 1
    x_hi = math.ceil((max(xa, xb) + reach) / res - 0.5) + 1
    return True, x_lo, x_hi


@njit(cache=True, nogil=True, inline="always")
def centre_distance(
    ax: float, ay: float, abx: float, aby: float, length2: float, cx: float, cy: float
) -> float:
    """Distance from the centre ``(cx, cy)`` to the segment from A with step ``(abx, aby)``.

    ``length2`` is the step's squared length. The reference's expression term for
    term (projection clamped to ``[0, 1]``, ``t = 0`` when A = B;
    ``planner.smoothing.point_segment_distances``), so boundary cases round alike.
    """
    if length2 == 0.0:
        t = 0.0
    else:
        t = ((cx - ax) * abx + (cy - ay) * aby) / length2
        t = min(max(t, 0.0), 1.0)
    dx = cx - ax - t * abx
    dy = cy - ay - t * aby
    return math.sqrt(dx * dx + dy * dy)
