"""Independent checks for the maps tests: brute-force geometry, graphs and inflation.

None of these reuse ``maps`` code: the geometry is decided with exact
``Fraction`` arithmetic by another method than :mod:`maps.geometry`, reachability
with SciPy's csgraph on an explicitly built no-corner-cutting graph (not by the
4-connectivity argument ``maps.generators`` uses), inflation by plain loops.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

Q = Fraction
PointQ = tuple[Fraction, Fraction]


# -- exact geometry ----------
def _orient(a: PointQ, b: PointQ, c: PointQ) -> int:
    value = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (value > 0) - (value < 0)


def _on_segment(a: PointQ, b: PointQ, p: PointQ) -> bool:
    return (
        _orient(a, b, p) == 0
        and min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
        and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])
    )


def segments_meet(a: PointQ, b: PointQ, c: PointQ, d: PointQ) -> bool:
    """Whether closed segments ab and cd share a point (orientation tests, exact)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True  # a proper crossing
    # Otherwise they meet only if an end point of one lies on the other.
    return (
        _on_segment(a, b, c) or _on_segment(a, b, d) or _on_segment(c, d, a) or _on_segment(c, d, b)
    )


def square(x: int, y: int, res: Fraction) -> tuple[Fraction, Fraction, Fraction, Fraction]:
    """The closed square of cell (x, y): (x0, y0, x1, y1)."""
    return (x * res, y * res, (x + 1) * res, (y + 1) * res)


def _corners(x0: Fraction, y0: Fraction, x1: Fraction, y1: Fraction) -> list[PointQ]:
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _in_square(p: PointQ, box: tuple[Fraction, Fraction, Fraction, Fraction]) -> bool:
    return box[0] <= p[0] <= box[2] and box[1] <= p[1] <= box[3]


def segment_touches(a: PointQ, b: PointQ, box: tuple[Fraction, ...]) -> bool:
    """Closed segment vs closed square: an end inside, or it meets one of the 4 sides."""
    if _in_square(a, box) or _in_square(b, box):  # type: ignore[arg-type]
        return True
    corners = _corners(*box)
    return any(segments_meet(a, b, corners[i], corners[(i + 1) % 4]) for i in range(4))


def point_in_polygon_closed(p: PointQ, polygon: list[PointQ]) -> bool:
    """Even-odd rule, boundary counted as inside; exact."""
    count = len(polygon)
    for i in range(count):
        if _on_segment(polygon[i], polygon[(i + 1) % count], p):
            return True
    inside = False
    for i in range(count):
        (ax, ay), (bx, by) = polygon[i], polygon[(i + 1) % count]
        if (ay > p[1]) != (by > p[1]):
            x_cross = ax + (p[1] - ay) * (bx - ax) / (by - ay)
            if p[0] < x_cross:
                inside = not inside
    return inside


def polygon_touches(polygon: list[PointQ], box: tuple[Fraction, ...]) -> bool:
    """Closed polygon region vs closed square: a vertex in the square, a square corner in the
    polygon, or an edge crossing a side."""
    if any(_in_square(v, box) for v in polygon):  # type: ignore[arg-type]
        return True
    if any(point_in_polygon_closed(c, polygon) for c in _corners(*box)):
        return True
    sides = _corners(*box)
    count = len(polygon)
    return any(
        segments_meet(polygon[i], polygon[(i + 1) % count], sides[j], sides[(j + 1) % 4])
        for i in range(count)
        for j in range(4)
    )


def _point_segment_distance_sq(p: PointQ, a: PointQ, b: PointQ) -> Fraction:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = dx * dx + dy * dy
    t = Q(0) if length == 0 else ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length
    t = min(Q(1), max(Q(0), t))
    fx, fy = a[0] + t * dx - p[0], a[1] + t * dy - p[1]
    return fx * fx + fy * fy


def circle_touches(center: PointQ, radius: Fraction, box: tuple[Fraction, ...]) -> bool:
    """Closed disk vs closed square: the centre inside, or a side within the radius."""
    if _in_square(center, box):  # type: ignore[arg-type]
        return True
    corners = _corners(*box)
    return any(
        _point_segment_distance_sq(center, corners[i], corners[(i + 1) % 4]) <= radius * radius
        for i in range(4)
    )


def brute_mask(shape: tuple[int, int], res: Fraction, touches: object) -> np.ndarray:
    """``mask[y, x] = touches(square(x, y))`` over the whole grid."""
    height, width = shape
    mask = np.zeros(shape, dtype=bool)
    for y in range(height):
        for x in range(width):
            mask[y, x] = touches(square(x, y, res))  # type: ignore[operator]
    return mask


