"""The algorithm registry: every planner by name, with its declared options.

``ALGORITHMS`` maps a name to an :class:`AlgorithmSpec`. The command line,
the viewer and the benchmarks list the algorithms and their options from it,
and ``planner.search`` / ``planner.plan`` dispatch through it:

=============  =============================================================
name           algorithm
=============  =============================================================
``dijkstra``   Dijkstra: the best-first loop with ``h = 0``
``astar``      traditional A* (paper §2.2), optionally weighted
``ia-star``    the paper's improved A* (§3), see :mod:`planner.improved_astar`
``theta-star`` Theta* (Nash et al., AAAI 2007), from :mod:`planner.theta_star`
``aco``        the ant colony of the paper's comparison, from :mod:`planner.aco`
=============  =============================================================

The event generators of ``theta-star`` and ``aco`` end with ``SearchFinished``;
the wrapper here adds ``PlanFinished`` with the raw path's cell centres.
Algorithms from outside the package join the same table through
``planner.register`` (:mod:`planner.registry`).

References
----------
Processes 2024, 12(5), 855, §2.2 and §4. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from planner import aco, improved_astar, theta_star
from planner.events import Event
from planner.final_path import with_final_path
from planner.grid import Cell, GridMap
from planner.heuristics import HEURISTIC_PARAM, Heuristic
from planner.lazy_table import LazyTable
from planner.params import ParamInfo
from planner.search import MAX_EXPANSIONS_PARAM, BestFirstSetup, setup_events
from planner.smoothing import SmoothingMode, smoothing_params

EventsFn = Callable[..., Iterator[Event]]
"""``events_fn(grid, start, goal, **options) -> Iterator[Event]``, options already resolved."""

SetupFn = Callable[..., BestFirstSetup]
"""``setup_fn(grid, start, goal, **options) -> BestFirstSetup`` for the best-first algorithms."""

KernelKind = Literal["best-first", "theta-star"]


@dataclass(frozen=True)
class AlgorithmSpec:
    """One registered algorithm.

    Attributes
    ----------
    name : str
        The registered name, e.g. ``"ia-star"``.
    title : str
        A human title, e.g. ``"Improved A* (IA*)"``.
    params : tuple of ParamInfo
        Every option it takes, ``max_expansions`` included (``should_stop`` is
        taken by all and is not declared: it is a callable, not a setting).
    events_fn : callable
        ``events_fn(grid, start, goal, **options)``: the full event stream,
        ``SearchStarted`` to ``PlanFinished``, for a validated query.
    description : str
        One sentence for help texts.
    setup_fn : callable or None
        For the best-first algorithms: ``setup_fn(grid, start, goal,
        **options) -> BestFirstSetup``, the search the options describe (the
        kernel runs it); None otherwise.
    setup_options : tuple of str
        The options ``setup_fn`` takes (the rest go to smoothing and the loop).
    kernel : {"best-first", "theta-star"} or None
        Which compiled kernel can run it; None when only the generator can.
    smooths : bool
        Whether it takes the ``smoothing``, ``k`` and ``D`` options.
    """

    name: str
    title: str
    params: tuple[ParamInfo, ...]
    events_fn: EventsFn
    description: str = ""
    setup_fn: SetupFn | None = None
    setup_options: tuple[str, ...] = ()
    kernel: KernelKind | None = None
    smooths: bool = False

    def param(self, name: str) -> ParamInfo:
        """The declared option ``name`` (KeyError if it has none).

        Examples
        --------
        >>> spec = ALGORITHMS["ia-star"]
        >>> spec.param("D").unit, spec.param("k").default
        ('m', 1.0)
        """
        for param in self.params:
            if param.name == name:
                return param
        raise KeyError(f"{self.name} takes no option {name!r}")

    @property
    def defaults(self) -> dict[str, Any]:
        """Every option with its default.

        Examples
        --------
        >>> ALGORITHMS["dijkstra"].defaults["corner_cutting"]
        True
        """
        return {param.name: param.default for param in self.params}


# -- Dijkstra and A* ------------------------------------------------------------------------------
CORNER_CUTTING_PARAM = ParamInfo(
    "corner_cutting",
    True,
    "bool",
    doc="Allow a diagonal move whenever its target is free (the paper's traditional rule, "
    "Fig. 6); off = no corner cutting (Fig. 7, Moving AI).",
)

DIJKSTRA_PARAMS: tuple[ParamInfo, ...] = (
    CORNER_CUTTING_PARAM,
    *smoothing_params(default="off"),
    MAX_EXPANSIONS_PARAM,
)

ASTAR_PARAMS: tuple[ParamInfo, ...] = (
    HEURISTIC_PARAM,
    CORNER_CUTTING_PARAM,
    ParamInfo(
        "weight",
        1.0,
        "float",
        minimum=0.0,
        maximum=10.0,
        step=0.1,
        doc="Weight w of f = g + w·h; 1 is the traditional A*, > 1 a weighted A*.",
    ),
    *smoothing_params(default="off"),
    MAX_EXPANSIONS_PARAM,
)


def dijkstra_setup(
    grid: GridMap, start: Cell, goal: Cell, *, corner_cutting: bool = True
) -> BestFirstSetup:
    """Dijkstra's search: ``h = 0``, so ``f = g``."""
    return BestFirstSetup(heuristic="zero", weight=1.0, corner_cutting=corner_cutting)


