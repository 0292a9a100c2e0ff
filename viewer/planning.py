"""Planning for the viewer: one request, one plan, the checks of a planner option.

:func:`compute` turns a :class:`Request`'s state into a :class:`Plan` (the
replay of the main run and the comparison run), reusing whatever the change
left as it was. It reads only immutable inputs, so the session calls it
without holding its lock.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import maps
import planner
import planner.params
from planner.errors import PlannerError
from planner.grid import GridMap
from planner.replay import Replay, rebuilds_post_search
from planner.result import PlanResult
from viewer import mapio
from viewer.errors import MapRejected, OptionRefused, SessionError
from viewer.history import Snapshot, opened
from viewer.runner import Cancelled, Token


@dataclass(frozen=True, eq=False)
class Plan:
    """A committed plan: the snapshot it is for, its settings, its replay and the comparison."""

    snapshot: Snapshot
    algorithm: str
    given: dict[str, Any]
    replay: Replay
    complete: bool
    """Whether the replay holds the smoothing steps (see :func:`replay_of`)."""
    compare_key: tuple[str, tuple[tuple[str, Any], ...]] | None
    compare: PlanResult | None


@dataclass(frozen=True, eq=False)
class Request:
    """One change to plan for: the state to plan, how to take the change back, its token."""

    version: int
    snapshot: Snapshot
    algorithm: str
    given: dict[str, Any]
    compare: tuple[str, dict[str, Any]] | None
    revert: Callable[[], None]
    refusal: type[SessionError]
    token: Token


def run_plan(
    snapshot: Snapshot,
    algorithm: str,
    given: dict[str, Any],
    token: Token | None,
    refusal: type[SessionError],
) -> PlanResult:
    """``planner.plan`` for ``snapshot``; planner errors become ``refusal``.

    A search without a compiled kernel polls the token (``should_stop``);
    every plan also gets the token's ``flag`` (``cancel``), which stops the
    long compiled parts (the taut smoothing) as soon as a newer request came.
    """
    options = dict(given)
    if token is not None and planner.ALGORITHMS[algorithm].kernel is None:
        options["should_stop"] = token
    try:
        result = planner.plan(
            snapshot.grid,
            snapshot.start,
            snapshot.goal,
            algorithm,
            engine="auto",
            log=True,
            cancel=None if token is None else token.flag,
            **options,
        )
    except PlannerError as error:
        raise refusal(str(error)) from None
    if token is not None and token.cancelled:
        raise Cancelled
    return result


EAGER_SMOOTHING_CELLS = 64
"""Replay the smoothing at once when the raw path has at most this many cells.

When the plan's log holds no smoothing events (the kernel's: its smoothing ran
compiled), the replay's are the reference smoother's, rebuilt in Python from the
raw path. A long path's are left to the runner so that an edit is drawn as soon
as its plan is ready: until they arrive the replay ends one step after T, where
the final path is already shown, and then grows by the smoothing checks. A log
that kept its stream's own smoothing events is replayed whole at once.
"""


def replay_of(result: PlanResult) -> tuple[Replay, bool]:
    """The replay of ``result`` and whether it is complete (its smoothing steps included).

    A result whose log kept no smoothing events and whose raw path is long gets the
    search steps only, at once; :func:`complete_replay` adds the rebuilt smoothing steps.
    """
    if (
        result.log is not None
        and rebuilds_post_search(result)
        and len(result.raw_path) > EAGER_SMOOTHING_CELLS
    ):
        return Replay(result, result.log, []), False
    return Replay.from_result(result), True


def complete_replay(result: PlanResult, token: Token | None = None) -> Replay:
    """The whole replay of ``result``, smoothing steps included (runs no search with a log).

    Raises
    ------
    Cancelled
        ``token`` was cancelled while the smoothing steps were rebuilt.
    """
    return Replay.from_result(result, cancel=None if token is None else token.flag)


def recorded(
    grid: GridMap,
    start: object,
    goal: object,
    result: PlanResult,
    source_label: str,
    fallback: str,
) -> Plan:
    """The plan of a result computed elsewhere, on its own snapshot; no search is run.

    Its algorithm and declared options are kept when the algorithm is registered (later
    edits replan with them); otherwise edits replan with ``fallback`` and its defaults.

    Raises
    ------
    MapRejected
        The grid is too large, S/G are not free on it, or the result cannot be replayed.
    """
    loaded = maps.LoadedMap(grid, source_label, f"a plan from {source_label}")
    snapshot = opened(mapio.checked(loaded), start, goal)
    try:
        replay, complete = replay_of(result)
    except PlannerError as error:
        raise MapRejected(f"Cannot replay {source_label!r}: {error}") from None
    if result.algorithm not in planner.ALGORITHMS:
        return Plan(snapshot, fallback, {}, replay, complete, None, None)
    params = {p.name for p in planner.ALGORITHMS[result.algorithm].params}
    given = {k: v for k, v in dict(result.options).items() if k in params}
    return Plan(snapshot, result.algorithm, given, replay, complete, None, None)


def same_query(a: Snapshot, b: Snapshot) -> bool:
    """Whether two snapshots ask the same query (same grid object, S and G)."""
    return a.grid is b.grid and a.start == b.start and a.goal == b.goal


def resolved(algorithm: str, given: dict[str, Any]) -> dict[str, Any]:
    """``algorithm``'s options as given, with its defaults filled in."""
    spec = planner.ALGORITHMS[algorithm]
    return planner.params.resolve_options(algorithm, spec.params, given)


