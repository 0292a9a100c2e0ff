"""Route repair on the compiled kernel: :mod:`planner.route_repair`'s re-search, same result.

The corridor crop is the reference's (:func:`planner.route_repair.corridor_crop`);
the ``w = 1`` A* over it is :func:`planner.fast.kernel_best_first`, which agrees
with the generator's search event for event, so the repaired path and the counts
equal the reference's. Only batch plans (``record=False``) take this path: the
reference folds the re-search into its record, which the kernel does not.
"""

from __future__ import annotations

from planner.fast import kernel_best_first
from planner.grid import Cell, GridMap
from planner.route_repair import corridor_crop
from planner.search import BestFirstSetup

__all__ = ["kernel_repair"]


def kernel_repair(
    grid: GridMap, setup: BestFirstSetup, route: tuple[Cell, ...], start: Cell, goal: Cell
) -> tuple[tuple[Cell, ...], int, int]:
    """The repaired raw path, and the re-search's expanded and generated counts."""
    corridor = corridor_crop(grid, route)
    heuristic = setup.heuristic
    if not isinstance(heuristic, str):
        raise TypeError("the compiled repair needs a built-in heuristic")
    found = kernel_best_first(
        corridor.grid,
        corridor.local(start),
        corridor.local(goal),
        heuristic=heuristic,
        weight=1.0,
        corner_cutting=setup.corner_cutting,
        max_expansions=None,
        want_record=False,
    )
    return corridor.path_on_map(found.raw_path), found.expanded, found.generated