def astar_setup(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str | Heuristic = "euclidean",
    corner_cutting: bool = True,
    weight: float = 1.0,
) -> BestFirstSetup:
    """A*'s search: ``f = g + w·h`` with a fixed ``w`` (1 for the traditional A*)."""
    return BestFirstSetup(
        heuristic=heuristic,
        weight=float(weight),
        corner_cutting=corner_cutting,
        reported_weight=float(weight),
    )


def best_first_plan_events(
    name: str,
    setup: BestFirstSetup,
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    smoothing: SmoothingMode | bool = "off",
    k: float = 1.0,
    D: float | None = None,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[Event]:
    """A best-first plan's full event stream: search, smoothing if asked, ``PlanFinished``."""
    search = setup_events(
        setup,
        grid,
        start,
        goal,
        algorithm=name,
        max_expansions=max_expansions,
        should_stop=should_stop,
    )
    yield from with_final_path(grid, search, smoothing=smoothing, k=k, D=D)


def dijkstra_events(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    corner_cutting: bool = True,
    smoothing: SmoothingMode | bool = "off",
    k: float = 1.0,
    D: float | None = None,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[Event]:
    """Dijkstra's algorithm as events (validated query; see ``planner.search``)."""
    setup = dijkstra_setup(grid, start, goal, corner_cutting=corner_cutting)
    return best_first_plan_events(
        "dijkstra",
        setup,
        grid,
        start,
        goal,
        smoothing=smoothing,
        k=k,
        D=D,
        max_expansions=max_expansions,
        should_stop=should_stop,
    )


def astar_events(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str | Heuristic = "euclidean",
    corner_cutting: bool = True,
    weight: float = 1.0,
    smoothing: SmoothingMode | bool = "off",
    k: float = 1.0,
    D: float | None = None,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[Event]:
    """Traditional A* (paper §2.2) as events (validated query; see ``planner.search``)."""
    setup = astar_setup(
        grid, start, goal, heuristic=heuristic, corner_cutting=corner_cutting, weight=weight
    )
    return best_first_plan_events(
        "astar",
        setup,
        grid,
        start,
        goal,
        smoothing=smoothing,
        k=k,
        D=D,
        max_expansions=max_expansions,
        should_stop=should_stop,
    )


# -- Theta* and ACO: their generators end with SearchFinished -------------------------------------
def _with_plan_finished(events_fn: EventsFn) -> EventsFn:
    """Wrap a generator that ends with ``SearchFinished`` so that it ends with ``PlanFinished``.

    The final path is the raw path's cell centres, or its smoothing where the
    algorithm declares the smoothing options (Theta*).
    """

    def events(
        grid: GridMap,
        start: Cell,
        goal: Cell,
        *,
        smoothing: SmoothingMode | bool = "off",
        k: float = 1.0,
        D: float | None = None,
        **options: Any,
    ) -> Iterator[Event]:
        # Called here, not inside the generator, so that the module's own checks
        # raise at ``planner.search(...)``, not at the first ``next()``.
        search = events_fn(grid, start, goal, **options)
        return with_final_path(grid, search, smoothing=smoothing, k=k, D=D)

    events.__doc__ = events_fn.__doc__
    return events


def with_max_expansions(params: tuple[ParamInfo, ...]) -> tuple[ParamInfo, ...]:
    """``params`` with ``max_expansions`` appended unless it is declared already."""
    if any(param.name == "max_expansions" for param in params):
        return params
    return (*params, MAX_EXPANSIONS_PARAM)


def _build_registry() -> dict[str, AlgorithmSpec]:
    registry: dict[str, AlgorithmSpec] = {
        "dijkstra": AlgorithmSpec(
            name="dijkstra",
            title="Dijkstra",
            params=DIJKSTRA_PARAMS,
            events_fn=dijkstra_events,
            description="Uniform-cost best-first search (h = 0): optimal, expands the most.",
            setup_fn=dijkstra_setup,
            setup_options=("corner_cutting",),
            kernel="best-first",
            smooths=True,
        ),
        "astar": AlgorithmSpec(
            name="astar",
            title="A*",
            params=ASTAR_PARAMS,
            events_fn=astar_events,
            description="Traditional A* (paper §2.2): f = g + w·h, Euclidean h, corner cutting.",
            setup_fn=astar_setup,
            setup_options=("heuristic", "corner_cutting", "weight"),
            kernel="best-first",
            smooths=True,
        ),
        "ia-star": AlgorithmSpec(
            name=improved_astar.NAME,
            title="Improved A* (IA*)",
            params=improved_astar.PARAMS,
            events_fn=improved_astar.ia_star_events,
            description="The paper's IA*: obstacle-rate weight (Eq. 6, 9), child-node rules "
            "(Fig. 7) and bidirectional smoothing (§3.4).",
            setup_fn=improved_astar.ia_star_setup,
            setup_options=("heuristic", "use_weight", "child_rules", "per_node_p"),
            kernel="best-first",
            smooths=True,
        ),
        "theta-star": AlgorithmSpec(
            name="theta-star",
            title="Theta*",
            params=with_max_expansions((*theta_star.PARAMS, *smoothing_params(default="off"))),
            events_fn=_with_plan_finished(theta_star.theta_star_events),
            description="Any-angle A* with line-of-sight parents (Nash et al., AAAI 2007).",
            kernel="theta-star",
            smooths=True,
        ),
        "aco": AlgorithmSpec(
            name="aco",
            title="Ant colony (ACO)",
            params=with_max_expansions(tuple(aco.PARAMS)),
            events_fn=_with_plan_finished(aco.aco_events),
            description="Seeded ant colony optimisation on the 8-connected grid (paper §4).",
        ),
    }
    return registry


ALGORITHMS: LazyTable[str, AlgorithmSpec] = LazyTable(_build_registry())
"""Every registered algorithm by name, in a stable order: the built-in ones (the paper's three
first), then those ``planner.register`` added, in the order they were registered (the
``iastar.algorithms`` entry points' first: :mod:`planner.registry` scans them on the table's
first use, not at ``import planner``; :mod:`planner.lazy_table`)."""

BUILT_IN: frozenset[str] = frozenset(ALGORITHMS)
"""The names of the algorithms that ship with the package (a plugin may not replace them)."""


def setup_for(
    name: str, grid: GridMap, start: Cell, goal: Cell, options: Mapping[str, Any]
) -> BestFirstSetup:
    """The :class:`BestFirstSetup` that resolved ``options`` describe for best-first ``name``.

    Both engines start from it: the reference through ``events_fn``, the kernel
    in ``planner.plan``.

    Examples
    --------
    >>> grid = GridMap([[False] * 3] * 3)
    >>> setup = setup_for("astar", grid, (0, 0), (2, 2), ALGORITHMS["astar"].defaults)
    >>> setup.heuristic, setup.weight, setup.corner_cutting
    ('euclidean', 1.0, True)
    """
    spec = ALGORITHMS[name]
    if spec.setup_fn is None:
        raise KeyError(f"{name} is not a best-first algorithm")
    given = {option: options[option] for option in spec.setup_options if option in options}
    return spec.setup_fn(grid, start, goal, **given)