def fit(given: dict[str, Any], grid: GridMap) -> dict[str, Any]:
    """The given options, with a D that no longer fits the grid's r reset to derived."""
    out = dict(given)
    value = out.get("D")
    if value is not None and not float(value) > grid.robot_radius:
        out["D"] = None
    return out


def checked_option(
    algorithm: str, given: dict[str, dict[str, Any]], name: str, value: Any, grid: GridMap
) -> dict[str, Any] | None:
    """``algorithm``'s given options with ``name`` set to ``value`` (None if unchanged).

    Raises
    ------
    OptionRefused
        No such option, a bad value, or D not above the robot radius r (Eq. 13).
    """
    params = {p.name: p for p in planner.ALGORITHMS[algorithm].params}
    if name not in params:
        raise OptionRefused(
            f"{algorithm} has no option {name!r}; its options are "
            f"{', '.join(sorted(params)) or 'none'}."
        )
    try:
        checked = params[name].check(value, algorithm)
    except PlannerError as error:
        raise OptionRefused(str(error)) from None
    if name == "D" and checked is not None and not float(checked) > grid.robot_radius:
        r = grid.robot_radius
        raise OptionRefused(
            f"D = {float(checked):g} m is too small: it must be > r = {r:.4f} m, the robot's "
            f"radius res/√2 at {grid.resolution:g} m cells (paper Eq. 13). Pick D above {r:.3f} m."
        )
    current = dict(given.get(algorithm, {}))
    if current.get(name, params[name].default) == checked:
        return None
    current[name] = checked
    return current


def unknown_algorithm(name: object) -> str:
    """The refusal message for an algorithm name that is not registered."""
    return f"Unknown algorithm {name!r}; choose one of {', '.join(sorted(planner.ALGORITHMS))}."


def compute(
    current: Plan | None,
    snapshot: Snapshot,
    algorithm: str,
    given: dict[str, Any],
    compare: tuple[str, dict[str, Any]] | None,
    token: Token | None,
    refusal: type[SessionError],
) -> Plan:
    """The plan for ``snapshot``, reusing from ``current`` what the change left as it was."""
    unchanged = current is not None and same_query(current.snapshot, snapshot)
    if (
        current is not None
        and unchanged
        and (algorithm, given) == (current.algorithm, current.given)
    ):
        replay, complete = current.replay, current.complete
    else:
        replay, complete = replay_of(run_plan(snapshot, algorithm, given, token, refusal))
    key = None if compare is None else (compare[0], tuple(sorted(compare[1].items())))
    other: PlanResult | None
    if current is not None and unchanged and key == current.compare_key:
        other = current.compare
    elif compare is None:
        other = None
    else:
        other = run_plan(snapshot, compare[0], fit(compare[1], snapshot.grid), token, refusal)
    return Plan(snapshot, algorithm, given, replay, complete, key, other)
