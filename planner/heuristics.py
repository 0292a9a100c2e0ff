"""Heuristic functions h(n): estimates of the distance from a cell to the goal (paper §2.2).

Each heuristic takes the cell ``n = (x, y)``, the goal ``G`` and the cell side
``resolution`` in metres, and returns metres. With ``dx = |x − x_g|`` and
``dy = |y − y_g|`` in cells:

- Manhattan (Eq. 3): ``res · (dx + dy)``;
- Chebyshev (Eq. 4): ``res · max(dx, dy)``;
- Euclidean (Eq. 5): ``res · √(dx² + dy²)``, the paper's choice for A* and IA*
  (Eq. 8);
- octile (not in the paper): ``res · (max + (√2 − 1) · min)``, the exact
  distance on an empty 8-connected grid;
- zero: ``h = 0``, which turns A* into Dijkstra.

Euclidean, octile, Chebyshev and zero never overestimate the 8-connected
distance, so A* with them (and ``w = 1``) returns optimal paths; Manhattan can
overestimate a diagonal step (2 against √2) and then does not.

The formulas are written exactly as the compiled kernel writes them (the
``SQRT2`` constant of :mod:`planner.moves`, ``math.sqrt`` of an integer sum),
so both engines compute bit-identical values and break ties alike.

References
----------
Processes 2024, 12(5), 855, §2.2, Eq. 3–5 and Eq. 8. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import math
from collections.abc import Callable

from planner.errors import InvalidParameter
from planner.grid import Cell
from planner.moves import SQRT2
from planner.params import ParamInfo

Heuristic = Callable[[Cell, Cell, float], float]
"""``h(cell, goal, resolution) -> metres``."""


def manhattan(cell: Cell, goal: Cell, resolution: float = 1.0) -> float:
    """Manhattan distance (Eq. 3) in metres.

    Examples
    --------
    >>> manhattan((0, 0), (3, 4))
    7.0
    """
    dx, dy = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    return resolution * float(dx + dy)


def chebyshev(cell: Cell, goal: Cell, resolution: float = 1.0) -> float:
    """Chebyshev distance (Eq. 4) in metres.

    Examples
    --------
    >>> chebyshev((0, 0), (3, 4))
    4.0
    """
    dx, dy = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    return resolution * float(max(dx, dy))


def euclidean(cell: Cell, goal: Cell, resolution: float = 1.0) -> float:
    """Euclidean distance (Eq. 5, the paper's h of Eq. 8) in metres.

    Examples
    --------
    >>> euclidean((0, 0), (3, 4))
    5.0
    """
    dx, dy = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    return resolution * math.sqrt(float(dx * dx + dy * dy))


def octile(cell: Cell, goal: Cell, resolution: float = 1.0) -> float:
    """Octile distance in metres: the shortest 8-connected path on an empty grid.

    Examples
    --------
    >>> round(octile((0, 0), (3, 4)), 6)
    5.242641
    """
    dx, dy = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    return resolution * (float(max(dx, dy)) + (SQRT2 - 1.0) * float(min(dx, dy)))


def zero(cell: Cell, goal: Cell, resolution: float = 1.0) -> float:
    """``h = 0``: A* with this heuristic is Dijkstra.

    Examples
    --------
    >>> zero((0, 0), (3, 4))
    0.0
    """
    return 0.0


HEURISTICS: dict[str, Heuristic] = {
    "euclidean": euclidean,
    "manhattan": manhattan,
    "chebyshev": chebyshev,
    "octile": octile,
    "zero": zero,
}
"""The built-in heuristics by name; the kernel accepts exactly these names."""

HEURISTIC_CHOICES: tuple[str, ...] = ("euclidean", "manhattan", "chebyshev", "octile")
"""The names a user may choose for ``heuristic=`` (``zero`` is Dijkstra's, not an option)."""


def resolve_heuristic(heuristic: str | Heuristic) -> Heuristic:
    """The heuristic function for a name or a callable.

    Parameters
    ----------
    heuristic : str or callable
        A name of :data:`HEURISTICS`, or a callable ``(cell, goal, resolution) -> metres``.

    Returns
    -------
    callable
        The heuristic function.

    Raises
    ------
    InvalidParameter
        ``heuristic`` is neither a known name nor callable.

    Examples
    --------
    >>> resolve_heuristic("octile") is octile
    True
    """
    if callable(heuristic):
        return heuristic
    if isinstance(heuristic, str) and heuristic in HEURISTICS:
        return HEURISTICS[heuristic]
    raise InvalidParameter(
        f"heuristic must be one of {', '.join(HEURISTICS)} or a callable "
        f"(cell, goal, resolution) -> metres; got {heuristic!r}."
    )


HEURISTIC_PARAM = ParamInfo(
    "heuristic",
    "euclidean",
    "choice",
    choices=HEURISTIC_CHOICES,
    doc="Estimate of the distance to the goal (Eq. 3–5, or octile); a callable "
    "(cell, goal, resolution) -> metres runs on the reference engine only.",
)
"""The declared ``heuristic`` option of A*, IA* and Theta*."""
