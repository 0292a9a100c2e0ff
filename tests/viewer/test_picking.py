"""Pointer → cell: ray picking against brute geometry, rectangles against a pinhole model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner.grid import GridMap
from viewer.picking import (
    project_points,
    quaternion_matrix,
    ray_floor_point,
    ray_to_cell,
    rect_to_cells,
)

GRID = GridMap(np.zeros((20, 30), dtype=bool), resolution=0.5)


def look_at_wxyz(position: np.ndarray, target: np.ndarray) -> tuple[float, ...]:
    """An OpenCV camera (x right, y down, z forward) at ``position`` looking at ``target``.

    Built from the rotation matrix by the textbook (Shepperd) conversion, independently
    of viewer.picking, with world +z as "up".
    """
    z = target - position
    z = z / np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0])
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.stack([x, y, z], axis=1)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        return (
            0.25 * s,
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
        )
    i = int(np.argmax(np.diag(m)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[0] = (m[k, j] - m[j, k]) / s
    q[1 + i] = 0.25 * s
    q[1 + j] = (m[j, i] + m[i, j]) / s
    q[1 + k] = (m[k, i] + m[i, k]) / s
    return tuple(q)


def test_quaternion_matrix_matches_a_look_at_camera() -> None:
    position, target = np.array([1.0, -4.0, 6.0]), np.array([7.0, 5.0, 0.0])
    rotation = quaternion_matrix(look_at_wxyz(position, target))
    forward = (target - position) / np.linalg.norm(target - position)
    np.testing.assert_allclose(rotation[:, 2], forward, atol=1e-12)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.05, 14.95),
    st.floats(0.05, 9.95),
    st.floats(-20, 35),
    st.floats(-20, 30),
    st.floats(0.5, 40),
)
def test_a_ray_through_a_floor_point_picks_that_cell(
    px: float, py: float, ox: float, oy: float, oz: float
) -> None:
    res = GRID.resolution
    # Keep away from cell borders, where rounding may pick either neighbour.
    assume(min(px % res, res - px % res) > 1e-6 and min(py % res, res - py % res) > 1e-6)
    origin = np.array([ox, oy, oz])
    direction = np.array([px, py, 0.0]) - origin
    assert ray_to_cell(origin, direction, GRID) == (int(px // res), int(py // res))
    assert ray_to_cell(origin, direction * 7.5, GRID) == (int(px // res), int(py // res))


def test_rays_that_miss_the_map_pick_nothing() -> None:
    assert ray_to_cell((5, 5, 10), (0, 0, 1), GRID) is None  # points up
    assert ray_to_cell((5, 5, 10), (1, 0, 0), GRID) is None  # parallel to the floor
    assert ray_to_cell((5, 5, 10), (1, 0, -0.1), GRID) is None  # lands at x = 105 m
    assert ray_to_cell((-3, 5, 10), (0, 0, -1), GRID) is None  # left of the map
    assert ray_floor_point((2, 3, 4), (0, 0, -2)) == (2.0, 3.0)
    assert ray_to_cell((1.2, 0.7, 2.0), (0, 0, -1), GRID, plane_z=1.0) == (2, 1)
    with pytest.raises(ValueError, match="ray origin"):
        ray_to_cell((1, 2), (0, 0, -1), GRID)
    with pytest.raises(ValueError, match="ray direction"):
        ray_to_cell((1, 2, 3), (0, float("nan"), -1), GRID)


def test_top_down_rectangle_selects_the_cells_inside_the_world_rectangle() -> None:
    # Straight down from 20 m above the map's centre: screen u grows with world x, and
    # screen v (down) grows as world y falls. Brute force: which centres fall inside.
    grid = GridMap(np.zeros((20, 30), dtype=bool), resolution=0.5)
    centre = np.array([7.5, 5.0])
    height, fov, aspect = 20.0, 0.9, 1.6
    half_h = height * math.tan(fov / 2)
    half_w = half_h * aspect
    wxyz = (0.0, 1.0, 0.0, 0.0)  # 180° about x: camera z = world -z, camera y = world -y
    u0, v0, u1, v1 = 0.3, 0.45, 0.62, 0.8
    expected = []
    for y in range(grid.height):
        for x in range(grid.width):
            cx, cy = (x + 0.5) * 0.5, (y + 0.5) * 0.5
            u = 0.5 + (cx - centre[0]) / (2 * half_w)
            v = 0.5 - (cy - centre[1]) / (2 * half_h)
            if u0 < u < u1 and v0 < v < v1:
                expected.append((x, y))
    position = (centre[0], centre[1], height)
    got = rect_to_cells(
        (u1, v1), (u0, v0), grid, position=position, wxyz=wxyz, fov=fov, aspect=aspect
    )
    assert expected and got == expected


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-10, 25),
    st.floats(-15, 0),
    st.floats(3, 30),
    st.floats(0.4, 1.6),
    st.floats(0.5, 2.5),
)
def test_projection_and_ray_picking_agree(
    ox: float, oy: float, oz: float, fov: float, aspect: float
) -> None:
    """A cell centre projected to the screen, cast back through the camera, lands on that cell."""
    position = np.array([ox, oy, oz])
    target = np.array([7.5, 5.0, 0.0])
    wxyz = look_at_wxyz(position, target)
    rotation = quaternion_matrix(wxyz)
    ys, xs = np.mgrid[0 : GRID.height, 0 : GRID.width]
    centres = np.stack([(xs.ravel() + 0.5) * 0.5, (ys.ravel() + 0.5) * 0.5, 0 * xs.ravel()], 1)
    screen, in_front = project_points(centres, position, wxyz, fov, aspect)
    tan_half = math.tan(fov / 2)
    for i in np.flatnonzero(in_front)[::37]:
        u, v = screen[i]
        camera_dir = np.array([(2 * u - 1) * tan_half * aspect, (2 * v - 1) * tan_half, 1.0])
        cell = ray_to_cell(position, rotation @ camera_dir, GRID)
        assert cell == (int(xs.ravel()[i]), int(ys.ravel()[i]))


def test_rectangle_over_the_whole_screen_holds_exactly_the_visible_centres() -> None:
    position = np.array([6.0, 2.0, 3.0])
    wxyz = look_at_wxyz(position, np.array([7.5, 8.0, 0.0]))
    fov, aspect = 0.6, 1.5
    cells = rect_to_cells(
        (0, 0), (1, 1), GRID, position=position, wxyz=wxyz, fov=fov, aspect=aspect
    )
    ys, xs = np.mgrid[0 : GRID.height, 0 : GRID.width]
    centres = np.stack([(xs.ravel() + 0.5) * 0.5, (ys.ravel() + 0.5) * 0.5, 0 * xs.ravel()], 1)
    # Independent visibility test: the angle to the centre within the half-fovs.
    rotation = quaternion_matrix(wxyz)
    local = (centres - position) @ rotation
    visible = (
        (local[:, 2] > 0)
        & (np.abs(local[:, 0] / local[:, 2]) < math.tan(fov / 2) * aspect)
        & (np.abs(local[:, 1] / local[:, 2]) < math.tan(fov / 2))
    )
    expected = [(int(xs.ravel()[i]), int(ys.ravel()[i])) for i in np.flatnonzero(visible)]
    assert 0 < len(cells) < GRID.width * GRID.height
    assert cells == expected


def test_a_camera_behind_the_points_selects_nothing() -> None:
    wxyz = look_at_wxyz(np.array([7.5, 5.0, 10.0]), np.array([7.5, 5.0, 20.0]))  # looks up
    cells = rect_to_cells(
        (0, 0), (1, 1), GRID, position=(7.5, 5.0, 10.0), wxyz=wxyz, fov=1.0, aspect=1.0
    )
    assert cells == []


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fov": 0.0}, "fov"),
        ({"fov": 4.0}, "fov"),
        ({"aspect": -1.0}, "aspect"),
        ({"wxyz": (0, 0, 0, 0)}, "cannot be zero"),
        ({"wxyz": (1, 0, 0)}, "4 finite numbers"),
    ],
)
def test_bad_cameras_are_refused_with_the_value(kwargs: dict[str, object], message: str) -> None:
    camera: dict[str, object] = {"position": (0, 0, 5), "wxyz": (0, 1, 0, 0), "fov": 1.0}
    camera["aspect"] = 1.0
    camera.update(kwargs)
    with pytest.raises(ValueError, match=message):
        rect_to_cells((0, 0), (1, 1), GRID, **camera)  # type: ignore[arg-type]
