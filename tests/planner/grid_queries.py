"""Hypothesis strategies shared by the planner tests: random grids with a free start and goal."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from planner.grid import Cell, GridMap

Query = tuple[GridMap, Cell, Cell]


@st.composite
def queries(
    draw: st.DrawFn,
    max_side: int = 25,
    max_density: float = 0.45,
    resolutions: tuple[float, ...] = (1.0,),
) -> Query:
    """A random grid (1..max_side per side, 0..max_density obstacles) with free S and G."""
    width = draw(st.integers(1, max_side))
    height = draw(st.integers(1, max_side))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occupancy = rng.random((height, width)) < density
    start = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    goal = (draw(st.integers(0, width - 1)), draw(st.integers(0, height - 1)))
    occupancy[start[1], start[0]] = False
    occupancy[goal[1], goal[0]] = False
    resolution = draw(st.sampled_from(resolutions))
    return GridMap(occupancy, resolution), start, goal
