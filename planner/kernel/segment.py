"""The safety rule of a segment (Eq. 10–13), compiled.

:class:`planner.smoothing.SegmentChecker` is the reference. The compiled
smoothing (:mod:`planner.kernel.smoothing`), the taut smoothing
(``planner/taut_kernel.py``) and, with ``clearance > 0``, Theta*'s line of
sight (:func:`planner.kernel.best_first`) all decide with :func:`segment_safe`.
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
        # The part of AB with |y_P - cy| <= reach, as a parameter range [t0, t1].
        if aby == 0.0:
            if abs(ay - cy) > reach:
                continue
            t0 = 0.0
            t1 = 1.0
        else:
            ta = (cy - reach - ay) / aby
            tb = (cy + reach - ay) / aby
            t0 = max(min(ta, tb), 0.0)
            t1 = min(max(ta, tb), 1.0)
            if t0 > t1:
                continue
        xa = ax + t0 * abx
        xb = ax + t1 * abx
        x_lo = max(math.floor((min(xa, xb) - reach) / res - 0.5) - 1, x_box_lo)
        x_hi = min(math.ceil((max(xa, xb) + reach) / res - 0.5) + 1, x_box_hi)
        for x in range(x_lo, x_hi + 1):
            if not is_obstacle(blocked, x, y):
                continue
            cx = (x + 0.5) * res
            # The reference's expression, term for term (planner/smoothing.py).
            if length2 == 0.0:
                t = 0.0
            else:
                t = ((cx - ax) * abx + (cy - ay) * aby) / length2
                t = min(max(t, 0.0), 1.0)
            dx = cx - ax - t * abx
            dy = cy - ay - t * aby
            if not math.sqrt(dx * dx + dy * dy) > D:
                return False
    return True
