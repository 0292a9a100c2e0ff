"""Algorithms from outside the package: ``planner.register`` and the entry points.

A registered search is any callable ``search(grid, start, goal, **options)``
that returns an iterator of the events of docs/EVENTS.md. Once registered it
sits in ``planner.ALGORITHMS`` beside the built-in ones, so ``planner.plan``,
``planner.search``, ``iastar plan --algo``, ``iastar bench movingai --algo`` and
the viewer's dropdowns all offer it. ``options`` holds the checked values of its
declared ``params`` plus ``max_expansions`` and ``should_stop``; an option it
does not declare is refused before the search runs (``planner.UnknownOption``).

Its stream is checked event by event (:mod:`planner.protocol`): the first
broken rule raises :class:`~planner.errors.PluginError`, and so does any other
exception the search raises (bad input it detects itself should raise a
``PlannerError``, which passes through unchanged). The registered name is
stamped on ``SearchStarted`` (so a plugin may delegate to ``planner.search``
and yield those events unchanged), and a stream that stops at
``SearchFinished`` gets its ``PlanFinished`` added.

An installed package registers through the entry-point group
:data:`ENTRY_POINT_GROUP`: each entry point names a module whose import calls
``planner.register``. They are all loaded on the first use of
``planner.ALGORITHMS`` (a lookup, a listing, ``plan``, ``search``, ``register``),
once per process, not at ``import planner``: scanning the installed distributions
costs tens of milliseconds (:mod:`planner.lazy_table`). One that fails gives a
``RuntimeWarning`` naming it, once, and is skipped.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from planner.algorithms import ALGORITHMS, BUILT_IN, AlgorithmSpec, with_max_expansions
from planner.errors import PlannerError, PluginError
from planner.events import Event
from planner.grid import Cell, GridMap
from planner.params import ParamInfo
from planner.protocol import checked_events

ENTRY_POINT_GROUP = "iastar.algorithms"
"""The entry-point group whose modules register algorithms when ``planner`` is imported."""

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}")
"""What a registered name may look like: a letter or digit, then up to 63 of ``A-Za-z0-9_.+-``."""

SearchFn = Callable[..., Iterable[Event]]
"""``search(grid, start, goal, **options) -> Iterator[Event]``."""

RESERVED_OPTIONS = frozenset({"should_stop", "engine", "record", "algorithm"})
"""Names a plugin may not declare as options: the framework passes or takes them itself."""


def register(
    name: str,
    search: SearchFn,
    params: Sequence[ParamInfo] = (),
    description: str = "",
) -> AlgorithmSpec:
    """Register a search under ``name`` so that every part of iastar can run it.

    Parameters
    ----------
    name : str
        The name to select it by (``--algo NAME``); see :data:`NAME_PATTERN`. A built-in
        name is refused; registering a plugin's name again replaces it.
    search : callable
        ``search(grid, start, goal, **options)`` returning an iterator of events
        (docs/EVENTS.md). ``grid`` is a :class:`~planner.GridMap`, ``start`` and
        ``goal`` are free ``(x, y)`` cells; ``options`` holds every declared
        param (checked, defaults filled in), ``max_expansions`` (int or None) and
        ``should_stop`` (a callable ``() -> bool``, or None).
    params : sequence of ParamInfo, optional
        The options it takes, with their bounds; ``max_expansions`` is added
        unless declared.
    description : str, optional
        One sentence for help texts.

    Returns
    -------
    AlgorithmSpec
        The entry now in ``planner.ALGORITHMS[name]``.

    Raises
    ------
    PluginError
        A bad name, a built-in name, a non-callable ``search``, a param that is
        not a ``ParamInfo``, a duplicate or reserved param name, or a default
        its own declaration refuses.

    Examples
    --------
    >>> import planner
    >>> def wrapped(grid, start, goal, **options):
    ...     yield from planner.search(grid, start, goal, "astar", **options)
    >>> spec = planner.register("my-astar", wrapped, description="A* under another name.")
    >>> grid = planner.GridMap([[False] * 4] * 3)
    >>> planner.plan(grid, (0, 0), (3, 2), "my-astar").algorithm
    'my-astar'
    >>> unregister("my-astar")
    """
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise PluginError(
            f"algorithm name {name!r} is not allowed: use 1 to 64 of A-Z a-z 0-9 _ . + -, "
            "starting with a letter or digit (e.g. 'my-astar')."
        )
    if name in BUILT_IN:
        raise PluginError(
            f"{name!r} is a built-in algorithm and cannot be replaced; register yours under "
            f"another name (e.g. 'my-{name}')."
        )
    if not callable(search):
        raise PluginError(
            f"search for {name!r} must be a callable (grid, start, goal, **options) -> "
            f"iterator of events; got {search!r}."
        )
    declared = _check_params(name, params)
    spec = AlgorithmSpec(
        name=name,
        title=name,
        params=with_max_expansions(declared),
        events_fn=_checked_search(name, search),
        description=str(description),
    )
    ALGORITHMS[name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove a registered plugin (built-in algorithms stay; KeyError if ``name`` is unknown)."""
    if name in BUILT_IN:
        raise PluginError(f"{name!r} is a built-in algorithm and cannot be unregistered.")
    del ALGORITHMS[name]


