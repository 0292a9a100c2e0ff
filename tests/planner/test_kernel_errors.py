"""Bad input to the kernel wrappers raises the named errors, with the value in the message."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from planner.errors import (
    GoalBlocked,
    GoalOutOfBounds,
    InvalidParameter,
    StartBlocked,
    StartOutOfBounds,
)
from planner.fast import kernel_best_first, kernel_smooth, kernel_theta_star
from planner.grid import GridMap

GRID = GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool))
OK: dict[str, Any] = {
    "heuristic": "euclidean",
    "weight": 1.0,
    "corner_cutting": False,
    "max_expansions": None,
    "want_record": False,
}


@pytest.mark.parametrize(
    ("start", "goal", "error", "text"),
    [
        ((3, 0), (2, 2), StartOutOfBounds, "(3, 0)"),
        ((0, 0), (0, -1), GoalOutOfBounds, "(0, -1)"),
        ((1, 1), (2, 2), StartBlocked, "(1, 1)"),
        ((0, 0), (1, 1), GoalBlocked, "(1, 1)"),
    ],
)
def test_bad_cells_raise_named_errors(
    start: tuple[int, int], goal: tuple[int, int], error: type[Exception], text: str
) -> None:
    with pytest.raises(error, match=text.replace("(", r"\(").replace(")", r"\)")):
        kernel_best_first(GRID, start, goal, **OK)
    with pytest.raises(error):
        kernel_theta_star(
            GRID, start, goal, heuristic="euclidean", max_expansions=None, want_record=False
        )


@pytest.mark.parametrize(
    ("override", "text"),
    [
        ({"heuristic": "cosine"}, "cosine"),
        ({"heuristic": lambda cell, goal, res: 0.0}, "engine='reference'"),
        ({"weight": np.ones((2, 3))}, r"\(2, 3\)"),
        ({"weight": np.full((3, 3), np.nan)}, "non-finite"),
        ({"weight": -1.0}, r"-1\.0"),
        ({"max_expansions": -2}, "-2"),
        ({"max_expansions": 2.5}, r"2\.5"),
        ({"max_expansions": 1e26}, "max_expansions"),
        ({"max_expansions": 10**30}, "max_expansions"),
    ],
)
def test_bad_options_raise_invalid_parameter(override: dict[str, Any], text: str) -> None:
    with pytest.raises(InvalidParameter, match=text):
        kernel_best_first(GRID, (0, 0), (2, 2), **{**OK, **override})


def test_smoothing_checks_k_d_and_path() -> None:
    path = ((0, 0), (1, 0), (2, 0))
    with pytest.raises(InvalidParameter, match="k=0"):
        kernel_smooth(GRID, path, 0.0, None)
    with pytest.raises(InvalidParameter, match=r"D=0\.5"):
        kernel_smooth(GRID, path, 1.0, 0.5)  # r = 1/√2 ≈ 0.707 at 1 m cells (Eq. 13)
    with pytest.raises(InvalidParameter, match="empty"):
        kernel_smooth(GRID, (), 1.0, None)


@pytest.mark.parametrize(
    ("clearance", "text"),
    [(-0.1, r"clearance=-0\.1 m for theta-star must be ≥ 0"), (11.0, "clearance=11"), ("1", "1")],
)
def test_theta_star_checks_its_clearance(clearance: object, text: str) -> None:
    with pytest.raises(InvalidParameter, match=text):
        kernel_theta_star(
            GRID,
            (0, 0),
            (2, 2),
            heuristic="euclidean",
            max_expansions=None,
            want_record=False,
            clearance=clearance,
        )
