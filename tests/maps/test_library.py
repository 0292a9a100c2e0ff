"""The built-in library: every map lists, loads, and has free, connected start/goal pairs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from maps_oracles import reachable

import maps
from maps import build_library, library
from maps.errors import MapFormatError

PAPER = ("paper-exp1", "paper-exp2", "paper-low", "paper-medium", "paper-high")
CLASSICS = ("u-trap", "maze", "rooms", "narrow-corridor")


def test_the_issue_names_are_all_there() -> None:
    assert set(PAPER + CLASSICS) <= set(maps.library_names())


@pytest.mark.parametrize("name", PAPER + CLASSICS)
def test_every_pair_is_free_and_connected_without_corner_cutting(name: str) -> None:
    loaded = maps.open_map(name)
    assert loaded.pairs, name
    assert loaded.name == name and loaded.source == f"library:{name}"
    for pair in loaded.pairs:
        assert loaded.grid.is_free(pair.start) and loaded.grid.is_free(pair.goal), pair
        assert reachable(loaded.grid.blocked, pair.start, pair.goal), pair


@pytest.mark.parametrize("name", PAPER)
def test_paper_maps_say_they_are_ours(name: str) -> None:
    text = maps.open_map(name).description
    assert "does not publish" in text and "not tuned" in text


def test_paper_experiment_shapes_and_table3_groups() -> None:
    assert maps.load("paper-exp1").shape == (30, 30)
    exp2 = maps.open_map("paper-exp2")
    assert exp2.grid.shape == (50, 50)
    assert [(p.start, p.goal) for p in exp2.pairs] == [
        ((2, 2), (18, 20)),
        ((16, 30), (49, 47)),
        ((26, 2), (48, 48)),
        ((38, 49), (3, 3)),
        ((3, 48), (48, 2)),
    ]
    levels = [maps.open_map(f"paper-{level}") for level in ("low", "medium", "high")]
    assert len({(m.default_pair.start, m.default_pair.goal) for m in levels if m.default_pair}) == 1
    densities = [m.grid.occupancy.mean() for m in levels]
    assert densities == sorted(densities) and densities[0] < densities[-1]


def test_generated_library_files_follow_from_their_recipes() -> None:
    # The frozen files must be what maps/build_library.py says made them.
    for recipe in build_library.RECIPES:
        _, grid = build_library.build(recipe)
        assert maps.load(library.LIBRARY_DIR / recipe.file) == grid, recipe.file


def test_narrow_corridor_closes_when_inflated() -> None:
    loaded = maps.open_map("narrow-corridor")
    pair = loaded.default_pair
    assert pair is not None
    inflated = maps.inflate(loaded.grid, 1.0)
    assert not reachable(inflated.blocked, pair.start, pair.goal)


@pytest.mark.parametrize(
    "name",
    ["../library/paper-exp1.txt", "/etc/passwd", "paper-exp1/../../x", "PAPER-EXP1", "paper_exp1"],
)
def test_names_never_reach_paths_outside_the_library(name: str) -> None:
    assert not (library.is_name(name) and name not in maps.library_names())
    with pytest.raises((MapFormatError, KeyError)):
        library.entry(name)


def test_unknown_bare_name_lists_the_library(tmp_path: Path) -> None:
    old = Path.cwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(MapFormatError, match="paper-exp1"):
            maps.load("no-such-map")
    finally:
        os.chdir(old)


def test_index_files_all_live_in_the_library_folder() -> None:
    for name in maps.library_names():
        entry = library.entry(name)
        assert entry.path.parent == library.LIBRARY_DIR and entry.path.is_file()
