"""The heuristics in metres, compiled: :mod:`planner.heuristics`' formulas, op for op."""

from __future__ import annotations

import math

from numba import njit

from planner.kernel.types import H_CHEBYSHEV, H_EUCLIDEAN, H_MANHATTAN, H_OCTILE
from planner.moves import SQRT2


@njit(cache=True, nogil=True)
def heuristic_m(code: int, x: int, y: int, gx: int, gy: int, res: float) -> float:
    """Heuristic from ``(x, y)`` to ``(gx, gy)`` in metres, the generator's formulas.

    The integer parts (``dx*dx + dy*dy``, ``|dx| + |dy|``, ``max``) are exact
    ints, as in Python, and are converted to float at the same place.
    ``H_ZERO`` (Dijkstra) and any unknown code give 0.
    """
    dx = abs(x - gx)
    dy = abs(y - gy)
    if code == H_EUCLIDEAN:
        return res * math.sqrt(dx * dx + dy * dy)
    if code == H_MANHATTAN:
        return res * (dx + dy)
    if code == H_CHEBYSHEV:
        return res * max(dx, dy)
    if code == H_OCTILE:
        return res * (max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy))
    return 0.0
