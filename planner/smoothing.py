"""Bidirectional path smoothing with a safety distance (paper §3.4, Eq. 10–13, Fig. 9–10).

A grid path runs through cell centres and turns in steps of 45°. The paper
shortens it in three steps (docs/ALGORITHM.md §6, docs/ARCHITECTURE.md "Smoothing"):

Step 1
    Keep only S, the turning points (where the direction changes) and G.
Step 2 (forward pass)
    Lay candidates along each segment ``P → Q`` between consecutive kept
    nodes: with ``m = max(|Q_x − P_x|, |Q_y − P_y|) / res`` (the segment's
    length in cells along its dominant axis), the points ``P + (Q − P)·(j·k)/m``
    for ``j = 1, 2, …`` while ``j·k < m``, then Q. (So ``k = 1`` on a grid
    segment gives exactly the cell centres of the raw path.) From the anchor
    ``a = S``, walk the candidates in order while the segment from ``a`` to the
    candidate is safe; the last safe one becomes a path node and the new
    anchor. If not even the next candidate is safe (a large D, or a baseline
    path that cut a corner), keep the next candidate anyway and go on from
    there ("fallback"). Repeat until G.
Step 3 (backward pass)
    The same from G over the result of step 2, then reversed.

Safety of a segment AB (Eq. 10–13): for every blocked cell centre C, and every
centre of the ring of cells just outside the map (outside counts as obstacle),
the distance ``d`` from C to the *segment* AB must exceed the safety distance
``D``. The paper's Eq. 10–12 measure the distance to the infinite line through
A and B, as ``l·cos α`` with a slope that is undefined for vertical segments;
the distance to the segment (the projection of C clamped to AB) agrees with it
wherever the foot of the perpendicular lies on AB, never divides by
``x_a − x_b``, and does not reject a segment because of an obstacle beyond its
ends. Eq. 13 sets ``r = res/√2``, the radius of the circle around one cell, and
requires ``D > r``: since every obstacle cell lies inside the circle of radius
r around its centre, a segment farther than r from every centre cannot touch
an obstacle cell. A smaller D is rejected.

Every segment smoothing adds is safe (fallback steps excepted, which the events
mark), and the path never gets longer: each kept segment replaces a piece of
the old path between the same two points.

Precision contract (the compiled ``kernel_smooth`` uses the same expressions,
so both engines decide boundary cases alike): candidates are
``p + (q − p) * (j * k) / m`` per coordinate, taken while
``j * k < m − 1e-9`` (the tolerance keeps a rounding error from adding a
duplicate of Q); the distance is
``t = ((c_x − a_x)(b_x − a_x) + (c_y − a_y)(b_y − a_y)) / |AB|²`` clamped to
``[0, 1]`` (``t = 0`` when A = B), then ``√((c_x − a_x − t·(b_x − a_x))² +
(c_y − a_y − t·(b_y − a_y))²)``; a segment is safe iff every ``d > D``.

References
----------
Processes 2024, 12(5), 855, §3.4, Eq. 10–13, Fig. 9–10; §3.5 step 10.
DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Generator, Sequence
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from planner.errors import InvalidParameter
from planner.events import (
    Event,
    PathNodeKept,
    SegmentChecked,
    SmoothingFinished,
    SmoothingStarted,
)
from planner.grid import Cell, GridMap, Point
from planner.params import ParamInfo

T = TypeVar("T")

DEFAULT_D_FACTOR = 0.8
"""``D = None`` means ``0.8 × resolution`` (the paper's 0.8 m at 1 m cells, §4)."""

K_MIN = 0.05
"""Smallest candidate step k, in cells: the bound on smoothing's work.

With ``m`` the length of a segment in cells along its dominant axis, a
segment gets ``⌈m / k⌉`` candidates, at most ``20·m + 1`` here; and ``m`` is
at most the raw path's steps along that segment, so one pass lays at most
``20 × (raw path steps) + (turning points)`` candidates. Each pass tests at
most two segments per candidate (one safe step forward, or one refusal, per
test), so smoothing does at most 20 times the segment tests of the paper's
``k = 1``, in proportion to the path the search already found: the bound on
k bounds the work, and no separate cap per segment is needed. (Unbounded, k
was the one option whose cost had no ceiling: ``k = 1e-4`` meant 10^4
candidates per cell of path.)
"""

CANDIDATE_EPS = 1e-9
"""Candidates stop at ``j·k < m − CANDIDATE_EPS`` so that rounding never duplicates Q."""

Clearance = tuple[bool, Cell | None, float]
"""``(safe, nearest_obstacle, distance)`` of one segment."""


# -- parameters ---------------------------------------------------------------------------------
SMOOTHING_MODES = ("off", "paper", "taut")
"""The values of the ``smoothing`` option: none, the paper's (§3.4), or :mod:`planner.taut`."""

SmoothingMode = Literal["off", "paper", "taut"]


def smoothing_mode(value: object) -> SmoothingMode:
    """The smoothing mode an option value means: ``False``/``None`` → off, ``True`` → paper.

    Examples
    --------
    >>> smoothing_mode(True), smoothing_mode(False), smoothing_mode("taut")
    ('paper', 'off', 'taut')
    """
    if value is None or value is False:
        return "off"
    if value is True:
        return "paper"
    if value in SMOOTHING_MODES:
        return value  # type: ignore[return-value]
    raise InvalidParameter(
        f"smoothing must be one of {', '.join(SMOOTHING_MODES)} (or True/False); got {value!r}."
    )


def smoothing_params(default: SmoothingMode) -> tuple[ParamInfo, ParamInfo, ParamInfo]:
    """The declared options ``smoothing``, ``k`` and ``D`` (``smoothing`` defaults to ``default``).

    ``smoothing`` is a choice of :data:`SMOOTHING_MODES`; ``False`` and ``True``
    still mean ``"off"`` and ``"paper"``. ``D`` is declared with the bound
    ``> 0``; the real bound ``D > res/√2`` depends on the map and is checked by
    :func:`resolve_safety_distance`.
    """
    return (
        ParamInfo(
            "smoothing",
            default,
            "choice",
            doc="Smoothing of the grid path with safety distance D: off, the paper's "
            "bidirectional smoothing (§3.4), or taut (the shortest D-safe path in a corridor).",
            choices=SMOOTHING_MODES,
            bool_choices=("off", "paper"),
        ),
        ParamInfo(
            "k",
            1.0,
            "float",
            minimum=K_MIN,
            maximum=10.0,
            step=0.05,
            unit="cells",
            doc="Step between smoothing candidates along the path (§3.4 step 2; the paper: 1).",
        ),
        ParamInfo(
            "D",
            None,
            "float",
            minimum=0.0,
            maximum=10.0,
            step=0.05,
            unit="m",
            doc="Safety distance from obstacle centres; must exceed r = res/√2 (Eq. 13). "
            "Default 0.8 × resolution (the paper's 0.8 m).",
            exclusive_min=True,
        ),
    )


def resolve_safety_distance(grid: GridMap, k: float, D: float | None) -> float:
    """Check the smoothing parameters and return D in metres (``None`` → ``0.8 × res``).

    Parameters
    ----------
    grid : GridMap
        The map; its resolution sets ``r = res/√2`` and the default D.
    k : float
        Candidate step in cells; must be ≥ :data:`K_MIN`.
    D : float or None
        Safety distance in metres; must be > ``r`` (Eq. 13).

    Returns
    -------
    float
        D in metres.

    Raises
    ------
    InvalidParameter
        ``k < K_MIN``, or ``D ≤ r``.

    Examples
    --------
    >>> resolve_safety_distance(GridMap([[False]]), 1.0, None)
    0.8
    """
    if not k >= K_MIN:
        raise InvalidParameter(
            f"k={k!r} cells must be ≥ {K_MIN}: it is the step between smoothing candidates "
            f"(§3.4 step 2), and smaller steps only add work. Pass k ≥ {K_MIN}, e.g. the "
            "paper's k=1."
        )
    r = grid.robot_radius
    if D is None:
        return DEFAULT_D_FACTOR * grid.resolution
    if not r < D:
        raise InvalidParameter(
            f"D={D!r} m must be > r = res/√2 = {r:.6g} m "
            f"(Eq. 13; resolution {grid.resolution:g} m): "
            "a smaller safety distance lets a segment clip an obstacle cell. "
            f"Pass D > {r:.6g}, e.g. D={DEFAULT_D_FACTOR * grid.resolution:g} (the paper's 0.8 m "
            "at 1 m cells)."
        )
    return float(D)


# -- geometry -----------------------------------------------------------------------------------
class SegmentChecker:
    """Tests segments against the safety distance on one grid (Eq. 10–13).

    Reads the map's cached blocked array padded with a ring of obstacle cells
    (``GridMap.padded_blocked``), so no smoothing run pads the map again.

    Parameters
    ----------
    grid : GridMap
        The map; ``grid.blocked`` cells and the ring just outside it are obstacles.
    """

    def __init__(self, grid: GridMap) -> None:
        self.resolution = grid.resolution
        self.width = grid.width
        self.height = grid.height
        # padded[y + 1, x + 1] is cell (x, y); the outer ring is the out-of-map obstacle ring.
        self.padded = grid.padded_blocked

    def clearance(self, a: Point, b: Point, D: float) -> Clearance:
        """Whether segment AB keeps more than ``D`` from every obstacle centre.

        Only cells whose centres lie in the bounding box of AB grown by ``D``
        (and one cell more, so that rounding cannot drop a cell at exactly D)
        can be within D of it; only those are measured.

        Returns
        -------
        (bool, Cell or None, float)
            ``safe``; the nearest obstacle cell among those measured (None if
            there is none); its distance to AB in metres (inf if none).
        """
        res = self.resolution
        ax, ay = a
        bx, by = b
        x_lo = max(math.floor((min(ax, bx) - D) / res - 0.5) - 1, -1)
        x_hi = min(math.ceil((max(ax, bx) + D) / res - 0.5) + 1, self.width)
        y_lo = max(math.floor((min(ay, by) - D) / res - 0.5) - 1, -1)
        y_hi = min(math.ceil((max(ay, by) + D) / res - 0.5) + 1, self.height)
        window = self.padded[y_lo + 1 : y_hi + 2, x_lo + 1 : x_hi + 2]
        rows, cols = np.nonzero(window)  # row-major: ties go to the lowest (y, x)
        if rows.size == 0:
            return True, None, math.inf
        xs = cols + x_lo
        ys = rows + y_lo
        centres_x = (xs + 0.5) * res
        centres_y = (ys + 0.5) * res
        distances = point_segment_distances(centres_x, centres_y, a, b)
        nearest = int(np.argmin(distances))
        distance = float(distances[nearest])
        return distance > D, (int(xs[nearest]), int(ys[nearest])), distance


def point_segment_distances(
    cx: npt.NDArray[np.floating[Any]], cy: npt.NDArray[np.floating[Any]], a: Point, b: Point
) -> npt.NDArray[np.float64]:
    """Distances from the points ``(cx[i], cy[i])`` to the segment AB, in metres.

    The projection of C onto the line AB, clamped to the segment: the paper's
    Eq. 10–12 without the division by ``x_a − x_b`` (so vertical segments work)
    and without counting obstacles beyond A or B. See the module docstring for
    the exact expression.

    Examples
    --------
    >>> point_segment_distances(np.array([0.0, 2.0]), np.array([1.0, 0.0]), (0.0, 0.0), (1.0, 0.0))
    array([1., 1.])
    """
    ax, ay = a
    bx, by = b
    abx, aby = bx - ax, by - ay
    length2 = abx * abx + aby * aby
    if length2 == 0.0:
        t = np.zeros_like(cx)
    else:
        t = np.clip(((cx - ax) * abx + (cy - ay) * aby) / length2, 0.0, 1.0)
    dx = cx - ax - t * abx
    dy = cy - ay - t * aby
    distances: npt.NDArray[np.float64] = np.sqrt(dx * dx + dy * dy)
    return distances


def segment_clearance(grid: GridMap, a: Point, b: Point, D: float) -> Clearance:
    """Whether the segment AB (metres) stays more than ``D`` from every obstacle cell centre.

    Parameters
    ----------
    grid : GridMap
        The map; blocked cells and the ring of cells just outside the map count.
    a, b : Point
        The segment's ends, in metres.
    D : float
        Safety distance in metres.

    Returns
    -------
    (bool, Cell or None, float)
        ``safe`` (every distance > D); the nearest obstacle cell among those
        that could matter (None if none is near); its distance in metres (inf
        when there is none).

    Examples
    --------
    >>> grid = GridMap([[False] * 5] * 2 + [[False, False, True, False, False]] + [[False] * 5] * 2)
    >>> segment_clearance(grid, (1.5, 1.5), (3.5, 1.5), 0.8)  # 1 m below the obstacle (2, 2)
    (True, (2, 2), 1.0)
    >>> segment_clearance(grid, (0.5, 0.5), (4.5, 4.5), 0.8)  # through it
    (False, (2, 2), 0.0)
    """
    return SegmentChecker(grid).clearance(a, b, D)


def turning_points(cells: Sequence[Cell]) -> list[Cell]:
    """Step 1 of §3.4: S, every cell where the path changes direction, and G.

    Examples
    --------
    >>> turning_points([(0, 0), (1, 0), (2, 0), (3, 1), (4, 2)])
    [(0, 0), (2, 0), (4, 2)]
    """
    if len(cells) <= 2:
        return list(cells)
    kept = [cells[0]]
    for before, here, after in zip(cells, cells[1:], cells[2:], strict=False):
        heading_in = (here[0] - before[0], here[1] - before[1])
        heading_out = (after[0] - here[0], after[1] - here[1])
        if heading_in != heading_out:
            kept.append(here)
    kept.append(cells[-1])
    return kept


def segment_candidates(p: Point, q: Point, k: float, resolution: float) -> list[Point]:
    """The candidates of step 2 along ``P → Q``: one every ``k`` cells, then Q itself.

    Examples
    --------
    >>> segment_candidates((0.5, 0.5), (3.5, 3.5), 1.0, 1.0)
    [(1.5, 1.5), (2.5, 2.5), (3.5, 3.5)]
    >>> segment_candidates((0.5, 0.5), (2.5, 0.5), 0.5, 1.0)
    [(1.0, 0.5), (1.5, 0.5), (2.0, 0.5), (2.5, 0.5)]
    """
    px, py = p
    qx, qy = q
    m = max(abs(qx - px), abs(qy - py)) / resolution
    points: list[Point] = []
    j = 1
    while j * k < m - CANDIDATE_EPS:
        points.append((px + (qx - px) * (j * k) / m, py + (qy - py) * (j * k) / m))
        j += 1
    points.append(q)
    return points


# -- the two passes ----------------------------------------------------------------------------
def _smoothing_pass(
    checker: SegmentChecker,
    nodes: Sequence[Point],
    k: float,
    D: float,
    pass_name: str,
) -> Generator[Event, None, list[Point]]:
    """One pass (step 2, or step 3 on reversed nodes); yields its events, returns the kept nodes."""
    candidates: list[Point] = [nodes[0]]
    for p, q in itertools.pairwise(nodes):
        candidates.extend(segment_candidates(p, q, k, checker.resolution))
    kept = [candidates[0]]
    yield PathNodeKept(pass_name, candidates[0], False)
    anchor, last = 0, len(candidates) - 1
    while anchor < last:
        last_safe = anchor
        for i in range(anchor + 1, last + 1):
            safe, nearest, distance = checker.clearance(candidates[anchor], candidates[i], D)
            yield SegmentChecked(
                pass_name, candidates[anchor], candidates[i], safe, nearest, distance
            )
            if not safe:
                break
            last_safe = i
        fallback = last_safe == anchor
        anchor = anchor + 1 if fallback else last_safe
        kept.append(candidates[anchor])
        yield PathNodeKept(pass_name, candidates[anchor], fallback)
    return kept


def smoothing_events(
    grid: GridMap, raw_path: Sequence[Cell], *, k: float = 1.0, D: float | None = None
) -> Generator[Event, None, tuple[Point, ...]]:
    """Smooth a grid path (§3.4 steps 1–3), yielding the events; returns the smoothed path.

    Parameters
    ----------
    grid : GridMap
        The map the path was planned on.
    raw_path : sequence of Cell
        The grid path S..G (at least one cell).
    k : float, optional
        Candidate step in cells (≥ :data:`K_MIN`; the paper: 1).
    D : float or None, optional
        Safety distance in metres (> ``res/√2``, Eq. 13); None means ``0.8 × res``.

    Yields
    ------
    Event
        ``SmoothingStarted``; ``PathNodeKept`` (for each pass's first node and
        each node it keeps) and ``SegmentChecked`` (each segment tested); then
        ``SmoothingFinished``.

    Returns
    -------
    tuple of Point
        The smoothed path S..G in metres (the generator's return value).

    Raises
    ------
    InvalidParameter
        ``k < K_MIN`` or ``D ≤ r``; ``raw_path`` is empty.
    """
    D = resolve_safety_distance(grid, k, D)
    if len(raw_path) == 0:
        raise InvalidParameter("smoothing needs a path of at least one cell; got an empty path.")
    checker = SegmentChecker(grid)
    corners = [grid.cell_center(cell) for cell in turning_points(raw_path)]  # step 1
    yield SmoothingStarted(tuple(corners), k, D)
    forward = yield from _smoothing_pass(checker, corners, k, D, "forward")  # step 2
    backward = yield from _smoothing_pass(checker, forward[::-1], k, D, "backward")  # step 3
    path = tuple(backward[::-1])
    yield SmoothingFinished(path)
    return path


def smooth_path(
    grid: GridMap, raw_path: Sequence[Cell], *, k: float = 1.0, D: float | None = None
) -> tuple[Point, ...]:
    """The smoothed path of :func:`smoothing_events`, without the events.

    Examples
    --------
    >>> grid = GridMap([[False] * 4] * 3)
    >>> smooth_path(grid, [(0, 0), (1, 0), (2, 1), (3, 2)])
    ((0.5, 0.5), (3.5, 2.5))
    """
    return returned_value(smoothing_events(grid, raw_path, k=k, D=D))


def returned_value(events: Generator[Any, None, T]) -> T:
    """Run ``events`` to its end, dropping what it yields; its return value."""
    while True:
        try:
            next(events)
        except StopIteration as stop:
            value: T = stop.value
            return value
