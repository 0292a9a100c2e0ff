"""Robot-radius inflation: block every free cell within a radius of an obstacle.

The paper plans for a point robot on 1 m cells (its Eq. 13 keeps the smoothed
path ``D > res/√2`` from obstacle centres). A robot of real size needs more
room: :func:`inflate` marks the free cells whose centre lies within
``radius_m`` metres of the centre of an obstacle cell, the rule ROS
costmap_2d's inflation layer uses (cell-centre distances). The distances come
from SciPy's exact Euclidean distance transform. The marked cells go into
``GridMap.inflated``, not into the occupancy, so the planner avoids them while
a viewer can draw them apart from the real obstacles.

References
----------
ROS costmap_2d inflation layer: http://wiki.ros.org/costmap_2d#Inflation.
``scipy.ndimage.distance_transform_edt`` (exact Euclidean distance transform).
"""

from __future__ import annotations

import math

import numpy as np

from planner.grid import GridMap


def inflate(grid: GridMap, radius_m: float, *, border: bool = False) -> GridMap:
    """A copy of ``grid`` with every free cell within ``radius_m`` of an obstacle inflated.

    Parameters
    ----------
    grid : GridMap
        Its obstacles (``occupancy``) are the sources; any earlier inflation
        is replaced, so inflating twice with the same radius changes nothing.
    radius_m : float
        Robot radius in metres, ≥ 0. A free cell is inflated when the
        distance between its centre and an obstacle cell's centre is
        ``≤ radius_m``. ``0`` removes all inflation.
    border : bool, optional
        Also treat the ring of cells just outside the map as obstacles (so the
        robot keeps clear of the map's edge). Off by default: many maps
        (and the paper's start/goal cells) sit right at the edge.

    Returns
    -------
    GridMap
        Same occupancy and resolution, with ``inflated`` set.

    Raises
    ------
    ValueError
        ``radius_m`` is negative, infinite or not a number.

    Examples
    --------
    >>> grid = GridMap([[False, False, False, True]])
    >>> inflate(grid, 1.0).inflated.astype(int).tolist()
    [[0, 0, 1, 0]]
    >>> inflate(grid, 2.0).inflated.astype(int).tolist()
    [[0, 1, 1, 0]]
    """
    from scipy import ndimage  # deferred: scipy is slow to import

    if isinstance(radius_m, bool) or not isinstance(radius_m, (int, float)):
        raise ValueError(f"radius_m must be a number of metres ≥ 0; got {radius_m!r}.")
    if not math.isfinite(radius_m) or radius_m < 0:
        raise ValueError(f"radius_m must be a finite number of metres ≥ 0; got {radius_m!r}.")
    occupancy = grid.occupancy
    sources = np.pad(occupancy, 1, constant_values=True) if border else occupancy
    if radius_m == 0 or not sources.any():
        return GridMap(occupancy, grid.resolution)
    # Distance from each cell centre to the nearest obstacle centre, in metres.
    distance = ndimage.distance_transform_edt(~sources, sampling=grid.resolution)
    if border:
        distance = distance[1:-1, 1:-1]
    inflated = (distance <= radius_m) & ~occupancy
    return GridMap(occupancy, grid.resolution, inflated=inflated)
