"""Fuzzing: valid files, mutated, must load or raise MapFormatError, and nothing else."""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Callable
from pathlib import Path

import imageio.v3 as iio
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import maps
from maps.errors import MapFormatError
from planner.grid import GridMap

_GRID = GridMap(np.array([[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0]], dtype=bool), 0.5)

DESCRIPTION = b"""\
name: fuzz
width: 6
height: 5
resolution: 0.5
obstacles:
  - {type: rectangle, min: [0, 1.6], max: [2, 1.9]}
  - {type: circle, center: [1.75, 0.75], radius: 0.2}
  - {type: polygon, points: [[0.2, 0.2], [1.2, 0.3], [0.4, 1.1]]}
  - {type: segment, start: [0, 2.4], end: [3, 2.2]}
  - {type: cells, cells: [[5, 4]]}
  - {type: cell_rectangle, min: [4, 0], max: [5, 1], clear: true}
pairs:
  - {name: a, start: [5, 3], goal: [5, 0]}
"""

ROS_YAML = b"""\
image: m.pgm
mode: trinary
resolution: 0.05
origin: [-1.0, 2.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.25
"""

MAP = b"type octile\r\nheight 3\r\nwidth 4\r\nmap\r\n@.T.\r\n..W.\r\n.GS@"
SCEN = b"version 1\n0\tm.map\t4\t3\t1\t0\t3\t2\t3.41421356\n1\tm.map\t4\t3\t0\t2\t3\t2\t3\n"


def _samples() -> dict[str, bytes]:
    return {
        "m.txt": b"#..S\n.#..\n...G\n",
        "m.map": MAP,
        "d.yaml": DESCRIPTION,
        "d.json": b'{"width": 3, "height": 2, "obstacles": [{"type": "circle", '
        b'"center": [1.5, 1.5], "radius": 0.4}], "pairs": [{"start": [0, 0], "goal": [2, 0]}]}',
        "m.png": iio.imwrite(
            "<bytes>", np.where(_GRID.occupancy, 0, 255).astype(np.uint8), extension=".png"
        ),
        "m.pgm": iio.imwrite(
            "<bytes>", np.where(_GRID.occupancy, 0, 254).astype(np.uint8), extension=".pgm"
        ),
        "m.npy": _npy_bytes(),
    }


def _npy_bytes() -> bytes:
    import io

    stream = io.BytesIO()
    np.save(stream, _GRID.occupancy.astype(np.uint8))
    return stream.getvalue()


SAMPLES = _samples()

# A mutation: (kind, position fraction, byte). Several per example.
mutation = st.tuples(
    st.sampled_from(["flip", "insert", "delete", "truncate", "duplicate"]),
    st.floats(0, 1, allow_nan=False),
    st.integers(0, 255),
)
interesting = st.sampled_from(list(b"\n\r\t :-[]{},.#@0123456789eE\x00\xff"))


def mutate(data: bytes, mutations: list[tuple[str, float, int]]) -> bytes:
    buffer = bytearray(data)
    for kind, where, value in mutations:
        index = min(int(where * len(buffer)), max(len(buffer) - 1, 0))
        if kind == "flip" and buffer:
            buffer[index] = value
        elif kind == "insert":
            buffer.insert(index, value)
        elif kind == "delete" and buffer:
            del buffer[index]
        elif kind == "truncate":
            del buffer[index:]
        elif kind == "duplicate":
            buffer[index:index] = buffer[index : index + 8]
    return bytes(buffer)


def _only_map_format_errors(action: Callable[[], object]) -> None:
    with contextlib.suppress(MapFormatError):  # the one allowed failure
        action()


mutations = st.lists(
    st.one_of(mutation, st.tuples(st.just("flip"), st.floats(0, 1), interesting)),
    min_size=1,
    max_size=6,
)


@settings(suppress_health_check=[HealthCheck.too_slow], max_examples=150)
@given(st.sampled_from(sorted(SAMPLES)), mutations)
def test_mutated_map_files_raise_only_map_format_error(
    name: str, changes: list[tuple[str, float, int]]
) -> None:
    data = mutate(SAMPLES[name], changes)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(data)
        _only_map_format_errors(lambda: maps.open_map(path))


@settings(max_examples=80)
@given(mutations, st.booleans())
def test_mutated_ros_yaml_and_image_raise_only_map_format_error(
    changes: list[tuple[str, float, int]], mutate_image: bool
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.yaml"
        image = SAMPLES["m.pgm"]
        path.write_bytes(ROS_YAML if mutate_image else mutate(ROS_YAML, changes))
        (Path(folder) / "m.pgm").write_bytes(mutate(image, changes) if mutate_image else image)
        _only_map_format_errors(lambda: maps.open_map(path))


@settings(max_examples=80)
@given(mutations)
def test_mutated_scenarios_raise_only_map_format_error(
    changes: list[tuple[str, float, int]],
) -> None:
    grid = maps.load(_write_temp("m.map", MAP))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.map.scen"
        path.write_bytes(mutate(SCEN, changes))
        _only_map_format_errors(lambda: maps.load_scenarios(path, grid=grid))


_TEMP = tempfile.TemporaryDirectory()


def _write_temp(name: str, data: bytes) -> Path:
    path = Path(_TEMP.name) / name
    if not path.exists():
        path.write_bytes(data)
    return path


def test_the_unmutated_samples_load() -> None:
    # Otherwise the fuzzing above would only ever exercise error paths.
    with tempfile.TemporaryDirectory() as folder:
        for name, data in SAMPLES.items():
            (Path(folder) / name).write_bytes(data)
            assert maps.open_map(Path(folder) / name).grid.width >= 3, name
        (Path(folder) / "r.yaml").write_bytes(ROS_YAML)
        (Path(folder) / "m.pgm").write_bytes(SAMPLES["m.pgm"])
        # The sample image holds the array's rows top to bottom, so the map is its flip.
        expected = GridMap(_GRID.occupancy[::-1], 0.05)
        assert maps.open_map(Path(folder) / "r.yaml").grid == expected
    scenarios = maps.load_scenarios(_write_temp("m.map.scen", SCEN))
    assert [s.start for s in scenarios] == [(1, 2), (0, 0)]
