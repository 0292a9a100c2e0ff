"""The paper's measures of a plan (Tables 1–6; ALGORITHM.md §7).

===============  ================================================================
measure          definition
===============  ================================================================
planning time    wall time of search plus smoothing (``time.perf_counter``), s
search space     nodes expanded (closed); nodes generated (ever in OPEN) beside it
path length      sum of the segment lengths of the final path, m
turns            interior vertices of the final path where the heading changes
turning angle    sum over the turns of the absolute heading change, degrees
===============  ================================================================

A heading change below :data:`TURN_TOLERANCE_RAD` is not a turn, so that
collinear points (or points off by rounding) are not counted. Zero-length
segments (repeated points) have no heading and are skipped. On a grid path
every turn is 45° or 90° (or 135°); the paper's Table 1 A* row, 13 turns and
585°, is 13 × 45°.

References
----------
Processes 2024, 12(5), 855, §4, Tables 1–6. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from planner.result import Metrics

TURN_TOLERANCE_RAD = 1e-9
"""Heading changes at or below this (radians) are not turns."""

PointsLike = Sequence[Sequence[float]] | npt.NDArray[np.float64]
"""Points ``(x, y)`` in metres: a sequence of pairs or an ``(M, 2)`` array."""


def path_length(points: PointsLike) -> float:
    """Sum of the segment lengths of a polyline, in metres (0 for fewer than two points).

    Examples
    --------
    >>> path_length([(0.0, 0.0), (3.0, 4.0), (3.0, 5.0)])
    6.0
    """
    total = 0.0
    for a, b in itertools.pairwise(points):
        total += math.hypot(float(b[0]) - float(a[0]), float(b[1]) - float(a[1]))
    return total


def heading_changes(points: PointsLike) -> list[float]:
    """The absolute heading change at each interior vertex, in radians, in ``[0, π]``.

    Zero-length segments are skipped (a repeated point has no heading).

    Examples
    --------
    >>> [round(math.degrees(c)) for c in heading_changes([(0, 0), (1, 0), (2, 1), (2, 2)])]
    [45, 45]
    """
    headings: list[float] = []
    for a, b in itertools.pairwise(points):
        dx, dy = float(b[0]) - float(a[0]), float(b[1]) - float(a[1])
        if dx != 0.0 or dy != 0.0:
            headings.append(math.atan2(dy, dx))
    changes = []
    for before, after in itertools.pairwise(headings):
        change = abs(after - before) % (2.0 * math.pi)
        changes.append(min(change, 2.0 * math.pi - change))
    return changes


def count_turns(points: PointsLike) -> int:
    """Number of interior vertices where the heading changes by more than the tolerance.

    Examples
    --------
    >>> count_turns([(0, 0), (1, 0), (2, 0), (3, 1)])  # the collinear (1, 0) is no turn
    1
    """
    return sum(1 for change in heading_changes(points) if change > TURN_TOLERANCE_RAD)


def turn_angle_deg(points: PointsLike) -> float:
    """Sum over the turns of the absolute heading change, in degrees.

    Examples
    --------
    >>> round(turn_angle_deg([(0, 0), (1, 0), (1, 1), (0, 1)]), 9)
    180.0
    """
    return math.degrees(
        sum(change for change in heading_changes(points) if change > TURN_TOLERANCE_RAD)
    )


def compute_metrics(time_s: float, expanded: int, generated: int, path: PointsLike) -> Metrics:
    """The six measures of a plan.

    Parameters
    ----------
    time_s : float
        Wall time of search plus smoothing, in seconds.
    expanded, generated : int
        Nodes closed and nodes ever put in OPEN.
    path : sequence of points or ndarray, shape (M, 2)
        The final path in metres (empty when the search failed).

    Returns
    -------
    Metrics
        ``time_s``, ``expanded``, ``generated``, ``length_m``, ``turns``, ``turn_angle_deg``.

    Examples
    --------
    >>> metrics = compute_metrics(0.5, 10, 20, [(0.5, 0.5), (1.5, 0.5), (1.5, 1.5)])
    >>> metrics.length_m, metrics.turns, metrics.turn_angle_deg
    (2.0, 1, 90.0)
    """
    return Metrics(
        time_s=float(time_s),
        expanded=int(expanded),
        generated=int(generated),
        length_m=path_length(path),
        turns=count_turns(path),
        turn_angle_deg=turn_angle_deg(path),
    )
