"""Exact rasterisation (paper Fig. 3) against a brute-force Fraction oracle."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from maps_oracles import (
    brute_mask,
    circle_touches,
    polygon_touches,
    segment_touches,
)

from maps import geometry

SHAPE = (7, 8)  # height, width
# Quarter-metre coordinates: exact in binary floating point, and they hit cell edges and corners
# often, which is where sampling rasterisers and sloppy comparisons go wrong.
coordinate = st.integers(min_value=-8, max_value=40).map(lambda q: q / 4)
resolution = st.sampled_from([1.0, 0.5, 1.25])
point = st.tuples(coordinate, coordinate)


def _q(p: tuple[float, float]) -> tuple[Fraction, Fraction]:
    return (Fraction(p[0]), Fraction(p[1]))


@given(point, point, resolution)
def test_segment_matches_oracle(a: tuple[float, float], b: tuple[float, float], res: float) -> None:
    expected = brute_mask(SHAPE, Fraction(res), lambda box: segment_touches(_q(a), _q(b), box))
    got = geometry.rasterize_segment(a, b, SHAPE, res)
    assert np.array_equal(got, expected), (a, b, res)


@given(point, st.integers(min_value=0, max_value=16).map(lambda q: q / 4), resolution)
def test_circle_matches_oracle(center: tuple[float, float], radius: float, res: float) -> None:
    expected = brute_mask(
        SHAPE, Fraction(res), lambda box: circle_touches(_q(center), Fraction(radius), box)
    )
    got = geometry.rasterize_circle(center, radius, SHAPE, res)
    assert np.array_equal(got, expected), (center, radius, res)


@given(st.lists(point, min_size=3, max_size=7), resolution)
def test_polygon_matches_oracle(points: list[tuple[float, float]], res: float) -> None:
    polygon = [_q(p) for p in points]
    expected = brute_mask(SHAPE, Fraction(res), lambda box: polygon_touches(polygon, box))
    got = geometry.rasterize_polygon(points, SHAPE, res)
    assert np.array_equal(got, expected), (points, res)


@given(point, point, resolution)
def test_rectangle_matches_oracle(
    a: tuple[float, float], b: tuple[float, float], res: float
) -> None:
    lower = (min(a[0], b[0]), min(a[1], b[1]))
    upper = (max(a[0], b[0]), max(a[1], b[1]))
    corners = [lower, (upper[0], lower[1]), upper, (lower[0], upper[1])]
    polygon = [_q(p) for p in corners]
    expected = brute_mask(SHAPE, Fraction(res), lambda box: polygon_touches(polygon, box))
    assert np.array_equal(geometry.rasterize_rectangle(lower, upper, SHAPE, res), expected)


def test_boundary_contact_marks_the_neighbouring_cell() -> None:
    # A 1 m square exactly on cell (2, 3) also touches its 8 neighbours' edges and corners.
    mask = geometry.rasterize_rectangle((2.0, 3.0), (3.0, 4.0), SHAPE, 1.0)
    assert mask.sum() == 9
    assert mask[2:5, 1:4].all()
    # Strictly inside one cell: only that cell.
    inner = geometry.rasterize_rectangle((2.1, 3.1), (2.9, 3.9), SHAPE, 1.0)
    assert np.argwhere(inner).tolist() == [[3, 2]]


def test_concave_polygon_leaves_its_notch_free() -> None:
    # A U shape (concave): cells inside the notch stay free, the arms are marked.
    u_shape = [
        (0.5, 0.5),
        (6.5, 0.5),
        (6.5, 5.5),
        (4.5, 5.5),
        (4.5, 2.5),
        (2.5, 2.5),
        (2.5, 5.5),
        (0.5, 5.5),
    ]
    mask = geometry.rasterize_polygon(u_shape, SHAPE, 1.0)
    assert not mask[4, 3]  # cell (3, 4): in the notch, 0.5 m from both arms
    assert mask[4, 1] and mask[4, 5] and mask[1, 3]


def test_polygon_grazing_a_corner_marks_all_four_cells() -> None:
    # A triangle whose vertex is exactly the corner shared by cells (2,2), (3,2), (2,3), (3,3).
    mask = geometry.rasterize_polygon([(3.0, 3.0), (5.5, 3.5), (5.5, 5.5)], SHAPE, 1.0)
    assert mask[2, 2] and mask[2, 3] and mask[3, 2] and mask[3, 3]


def test_shapes_beyond_the_map_are_clipped() -> None:
    assert not geometry.rasterize_circle((-5.0, -5.0), 1.0, SHAPE, 1.0).any()
    mask = geometry.rasterize_segment((-10.0, 0.5), (100.0, 0.5), SHAPE, 1.0)
    assert mask[0].all() and mask.sum() == SHAPE[1]
