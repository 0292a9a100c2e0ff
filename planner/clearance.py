"""How close a final path comes to the obstacles: ``min_clearance_m`` and ``path_is_safe``.

The safety rule of the smoothing (Eq. 10–13, :mod:`planner.smoothing`) counts a
segment safe when every obstacle cell centre, and every centre of the ring of
cells just outside the map, is farther than D from it. This module measures the
same distance for a whole path, so every :class:`~planner.result.PlanResult`
can say how close its final path comes and whether it keeps the rule:

``min_clearance_m``
    The smallest distance, in metres, from the final polyline to a blocked
    cell centre or a centre of the outer ring (the distance to a segment is
    the projection clamped to it, :func:`planner.smoothing.point_segment_distances`).
    ``None`` when there is no path.
``path_is_safe``
    ``min_clearance_m > D`` where a D applies: the smoothing's D when
    ``smoothing`` is not ``"off"``, else Theta*'s ``clearance`` when it is
    ``> 0``. ``None`` when no D applies (no smoothing, no clearance asked) or
    when there is no path: nothing was promised, so nothing is claimed.

Cost: the compiled scan (:func:`planner.kernel.clearance.polyline_clearance`)
measures each segment against the obstacle centres within a margin of ``M``
cells of it (and within the nearest distance found so far), on the map's cached
padded table (``GridMap.padded_blocked``). When the nearest centre found is
within ``M`` the answer is exact; otherwise ``M`` grows fourfold and the path
is measured again. The work is O(L · M) cells for a path of length L cells
whose clearance is about ``M`` cells, with no temporary arrays: it grows with
the path's neighbourhood, never with the map (except when the path's nearest
obstacle really is as far as the map is wide). Each distance is the
smoothing's own expression for a whole segment, so the minimum is bit for bit
the brute-force one, and ``path_is_safe`` agrees with the smoothing's safety
rule on every segment.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from planner.errors import InvalidParameter
from planner.grid import GridMap

START_MARGIN_CELLS = 2
"""The first margin, in cells: most paths pass within two cells of an obstacle."""

__all__ = ["applicable_safety_distance", "min_clearance", "path_safety"]


def min_clearance(grid: GridMap, path: npt.ArrayLike) -> float | None:
    """The smallest distance from the polyline ``path`` to an obstacle centre or the outer ring.

    Parameters
    ----------
    grid : GridMap
        The map; its blocked cells and the ring of cells just outside it count.
    path : array-like, shape (M, 2)
        The path in metres (one point is a path too).

    Returns
    -------
    float or None
        Metres; None for an empty path.

    Examples
    --------
    >>> grid = GridMap([[False] * 5] * 5)
    >>> min_clearance(grid, [(2.5, 2.5)])  # the ring cell centres are 3 m away
    3.0
    >>> min_clearance(grid, [(0.5, 0.5), (4.5, 4.5)])
    1.0
    """
    points = np.ascontiguousarray(np.asarray(path, dtype=np.float64).reshape(-1, 2))
    if points.shape[0] == 0:
        return None
    if not np.isfinite(points).all():
        raise InvalidParameter(
            f"path points must be finite metres; got {points[~np.isfinite(points).all(axis=1)][0]}."
            " Pass the path's (x, y) points in metres on the map."
        )
    from planner import kernel as _k  # numba loads on first use, not on import

    return float(
        _k.polyline_clearance(grid.padded_blocked, grid.resolution, points, START_MARGIN_CELLS)
    )


def applicable_safety_distance(options: Mapping[str, Any]) -> float | None:
    """The D a plan promised to keep, from its resolved options (None if it promised none).

    The smoothing's ``D`` when ``smoothing`` is on (``"paper"``, ``"taut"``, or
    ``True``); otherwise Theta*'s ``clearance`` when it is > 0.

    Examples
    --------
    >>> applicable_safety_distance({"smoothing": "paper", "D": 0.8})
    0.8
    >>> applicable_safety_distance({"smoothing": "off", "D": None}) is None
    True
    >>> applicable_safety_distance({"clearance": 0.9})
    0.9
    """
    smoothing = options.get("smoothing", "off")
    if smoothing not in (False, "off", None) and options.get("D") is not None:
        return float(options["D"])
    clearance = options.get("clearance")
    if clearance is not None and clearance > 0:
        return float(clearance)
    return None


def path_safety(
    grid: GridMap, path: npt.ArrayLike, options: Mapping[str, Any]
) -> tuple[float | None, bool | None]:
    """``(min_clearance_m, path_is_safe)`` of a final path under its plan's options.

    ``path_is_safe`` is ``min_clearance_m > D`` for the D of
    :func:`applicable_safety_distance`, None where no D applies or there is no path.
    """
    clearance = min_clearance(grid, path)
    D = applicable_safety_distance(options)
    if clearance is None or D is None:
        return clearance, None
    return clearance, bool(clearance > D)