# -- graphs ----------
def no_corner_cutting_graph(blocked: np.ndarray) -> scipy.sparse.csr_matrix:
    """8-connected graph of free cells; a diagonal only when both cardinal cells beside it are free.

    Built cell by cell with plain loops (slow but obviously right) for small maps,
    node id ``y * W + x``, costs 1 and √2.
    """
    height, width = blocked.shape
    rows, cols, costs = [], [], []
    for y in range(height):
        for x in range(width):
            if blocked[y, x]:
                continue
            for dx, dy in ((1, 0), (0, 1), (1, 1), (-1, 1)):
                nx, ny = x + dx, y + dy
                if not (0 <= nx < width and 0 <= ny < height) or blocked[ny, nx]:
                    continue
                if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                    continue
                rows.append(y * width + x)
                cols.append(ny * width + nx)
                costs.append(math.sqrt(2.0) if dx and dy else 1.0)
    n = height * width
    return scipy.sparse.csr_matrix((costs, (rows, cols)), shape=(n, n))


def fast_no_corner_cutting_graph(blocked: np.ndarray) -> scipy.sparse.csr_matrix:
    """The same graph built with array slicing, for the 512 × 512 Moving AI maps."""
    height, width = blocked.shape
    free = ~blocked
    ids = np.arange(height * width).reshape(height, width)
    parts = []
    right = free[:, :-1] & free[:, 1:]
    up = free[:-1, :] & free[1:, :]
    parts.append((ids[:, :-1][right], ids[:, 1:][right], 1.0))
    parts.append((ids[:-1, :][up], ids[1:, :][up], 1.0))
    # (x, y) -> (x + 1, y + 1) needs (x + 1, y) and (x, y + 1) free.
    up_right = free[:-1, :-1] & free[1:, 1:] & free[:-1, 1:] & free[1:, :-1]
    parts.append((ids[:-1, :-1][up_right], ids[1:, 1:][up_right], math.sqrt(2.0)))
    # (x + 1, y) -> (x, y + 1) needs (x, y) and (x + 1, y + 1) free.
    up_left = free[:-1, 1:] & free[1:, :-1] & free[:-1, :-1] & free[1:, 1:]
    parts.append((ids[:-1, 1:][up_left], ids[1:, :-1][up_left], math.sqrt(2.0)))
    rows = np.concatenate([p[0] for p in parts])
    cols = np.concatenate([p[1] for p in parts])
    costs = np.concatenate([np.full(p[0].size, p[2]) for p in parts])
    n = height * width
    return scipy.sparse.csr_matrix((costs, (rows, cols)), shape=(n, n))


def reachable(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> bool:
    """Whether goal is reachable from start without corner cutting (csgraph components)."""
    width = blocked.shape[1]
    if blocked[start[1], start[0]] or blocked[goal[1], goal[0]]:
        return False
    graph = no_corner_cutting_graph(blocked)
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    return bool(labels[start[1] * width + start[0]] == labels[goal[1] * width + goal[0]])


# -- inflation ----------
def brute_inflation(occupancy: np.ndarray, resolution: float, radius: float) -> np.ndarray:
    """Free cells whose centre is within ``radius`` of some obstacle cell's centre (plain loops)."""
    height, width = occupancy.shape
    obstacles = [(x, y) for y in range(height) for x in range(width) if occupancy[y, x]]
    result = np.zeros(occupancy.shape, dtype=bool)
    for y in range(height):
        for x in range(width):
            if occupancy[y, x]:
                continue
            result[y, x] = any(
                math.hypot((x - ox) * resolution, (y - oy) * resolution) <= radius
                for ox, oy in obstacles
            )
    return result


# -- text grids, cell by cell ----------
def read_text_grid(
    content: str,
) -> tuple[np.ndarray, dict[str, tuple[int, int]]] | tuple[int, int, str]:
    """A text grid read one character at a time, as a person would check it.

    Returns ``(occupancy [y, x] with row 0 at the bottom, {"S": (x, y), "G": (x, y)})``,
    or, for a bad file, ``(line, column, found)`` of the first problem in reading order.
    Only for well-formed line endings and non-empty first rows (what the tests generate).
    """
    rows = [row.rstrip(" \t") for row in content.split("\n")]
    while rows and rows[-1] == "":
        rows.pop()
    width, height = len(rows[0]), len(rows)
    occupancy = np.zeros((height, width), dtype=bool)
    marks: dict[str, tuple[int, int]] = {}
    for number, row in enumerate(rows, start=1):
        if len(row) != width:
            return (number, min(len(row), width) + 1, f"a row of {len(row)} characters")
        for column, char in enumerate(row, start=1):
            x, y = column - 1, height - number
            if char == "#":
                occupancy[y, x] = True
            elif char in "SG":
                if char in marks:
                    return (number, column, f"a second '{char}'")
                marks[char] = (x, y)
            elif char != ".":
                return (number, column, repr(char))
    return occupancy, marks
