"""Theta*'s line of sight, compiled: the exact integer walk and its summed-area shortcut.

:func:`planner.line_of_sight.line_of_sight` is the reference; the search uses
:func:`los_padded` on the map's padded free mask (``GridMap.padded_free``) and,
first, :func:`box_free` on its summed-area table of blocked cells
(``GridMap.blocked_sat``): a line of sight whose bounding box holds no blocked
cell is visible without walking it, since every cell the walk tests lies in
that box.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def line_of_sight(blocked: np.ndarray, ax: int, ay: int, bx: int, by: int) -> bool:
    """Theta*'s visibility test, :func:`planner.line_of_sight.line_of_sight` compiled.

    A convenience entry point on the ``[y, x]`` boolean grid (tests call it):
    it pads the grid and runs :func:`los_padded`, the walk the search uses.
    """
    height, width = blocked.shape
    wp = width + 2
    free = np.zeros((height + 2) * wp, dtype=np.uint8)
    for yy in range(height):
        for xx in range(width):
            if not blocked[yy, xx]:
                free[(yy + 1) * wp + xx + 1] = 1
    return los_padded(free, wp, (ay + 1) * wp + ax + 1, bx - ax, by - ay)


@njit(cache=True, nogil=True, inline="always")
def box_free(sat: np.ndarray, w1: int, ax: int, ay: int, bx: int, by: int) -> bool:
    """Whether the inclusive rectangle with corners A and B holds no blocked cell.

    ``sat`` is the flat summed-area table, rows of ``w1 = W + 1``. Every cell
    the line-of-sight walk from A to B tests (the side cells of a corner step
    too) lies in that rectangle, so an empty one means visible: the walk
    would return True. Exact integer counts.
    """
    x0 = min(ax, bx)
    x1 = max(ax, bx) + 1
    y0 = min(ay, by) * w1
    y1 = (max(ay, by) + 1) * w1
    return sat[y1 + x1] - sat[y0 + x1] - sat[y1 + x0] + sat[y0 + x0] == 0


@njit(cache=True, nogil=True, inline="always")
def los_padded(free: np.ndarray, wp: int, a_p: int, dx: int, dy: int) -> bool:
    """The supercover walk of :func:`planner.line_of_sight.line_of_sight` on the padded mask.

    ``a_p`` is the padded flat index of A and ``(dx, dy)`` the signed offset
    from A to B. The reference compares ``(2i − 1)·|dy|`` with ``(2j − 1)·|dx|``
    (``i``, ``j`` the next vertical and horizontal grid lines to cross) and
    stops when both ``i > |dx|`` and ``j > |dy|``. Here the two products are
    kept incrementally (``+2|dy|`` per x-step, ``+2|dx|`` per y-step), so each
    step is one comparison and one load, and the loop ends when the index
    reaches B. No ``i ≤ |dx|`` / ``j ≤ |dy|`` tests are needed: once
    ``i = |dx| + 1`` the x-product ``(2|dx| + 1)|dy|`` exceeds every y-product
    ``(2j − 1)|dx|`` with ``j ≤ |dy|`` (their difference is ``|dx| + |dy|``
    at least), and symmetrically, so the plain comparison takes exactly the
    reference's branch at every step. Exact integers throughout: the answer
    is the reference's, step for step (the corner case tests both side cells).
    """
    adx = abs(dx)
    ady = abs(dy)
    step_x = 1 if dx > 0 else -1
    step_y = wp if dy > 0 else -wp
    idx = a_p
    end = a_p + dx + dy * wp
    if free[idx] == 0:
        return False
    ex = ady  # (2i - 1)·|dy| for i = 1
    ey = adx  # (2j - 1)·|dx| for j = 1
    inc_x = 2 * ady
    inc_y = 2 * adx
    while idx != end:
        if ex < ey:
            idx += step_x
            ex += inc_x
        elif ey < ex:
            idx += step_y
            ey += inc_y
        else:
            # Exactly through a grid corner: both side cells' closed squares touch it.
            if free[idx + step_x] == 0 or free[idx + step_y] == 0:
                return False
            idx += step_x + step_y
            ex += inc_x
            ey += inc_y
        if free[idx] == 0:
            return False
    return True