def _check_params(name: str, params: Sequence[ParamInfo]) -> tuple[ParamInfo, ...]:
    if isinstance(params, (str, bytes)) or not isinstance(params, Iterable):
        raise PluginError(f"params for {name!r} must be a sequence of planner.ParamInfo.")
    declared = tuple(params)
    seen: set[str] = set()
    for param in declared:
        if not isinstance(param, ParamInfo):
            raise PluginError(
                f"params for {name!r} must be planner.ParamInfo objects; got {param!r}."
            )
        if param.name in seen:
            raise PluginError(f"{name!r} declares the option {param.name!r} twice.")
        if param.name in RESERVED_OPTIONS or not param.name.isidentifier():
            raise PluginError(
                f"{name!r} may not declare an option named {param.name!r} (reserved or not a "
                "Python identifier); rename it."
            )
        try:
            param.check(param.default, name)
        except PlannerError as error:
            raise PluginError(
                f"{name!r}'s option {param.name!r} has a default its own declaration refuses: "
                f"{error}"
            ) from None
        seen.add(param.name)
    if "smoothing" in seen and not {"k", "D"} <= seen:
        # The query resolves the safety distance of any plan that smooths (Eq. 13).
        raise PluginError(
            f"{name!r} declares 'smoothing' but not {' and '.join(sorted({'k', 'D'} - seen))}; "
            'declare the three together: planner.smoothing.smoothing_params("paper").'
        )
    return declared


def _checked_search(name: str, search: SearchFn) -> Callable[..., Iterator[Event]]:
    def events(grid: GridMap, start: Cell, goal: Cell, **options: Any) -> Iterator[Event]:
        stream = _guarded(name, lambda: search(grid, start, goal, **options))
        return checked_events(
            name, grid, start, goal, stream, max_expansions=options.get("max_expansions")
        )

    events.__doc__ = search.__doc__
    return events


def _guarded(name: str, call: Callable[[], Iterable[Event]]) -> Iterator[Event]:
    """The search's items; an exception other than ``PlannerError`` becomes ``PluginError``."""
    try:
        stream = call()
    except PlannerError:
        raise
    except Exception as error:
        raise PluginError(f"{name}'s search raised {type(error).__name__}: {error}") from error
    if not isinstance(stream, Iterable) or isinstance(stream, (str, bytes)):
        raise PluginError(
            f"{name}'s search must return an iterator of events; it returned {stream!r}."
        )
    iterator = iter(stream)
    while True:
        try:
            event = next(iterator)
        except StopIteration:
            return
        except PlannerError:
            raise
        except Exception as error:
            raise PluginError(f"{name}'s search raised {type(error).__name__}: {error}") from error
        yield event


def load_entry_points() -> list[str]:
    """Import every module of the :data:`ENTRY_POINT_GROUP` entry points; return their names.

    An entry point that fails to load gives a ``RuntimeWarning`` naming it and is
    skipped: a broken plugin never breaks ``planner``. ``planner.ALGORITHMS`` calls this
    once, on its first use; a call of your own scans again.
    """
    import importlib.metadata  # its import and the scan are paid on first use only

    loaded: list[str] = []
    try:
        entry_points = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    except Exception as error:  # a broken distribution's metadata
        warnings.warn(
            f"could not list the {ENTRY_POINT_GROUP} entry points ({error}); none loaded.",
            RuntimeWarning,
            stacklevel=2,
        )
        return loaded
    for entry_point in entry_points:
        try:
            entry_point.load()
        except Exception as error:
            warnings.warn(
                f"skipped the {ENTRY_POINT_GROUP} entry point {entry_point.name!r} "
                f"({entry_point.value}): {type(error).__name__}: {error}",
                RuntimeWarning,
                stacklevel=2,
            )
            continue
        loaded.append(entry_point.name)
    return loaded


ALGORITHMS.load_on_first_use(load_entry_points)
