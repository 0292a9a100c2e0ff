"""Rebuild the generated data files of the built-in library (a maintainer's tool).

The built-in maps are frozen data files in ``maps/library/``; this script
records how the generated ones were made, so anyone can check that they follow
from the stated seeds (``tests/maps/test_library.py`` does, on every run).
Hand-drawn maps (``paper-exp1``, ``paper-exp2``, ``u-trap``, ``narrow-corridor``)
are not touched.

For each seeded map the seed is the *first* one, counting from 0, for which
the map's start and goal are free and connected; nothing else is searched for
(in particular, no seed was chosen for how the planners do on it).

Run ``python -m maps.build_library`` to rewrite the files, or
``python -m maps.build_library --check`` to compare them.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from typing import Any

from maps.generators import connected, generate
from maps.library import LIBRARY_DIR
from maps.text import format_grid
from planner.grid import Cell, GridMap


@dataclass(frozen=True)
class Recipe:
    """How one generated library map is made."""

    file: str
    kind: str
    width: int
    height: int
    start: Cell
    goal: Cell
    params: dict[str, Any] = field(default_factory=dict)


PAPER_START = (1, 1)
PAPER_GOAL = (28, 28)

RECIPES = (
    Recipe("paper-low.txt", "clutter", 30, 30, PAPER_START, PAPER_GOAL, {"complexity": "low"}),
    Recipe(
        "paper-medium.txt", "clutter", 30, 30, PAPER_START, PAPER_GOAL, {"complexity": "medium"}
    ),
    Recipe("paper-high.txt", "clutter", 30, 30, PAPER_START, PAPER_GOAL, {"complexity": "high"}),
    Recipe("maze.txt", "maze", 31, 31, (0, 0), (30, 30), {"corridor_width": 1}),
    Recipe("rooms.txt", "rooms", 39, 39, (1, 1), (37, 37), {"room_size": 9, "door_width": 2}),
)


def build(recipe: Recipe) -> tuple[int, GridMap]:
    """The first seed (from 0) whose map has the recipe's start and goal connected, and the map."""
    for seed in range(1000):
        grid = generate(
            recipe.kind,
            recipe.width,
            recipe.height,
            seed=seed,
            keep_free=(recipe.start, recipe.goal),
            **recipe.params,
        )
        if connected(grid, recipe.start, recipe.goal):
            return seed, grid
    raise RuntimeError(
        f"no seed below 1000 connects {recipe.start} and {recipe.goal} in {recipe.file}"
    )


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` compare) every generated library file; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m maps.build_library", description=__doc__)
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    status = 0
    for recipe in RECIPES:
        seed, grid = build(recipe)
        text = format_grid(grid)
        target = LIBRARY_DIR / recipe.file
        if args.check:
            same = target.exists() and target.read_text(encoding="utf-8") == text
            print(f"{recipe.file}: seed {seed}: {'same' if same else 'DIFFERS'}")
            status |= 0 if same else 1
        else:
            target.write_text(text, encoding="utf-8")
            print(f"{recipe.file}: seed {seed}, {int(grid.occupancy.sum())} obstacle cells")
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
