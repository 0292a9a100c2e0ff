"""Taut smoothing and route repair against the exact shortest D-safe path.

On random maps of 20–50 cells a side at 10–30 % obstacles (a new seed each run
unless ``--seed`` is given; the seed is printed and written), with S and G
random free cells at least half the map apart that keep D from every obstacle
centre, this measures, per map:

* the exact D-safe optimum (``tests/planner/safe_path_oracle.py``, discs drawn as
  circumscribed ``--sides``-gons: an upper bound of the true optimum, within
  ``1/cos(π/sides) − 1`` on the arcs);
* the final path length of ``ia-star`` with the paper's smoothing, with
  ``smoothing="taut"``, with taut and ``route="repair"``, and of ``theta-star``
  with ``clearance = D`` and taut, each as a ratio to the optimum;
* the turning angle of each against the paper's smoothing on the same route;
* the planning time of each (``metrics.time_s``, search plus smoothing, the
  kernel engine, ``record=False``) as a ratio to ``ia-star`` with the paper's
  smoothing, in the same run;
* whether every final path keeps D (``path_is_safe``).

Targets (the means): taut ≤ 1.03×, taut + repair ≤ 1.015×, Theta* (clearance D) +
taut ≤ 1.01× the optimum; turning angle no higher than the paper smoothing's.

With ``--movingai`` it times the taut smoothing instead, on the middle
scenario of each map of the Moving AI folder (``iastar.data``; the suite's
``--limit 1`` choice), on IA*'s raw path with D = 0.8 × res, kernel engine:

* the chain search with the visibility index against the full scan of every
  candidate (``tests/planner/taut_oracle.py``), checked to give the same chain;
* the corner points' D-safety measured on each point's neighbourhood against
  every obstacle centre of the map (the same oracle module), checked equal;
* the whole taut smoothing (``kernel_taut``) against A* without corner
  cutting (the suite's baseline), both medians of ``--repeats`` runs.

Run ``python benchmarks/bench_taut.py --help``. The Markdown summary replaces
the ``## taut smoothing`` section of ``benchmarks/RESULTS.md`` (with
``--movingai``: ``## taut smoothing on Moving AI (time)``) unless
``--no-write`` is given.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import secrets
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests" / "planner"))

from safe_path_oracle import shortest_safe_path  # noqa: E402
from taut_oracle import brute_chain, brute_safe_points  # noqa: E402

import maps  # noqa: E402
import planner  # noqa: E402
from iastar.bench.movingai import spread  # noqa: E402
from iastar.data import default_movingai_dir  # noqa: E402
from planner import taut, taut_kernel  # noqa: E402
from planner.clearance import min_clearance  # noqa: E402
from planner.fast import kernel_smooth  # noqa: E402
from planner.taut_visibility import candidate_index  # noqa: E402

D = 0.8
CONTENDERS: tuple[tuple[str, str, dict[str, object]], ...] = (
    ("IA* (paper smoothing)", "ia-star", {}),
    ("IA* + taut", "ia-star", {"smoothing": "taut"}),
    ("IA* + taut + repair", "ia-star", {"smoothing": "taut", "route": "repair"}),
    ("Theta* (clearance D) + taut", "theta-star", {"clearance": D, "smoothing": "taut"}),
    ("Theta* (clearance D)", "theta-star", {"clearance": D}),
)
TARGETS = {"IA* + taut": 1.03, "IA* + taut + repair": 1.015, "Theta* (clearance D) + taut": 1.01}
SECTION = "## taut smoothing"
MOVINGAI_SECTION = "## taut smoothing on Moving AI (time)"


def _query(rng: np.random.Generator) -> tuple[planner.GridMap, tuple[int, int], tuple[int, int]]:
    while True:
        n = int(rng.integers(20, 51))
        density = float(rng.uniform(0.10, 0.30))
        grid = planner.GridMap(rng.random((n, n)) < density)
        free = np.argwhere(~grid.blocked)
        for _ in range(50):
            sy, sx = free[rng.integers(len(free))]
            gy, gx = free[rng.integers(len(free))]
            start, goal = (int(sx), int(sy)), (int(gx), int(gy))
            if math.hypot(gx - sx, gy - sy) < n / 2:
                continue
            ends = [grid.cell_center(start), grid.cell_center(goal)]
            if all((min_clearance(grid, [p]) or 0.0) > D for p in ends):
                return grid, start, goal


def _timed(run: Callable[[], object], repeats: int) -> tuple[float, object]:
    """The median wall time of ``repeats`` calls, and the last call's value."""
    times, value = [], None
    for _ in range(repeats):
        begin = time.perf_counter()
        value = run()
        times.append(time.perf_counter() - begin)
    return statistics.median(times), value


def _seconds(value: float) -> str:
    return f"{value:.3g}" if value < 100 else f"{value:.0f}"


def _ratio(value: float) -> str:
    return f"{value:.1f}×" if value < 10 else f"{value:,.0f}×"


