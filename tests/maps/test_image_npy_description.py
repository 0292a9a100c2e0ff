"""Images, .npy arrays and JSON/YAML descriptions: semantics and errors."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

import maps
from maps import description, image, npy
from maps.errors import MapFormatError
from planner.grid import GridMap


# -- images -----------------------------------------------------------------------------
def test_dark_is_obstacle_with_threshold_and_flip(tmp_path: Path) -> None:
    pixels = np.array([[0, 100, 200], [255, 255, 127]], dtype=np.uint8)  # top row first
    iio.imwrite(tmp_path / "a.png", pixels)
    assert maps.load(tmp_path / "a.png").occupancy.tolist() == [
        [False, False, True],
        [True, True, False],
    ]
    assert maps.load(tmp_path / "a.png", threshold=50).occupancy.tolist() == [
        [False, False, False],
        [True, False, False],
    ]


def test_colour_and_16_bit_images_use_mean_brightness(tmp_path: Path) -> None:
    rgb = np.array([[[255, 0, 0], [255, 255, 0]]], dtype=np.uint8)  # means 85 and 170
    iio.imwrite(tmp_path / "c.png", rgb)
    assert maps.load(tmp_path / "c.png").occupancy.tolist() == [[True, False]]
    deep = np.array([[1000, 60000]], dtype=np.uint16)  # 3.9 and 233 on the 8-bit scale
    iio.imwrite(tmp_path / "d.png", deep)
    assert maps.load(tmp_path / "d.png").occupancy.tolist() == [[True, False]]


def test_image_errors(tmp_path: Path) -> None:
    (tmp_path / "x.png").write_bytes(b"\x89PNG\r\n\x1a\n truncated")
    with pytest.raises(MapFormatError, match="an image"):
        maps.load(tmp_path / "x.png")
    iio.imwrite(tmp_path / "ok.png", np.zeros((2, 2), np.uint8))
    with pytest.raises(MapFormatError, match="threshold"):
        maps.load(tmp_path / "ok.png", threshold=300)


def test_written_image_is_black_on_white(tmp_path: Path) -> None:
    grid = GridMap(np.array([[True, False], [False, False]]))
    maps.save(grid, tmp_path / "g.png")
    assert iio.imread(tmp_path / "g.png").tolist() == [[255, 255], [0, 255]]


# -- npy ---------------------------------------------------------------------------------
def test_npy_keeps_inflation_and_is_not_flipped(tmp_path: Path) -> None:
    grid = GridMap(np.array([[True, False, False]]), inflated=np.array([[False, True, False]]))
    maps.save(grid, tmp_path / "g.npy")
    assert np.load(tmp_path / "g.npy").tolist() == [[1, 2, 0]]
    assert maps.load(tmp_path / "g.npy") == grid


@pytest.mark.parametrize(
    ("array", "match"),
    [
        (np.zeros((2, 2, 2), np.uint8), "2-D"),
        (np.zeros((2, 2), np.float64), "dtype float64"),
        (np.array([[0, 3]], np.int64), "the value 3"),
    ],
)
def test_npy_errors(tmp_path: Path, array: np.ndarray, match: str) -> None:
    np.save(tmp_path / "a.npy", array)
    with pytest.raises(MapFormatError, match=match):
        maps.load(tmp_path / "a.npy")


def test_npy_object_arrays_are_never_unpickled(tmp_path: Path) -> None:
    np.save(tmp_path / "o.npy", np.array([[object()]], dtype=object), allow_pickle=True)
    with pytest.raises(MapFormatError, match="dtype object"):
        maps.load(tmp_path / "o.npy")


# -- descriptions --------------------------------------------------------------------------
EXAMPLE = """\
name: office
description: two rooms
width: 10
height: 6
resolution: 0.5
obstacles:
  - {type: rectangle, min: [0, 1.6], max: [5, 1.9]}
  - {type: rectangle, min: [2.1, 1.6], max: [2.4, 1.9], clear: true}
  - {type: circle, center: [3.75, 0.75], radius: 0.2}
  - {type: cells, cells: [[0, 5]]}
  - {type: cell_rectangle, min: [8, 4], max: [9, 5]}
pairs:
  - {name: across, start: [0, 0], goal: [6, 5]}
"""


def test_description_example() -> None:
    loaded = description.parse(EXAMPLE)
    grid = loaded.grid
    assert (grid.width, grid.height, grid.resolution) == (10, 6, 0.5)
    # The wall [0, 5] × [1.6, 1.9] m touches row 3 (1.5-2.0 m) and columns 0-10 (10 touches at
    # x = 5.0 m, but the map has columns 0-9); the door frees column 4 (2.0-2.5 m).
    assert grid.occupancy[3].tolist() == [True] * 4 + [False] + [True] * 5
    # The circle around (3.75, 0.75) m, radius 0.2, lies inside cell (7, 1).
    assert grid.occupancy[0:3, 6:9].tolist() == [[False] * 3, [False, True, False], [False] * 3]
    assert grid.occupancy[5, 0] and grid.occupancy[4:6, 8:10].all()
    assert loaded.pairs == (maps.StartGoal("across", (0, 0), (6, 5)),)
    assert (loaded.name, loaded.description) == ("office", "two rooms")


def test_json_description_equals_the_yaml_one(tmp_path: Path) -> None:
    import yaml

    (tmp_path / "d.json").write_text(json.dumps(yaml.safe_load(EXAMPLE)))
    (tmp_path / "d.yaml").write_text(EXAMPLE)
    from_json, from_yaml = maps.open_map(tmp_path / "d.json"), maps.open_map(tmp_path / "d.yaml")
    assert from_json.grid == from_yaml.grid
    assert (from_json.name, from_json.pairs) == (from_yaml.name, from_yaml.pairs)


@pytest.mark.parametrize(
    ("edit", "found"),
    [
        (("width: 10", "width: 10.5"), "width: 10.5"),
        (("type: circle", "type: blob"), "obstacles[2]: type 'blob'"),
        (("radius: 0.2", "radius: -1"), "obstacles[2]: radius = -1.0"),
        (("goal: [6, 5]", "goal: [8, 5]"), "pairs[0]: goal (8, 5) on an obstacle"),
        (("goal: [6, 5]", "goal: [60, 5]"), "pairs[0]: goal (60, 5)"),
        (("name: office", "nam: office"), "the key 'nam'"),
        (("[0, 5]]", "[0, 5, 1]]"), "obstacles[3]: cells = [0, 5, 1]"),
    ],
)
def test_description_errors_name_the_item(edit: tuple[str, str], found: str) -> None:
    text = EXAMPLE.replace(*edit)
    with pytest.raises(MapFormatError) as caught:
        description.parse(text, Path("d.yaml"))
    assert caught.value.found == found
    assert caught.value.line is not None


def test_yaml_syntax_error_has_a_line() -> None:
    with pytest.raises(MapFormatError) as caught:
        description.parse("width: 3\nheight: [4\n", Path("d.yaml"))
    assert caught.value.line is not None and caught.value.expected == "valid YAML"


def test_npy_image_helpers_agree() -> None:
    grid = GridMap(np.array([[True, False]]), inflated=np.array([[False, True]]))
    assert npy.to_array(grid).tolist() == [[1, 2]]
    assert image.to_pixels(grid).tolist() == [[0, 255]]  # inflation is not stored in images
