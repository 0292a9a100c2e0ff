"""Moving AI maps and scenarios: all 12 benchmark files, the flip, the quirks, the errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.csgraph
from maps_oracles import fast_no_corner_cutting_graph

import maps
from maps import movingai
from maps.errors import MapFormatError

# Sizes as stated in the benchmark folder's README (width, height, scenario count).
STATED = {
    "arena2": (281, 209, 910),
    "ht_chantry": (162, 141, 470),
    "AR0011SR": (512, 512, 1280),
    "Aftershock": (512, 512, 1920),
    "maze512-1-0": (512, 512, 12120),
    "maze512-32-0": (512, 512, 5760),
    "random512-10-0": (512, 512, 1780),
    "random512-40-0": (512, 512, 3060),
    "8room_000": (512, 512, 2140),
    "64room_000": (512, 512, 2030),
    "Berlin_0_512": (512, 512, 1870),
    "Boston_0_256": (256, 256, 950),
}

# Printed precision of the older scenario files (see the folder's README).
TOLERANCE = 5.1e-3


def test_all_twelve_maps_and_scenarios_load_with_their_stated_sizes(movingai_dir: Path) -> None:
    for name, (width, height, count) in STATED.items():
        grid = maps.load(movingai_dir / f"{name}.map")
        assert (grid.width, grid.height) == (width, height), name
        scenarios = maps.load_scenarios(movingai_dir / f"{name}.map.scen", grid=grid)
        assert len(scenarios) == count, name
        # Every start and goal is passable in our (flipped) coordinates: a missed flip of the
        # map or of the scenario's y would put many of them on obstacles.
        assert all(grid.is_free(s.start) and grid.is_free(s.goal) for s in scenarios), name
        assert {(s.width, s.height) for s in scenarios} == {(width, height)}


@pytest.mark.parametrize("name", ["arena2", "Boston_0_256", "random512-40-0", "ht_chantry"])
def test_optimal_lengths_agree_with_csgraph_dijkstra(movingai_dir: Path, name: str) -> None:
    # Boston uses CRLF; random512-40-0 and ht_chantry are the older scenario vintage.
    grid = maps.load(movingai_dir / f"{name}.map")
    scenarios = maps.load_scenarios(movingai_dir / f"{name}.map.scen", grid=grid)
    sample = scenarios[:: max(1, len(scenarios) // 6)][:6]
    graph = fast_no_corner_cutting_graph(grid.occupancy)
    sources = [s.start[1] * grid.width + s.start[0] for s in sample]
    costs = scipy.sparse.csgraph.dijkstra(graph, directed=False, indices=sources)
    for row, scenario in zip(costs, sample, strict=True):
        got = row[scenario.goal[1] * grid.width + scenario.goal[0]]
        assert math.isclose(got, scenario.optimal_length, abs_tol=TOLERANCE), scenario


def test_berlin_crlf_without_final_newline(movingai_dir: Path) -> None:
    raw = (movingai_dir / "Berlin_0_512.map").read_bytes()
    assert b"\r\n" in raw and not raw.endswith(b"\n")  # the quirk is really there
    grid = maps.load(movingai_dir / "Berlin_0_512.map")
    assert grid.shape == (512, 512)
    # Same cells as the LF version of the same text.
    assert movingai.parse(raw.replace(b"\r\n", b"\n") + b"\n").grid == grid


ASYMMETRIC = b"type octile\nheight 3\nwidth 4\nmap\n@...\n....\n.T..\n"


def test_flip_on_an_asymmetric_map() -> None:
    grid = movingai.parse(ASYMMETRIC).grid
    # File row 0 (top) holds '@' at x = 0: ours is y = 2. File row 2 holds 'T' at x = 1: y = 0.
    assert sorted(map(tuple, np.argwhere(grid.occupancy).tolist())) == [(0, 1), (2, 0)]
    scenarios = movingai.parse_scenarios("version 1\n0\tm.map\t4\t3\t1\t0\t3\t2\t3.0\n")
    assert scenarios[0].start == (1, 2)  # file (1, 0): top row
    assert scenarios[0].goal == (3, 0)  # file (3, 2): bottom row
    assert grid.is_free(scenarios[0].start) and grid.is_free(scenarios[0].goal)


def test_write_read_round_trip_and_text(tmp_path: Path) -> None:
    loaded = movingai.parse(ASYMMETRIC)
    maps.save(loaded.grid, tmp_path / "a.map")
    # T is written as @ (both blocked): the same cells come back.
    assert (tmp_path / "a.map").read_bytes() == ASYMMETRIC.replace(b"T", b"@")
    assert maps.load(tmp_path / "a.map") == loaded.grid


def test_passable_and_blocked_characters() -> None:
    body = b"type octile\nheight 1\nwidth 7\nmap\n.GS@OTW\n"
    assert movingai.parse(body).grid.occupancy.tolist() == [[False] * 3 + [True] * 4]


@pytest.mark.parametrize(
    ("data", "line", "found"),
    [
        (b"type octile\nheight 3\n", 3, "the end of the file (truncated header)"),
        (b"type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6, "a row of 2 characters"),
        (b"type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", 6, "'x'"),
        (
            b"type octile\nheight 3\nwidth 3\nmap\n...\n...\n",
            7,
            "the end of the file after 2 of 3 rows",
        ),
        (b"type octile\nheight 1\nwidth 3\nmap\n...\n...\n", 6, "a row after the last one"),
        (b"type octile\nheight two\nwidth 3\nmap\n...\n", 2, "'two'"),
        (b"type grid\nheight 1\nwidth 1\nmap\n.\n", 1, "'grid'"),
    ],
)
def test_map_errors(data: bytes, line: int, found: str) -> None:
    with pytest.raises(MapFormatError) as caught:
        movingai.parse(data, Path("bad.map"))
    assert (caught.value.line, caught.value.found) == (line, found)
    assert "bad.map" in str(caught.value)


def test_scenario_size_that_disagrees_with_the_map_is_refused(tmp_path: Path) -> None:
    grid = movingai.parse(ASYMMETRIC).grid
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t5\t3\t0\t0\t1\t1\t1.4\n")
    with pytest.raises(MapFormatError, match="the map's size 4 × 3") as caught:
        maps.load_scenarios(tmp_path / "a.map.scen", grid=grid)
    assert caught.value.line == 2


@pytest.mark.parametrize(
    ("text", "line", "found"),
    [
        ("", 1, "an empty first line"),
        ("vers 1\n", 1, "'vers 1'"),
        ("version 1\n0 a.map 4 3 0 0 1\n", 2, "7 fields"),
        ("version 1\n0 a.map 4 3 0 x 1 1 1.0\n", 2, "start_y 'x' (field 6)"),
        ("version 1\n0 a.map 4 3 0 3 1 1 1.0\n", 2, "start (0, 3)"),
        ("version 1\n0 a.map 4 3 0 0 1 1 nan\n", 2, "optimal length 'nan'"),
    ],
)
def test_scenario_errors(text: str, line: int, found: str) -> None:
    with pytest.raises(MapFormatError) as caught:
        movingai.parse_scenarios(text, Path("s.scen"))
    assert (caught.value.line, caught.value.found) == (line, found)


def test_scen_extension_is_pointed_to_load_scenarios(tmp_path: Path) -> None:
    (tmp_path / "a.map.scen").write_text("version 1\n")
    with pytest.raises(MapFormatError, match="load_scenarios"):
        maps.load(tmp_path / "a.map.scen")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STATED))
def test_optimal_lengths_on_every_map(movingai_dir: Path, name: str) -> None:
    # 40 scenarios per map spread over the buckets, every map (run with --run-slow).
    grid = maps.load(movingai_dir / f"{name}.map")
    scenarios = maps.load_scenarios(movingai_dir / f"{name}.map.scen", grid=grid)
    sample = scenarios[:: max(1, len(scenarios) // 40)][:40]
    graph = fast_no_corner_cutting_graph(grid.occupancy)
    sources = [s.start[1] * grid.width + s.start[0] for s in sample]
    costs = scipy.sparse.csgraph.dijkstra(graph, directed=False, indices=sources)
    for row, scenario in zip(costs, sample, strict=True):
        got = row[scenario.goal[1] * grid.width + scenario.goal[0]]
        assert math.isclose(got, scenario.optimal_length, abs_tol=TOLERANCE), scenario
