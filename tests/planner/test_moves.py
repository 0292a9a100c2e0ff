"""The move table and the child-node rules of Fig. 7 (paper §3.3)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from planner.grid import Cell, GridMap
from planner.moves import (
    CHILD_RULES,
    MOVE_BY_NUMBER,
    MOVES,
    SQRT2,
    children,
    free_test,
    is_legal_step,
    removed_children,
)

# The paper's Fig. 7 numbering, written out independently of planner.moves.
POSITION = {
    1: (-1, 1),
    2: (0, 1),
    3: (1, 1),
    4: (1, 0),
    5: (1, -1),
    6: (0, -1),
    7: (-1, -1),
    8: (-1, 0),
}


def grid_with_obstacles_at(positions: set[int]) -> GridMap:
    """A 3×3 grid, parent at the centre (1, 1), obstacles at the given Fig. 7 positions."""
    occupancy = np.zeros((3, 3), dtype=bool)
    for number in positions:
        dx, dy = POSITION[number]
        occupancy[1 + dy, 1 + dx] = True
    return GridMap(occupancy)


def child_positions(grid: GridMap, corner_cutting: bool) -> list[int]:
    offsets = {offset: number for number, offset in POSITION.items()}
    return [
        offsets[(child[0] - 1, child[1] - 1)]
        for child, _ in children(free_test(grid), (1, 1), corner_cutting)
    ]


def test_moves_follow_the_papers_numbering_order_and_costs() -> None:
    assert [move.number for move in MOVES] == list(range(1, 9))
    assert [(move.dx, move.dy) for move in MOVES] == [POSITION[n] for n in range(1, 9)]
    for move in MOVES:
        expected = math.sqrt(2.0) if move.dx and move.dy else 1.0
        assert move.cost == expected
    assert math.sqrt(2.0) == SQRT2
    assert [MOVE_BY_NUMBER[n].move_class for n in range(1, 9)] == [
        "III", "I", "III", "II", "III", "I", "III", "II",
    ]  # fmt: skip


@pytest.mark.parametrize(
    ("obstacle", "also_removed"),
    [
        (2, {1, 3}),
        (6, {5, 7}),
        (8, {1, 7}),
        (4, {3, 5}),
        (1, set()),
        (3, set()),
        (5, set()),
        (7, set()),
    ],
)
def test_each_case_of_fig_7(obstacle: int, also_removed: set[int]) -> None:
    grid = grid_with_obstacles_at({obstacle})
    expected = [n for n in range(1, 9) if n != obstacle and n not in also_removed]
    assert child_positions(grid, corner_cutting=False) == expected
    assert removed_children({obstacle}) == frozenset({obstacle} | also_removed)
    # The traditional rule only drops the obstacle itself.
    assert child_positions(grid, corner_cutting=True) == [n for n in range(1, 9) if n != obstacle]


def test_rules_combine_over_every_obstacle_pattern() -> None:
    # All 256 patterns around the parent: a diagonal survives iff it and both its sides are free.
    for count in range(9):
        for obstacles in itertools.combinations(range(1, 9), count):
            grid = grid_with_obstacles_at(set(obstacles))
            blocked = set(obstacles)
            expected = []
            for n in range(1, 9):
                dx, dy = POSITION[n]
                if n in blocked:
                    continue
                sides = {m for m, offset in POSITION.items() if offset in {(dx, 0), (0, dy)}} - {n}
                if dx and dy and sides & blocked:
                    continue
                expected.append(n)
            assert child_positions(grid, corner_cutting=False) == expected, obstacles
            assert sorted(set(range(1, 9)) - set(expected)) == sorted(removed_children(blocked))


def test_child_rules_table_is_the_papers() -> None:
    assert CHILD_RULES == {2: (1, 3), 6: (5, 7), 8: (1, 7), 4: (3, 5)}
    # Each diagonal's two sides are its cardinal neighbours (dx, 0) and (0, dy), and
    # the rules remove exactly the diagonals an obstacle is a side of.
    for move in MOVES:
        if move.dx and move.dy:
            sides = {POSITION[n] for n in move.sides}
            assert sides == {(move.dx, 0), (0, move.dy)}
        else:
            assert move.sides == ()
    for position, removed in CHILD_RULES.items():
        assert set(removed) == {m.number for m in MOVES if position in m.sides}


def test_off_map_counts_as_obstacle() -> None:
    grid = GridMap(np.zeros((2, 2), dtype=bool))
    corner: Cell = (0, 0)
    assert [c for c, _ in children(free_test(grid), corner, False)] == [(0, 1), (1, 1), (1, 0)]
    is_free = free_test(grid)
    assert not is_free((-1, 0)) and not is_free((0, 2)) and is_free((1, 1))


def test_is_legal_step() -> None:
    grid = grid_with_obstacles_at({2})  # obstacle above the centre
    assert not is_legal_step(grid, (1, 1), (0, 2), corner_cutting=False)  # position 1 cut
    assert is_legal_step(grid, (1, 1), (0, 2), corner_cutting=True)
    assert not is_legal_step(grid, (1, 1), (1, 2), corner_cutting=True)  # into the obstacle
    assert not is_legal_step(grid, (1, 1), (1, 1), corner_cutting=True)  # not a move
    assert not is_legal_step(grid, (0, 0), (2, 0), corner_cutting=True)  # two cells