def _before_now(before: float, now: float) -> str:
    return f"{_seconds(before)} → {_seconds(now)} ({_ratio(before / now)})"


def _corner_sites(grid: planner.GridMap, found: taut.Candidates) -> tuple[np.ndarray, np.ndarray]:
    """The corner points the candidates hold (the D-safe ones), as the point check's input."""
    corner = (found.radial != 0.0).any(axis=1)
    pts = np.asarray(found.points, dtype=np.float64)[corner]
    return np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])


def _movingai_row(path: Path, repeats: int) -> tuple[str, list[str], dict[str, float]]:
    grid = maps.load(str(path))
    scenarios = maps.load_scenarios(str(path.with_name(path.name + ".scen")))
    scenario = scenarios[spread(len(scenarios), 1)[0]]
    start, goal = scenario.start, scenario.goal
    D = 0.8 * grid.resolution
    a_star, _ = _timed(
        lambda: planner.plan(grid, start, goal, "astar", record=False, corner_cutting=False),
        repeats,
    )
    raw = planner.plan(grid, start, goal, "ia-star", record=False, smoothing="off").raw_path
    found = taut._candidates(grid, raw, kernel_smooth(grid, raw, 1.0, D), D)
    graph = taut_kernel.chain_graph(found)
    blocked = np.ascontiguousarray(grid.blocked)
    res = grid.resolution
    slack = math.sin(taut.TANGENT_SLACK_RAD)

    def indexed() -> list[int]:
        index = candidate_index(graph.px, graph.py, blocked, res)
        outcome, parent = taut_kernel._chain(
            blocked, res, graph, D, slack, index, np.zeros(1, np.uint8)
        )
        return taut.chain_to_goal(parent) if outcome == taut_kernel.CHAIN_FOUND else []

    chain_now, chain = _timed(indexed, repeats)
    chain_before, oracle = _timed(lambda: brute_chain(blocked, res, found, D), 1)
    px, py = _corner_sites(grid, found)
    points_now, keep = _timed(lambda: taut.safe_points(grid, px, py, D), repeats)
    points_before, keep_oracle = _timed(lambda: brute_safe_points(grid, px, py, D), 1)
    same = chain == oracle and np.array_equal(keep, keep_oracle)
    whole, _ = _timed(lambda: taut_kernel.kernel_taut(grid, raw, 1.0, D), repeats)
    name = path.name.removesuffix(".map")
    row = [
        name,
        f"{len(raw):,}",
        f"{len(found.points):,}",
        _before_now(chain_before, chain_now),
        _before_now(points_before, points_now),
        "yes" if same else "**no**",
        _seconds(whole),
        _ratio(whole / a_star),
    ]
    print(" | ".join(row), flush=True)
    return name, row, {"whole": whole, "ratio": whole / a_star, "same": float(same)}


def movingai_main(args: argparse.Namespace) -> int:
    """``--movingai``: the taut smoothing's time on one scenario per Moving AI map."""
    folder = Path(args.dir) if args.dir else default_movingai_dir()
    paths = sorted(folder.glob("*.map"))
    if args.only:
        paths = [p for p in paths if p.name.removesuffix(".map") in args.only]
    planner.warm_up()
    taut_kernel.warm_up()
    brute_chain(np.zeros((3, 3), dtype=bool), 1.0, _tiny_candidates(), 0.8)  # compile the oracle
    load = os.getloadavg()[0]
    rows, figures = [], []
    for path in paths:
        _, row, figure = _movingai_row(path, args.repeats)
        rows.append(row)
        figures.append(figure)
    only = f" --only {' '.join(args.only)}" if args.only else ""
    lines = [
        MOVINGAI_SECTION,
        "",
        f"`python benchmarks/bench_taut.py --movingai --repeats {args.repeats}{only}` "
        f"(folder `{folder}`; load average {load:.1f} → {os.getloadavg()[0]:.1f}, 1 min).",
        "",
        "One scenario per map (the middle one, the suite's `--limit 1`), IA*'s raw path, "
        "D = 0.8 × res, kernel engine. *Before → now* in seconds: the chain search scanning "
        "every open candidate at each expansion (`tests/planner/taut_oracle.py`, which "
        "pushes only the D-safe edges: a little faster than the lazy scan it replaces; one "
        "run) against the visibility index (median), and the corner points' D-safety "
        "measured against every obstacle centre of the map against each point's own "
        "neighbourhood; *same*: both give the same chain and the same points. *Taut now*: "
        "the whole `kernel_taut` (median), and its ratio to A* without corner cutting on "
        "the same query (median).",
        "",
        "| map | raw path cells | candidates | chain search (s) | corner-point check (s) | "
        "same | taut now (s) | taut now / A* |",
        "| --- | ---: | ---: | ---: | ---: | :---: | ---: | ---: |",
        *("| " + " | ".join(row) + " |" for row in rows),
        "",
        f"Median taut now: {_seconds(statistics.median(f['whole'] for f in figures))} s; "
        f"median ratio to A*: {_ratio(statistics.median(f['ratio'] for f in figures))}; "
        f"slowest {_seconds(max(f['whole'] for f in figures))} s.",
        "",
    ]
    _write(args, MOVINGAI_SECTION, "\n".join(lines))
    return 0 if all(f["same"] for f in figures) else 1


def _tiny_candidates() -> taut.Candidates:
    grid = planner.GridMap(np.zeros((3, 3), dtype=bool))
    raw = ((0, 0), (1, 1), (2, 2))
    return taut._candidates(grid, raw, kernel_smooth(grid, raw, 1.0, 0.8), 0.8)


def _write(args: argparse.Namespace, section: str, text: str) -> None:
    print(text)
    if not args.no_write:
        path = REPO / "benchmarks" / "RESULTS.md"
        old = path.read_text(encoding="utf-8")
        pattern = re.compile(rf"^{re.escape(section)}\n.*?(?=^## |\Z)", re.S | re.M)
        block = text.rstrip("\n") + "\n"
        if pattern.search(old):  # a blank line before the next section
            new = pattern.sub(lambda _: block + "\n", old)
        else:
            new = old.rstrip() + "\n\n" + block
        path.write_text(new, encoding="utf-8")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=12, help="random maps (default 12)")
    parser.add_argument("--seed", type=int, default=None, help="seed (default: a new one)")
    parser.add_argument("--sides", type=int, default=32, help="polygon sides of each disc")
    parser.add_argument("--no-write", action="store_true", help="do not edit RESULTS.md")
    parser.add_argument(
        "--movingai", action="store_true", help="time the taut smoothing on Moving AI maps"
    )
    parser.add_argument("--dir", default=None, help="--movingai: the folder (default: iastar's)")
    parser.add_argument("--only", nargs="*", default=None, help="--movingai: these maps only")
    parser.add_argument("--repeats", type=int, default=3, help="--movingai: timed runs (median)")
    args = parser.parse_args()
    if args.movingai:
        return movingai_main(args)
    seed = args.seed if args.seed is not None else secrets.randbits(32)
    print(f"seed {seed}", flush=True)
    rng = np.random.default_rng(seed)
    ratios: dict[str, list[float]] = {label: [] for label, _, _ in CONTENDERS}
    turns: dict[str, list[float]] = {label: [] for label, _, _ in CONTENDERS}
    times: dict[str, list[float]] = {label: [] for label, _, _ in CONTENDERS}
    unsafe: dict[str, int] = {label: 0 for label, _, _ in CONTENDERS}
    done = 0
    while done < args.maps:
        grid, start, goal = _query(rng)
        s, g = grid.cell_center(start), grid.cell_center(goal)
        optimum = shortest_safe_path(grid.blocked, grid.resolution, D, s, g, sides=args.sides)
        if not math.isfinite(optimum.length):
            continue
        results = {
            label: planner.plan(grid, start, goal, algorithm, record=False, **options)
            for label, algorithm, options in CONTENDERS
        }
        if not all(r.success for r in results.values()):
            continue
        base = results[CONTENDERS[0][0]]
        for label, result in results.items():
            ratios[label].append(result.metrics.length_m / optimum.length)
            turns[label].append(result.metrics.turn_angle_deg - base.metrics.turn_angle_deg)
            times[label].append(result.metrics.time_s / max(base.metrics.time_s, 1e-9))
            unsafe[label] += result.path_is_safe is False
        done += 1
        print(
            f"map {done}/{args.maps}: {grid.width}×{grid.height}, "
            f"{int(grid.blocked.sum())} obstacles, optimum {optimum.length:.3f} m; "
            + ", ".join(f"{label} {ratios[label][-1]:.4f}" for label in ratios),
            flush=True,
        )
    lines = [
        SECTION,
        "",
        f"`python benchmarks/bench_taut.py --maps {args.maps} --seed {seed} "
        f"--sides {args.sides}` (seed {seed}; D = {D} m, 1 m cells).",
        "",
        f"{args.maps} random maps of 20–50 cells a side at 10–30 % obstacles; the optimum is "
        f"the exact shortest D-safe path around discs drawn as circumscribed {args.sides}-gons "
        f"(at most {100 * (1 / math.cos(math.pi / args.sides) - 1):.2f} % long on its arcs).",
        "",
        "| contender | mean length / optimum | max | target | mean Δ turning angle vs paper "
        "smoothing (°) | median time / paper IA* | unsafe paths |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, _, _ in CONTENDERS:
        target = TARGETS.get(label)
        met = ""
        if target is not None:
            met = f"≤ {target} ({'met' if statistics.mean(ratios[label]) <= target else 'missed'})"
        lines.append(
            f"| {label} | {statistics.mean(ratios[label]):.4f} | {max(ratios[label]):.4f} | "
            f"{met} | {statistics.mean(turns[label]):+.1f} | "
            f"{statistics.median(times[label]):.1f}× | {unsafe[label]} |"
        )
    lines.append("")
    _write(args, SECTION, "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
