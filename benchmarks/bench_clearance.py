"""Every plan's ``min_clearance_m``: the compiled scan against the numpy one it replaced.

On Moving AI maps (default ``random512-40-0``, ``Berlin_0_512``, ``maze512-32-0``
from ``benchmarks/movingai/``, every ``--every``-th scenario), IA* with its
defaults (``planner.plan(grid, s, g)``) plans each scenario once; the final
paths found are the workload. Per map, the median of ``--repeat`` interleaved
rounds (after one untimed round each) of

* ``numpy``: :func:`old_min_clearance` on every path, the numpy version this
  replaced (kept below as the baseline: a padded copy of the map per call,
  pieces of at most ``M`` cells, square windows gathered into temporaries);
* ``compiled``: :func:`planner.clearance.min_clearance` on every path;
* ``plan, numpy`` / ``plan, compiled``: all the plans again, with
  ``planner.clearance.min_clearance`` swapped for the baseline and back, to
  show the clearance's share of ``plan()``'s wall time before and after.

Column ``same`` counts the paths whose two values are the same float; ``max
|diff|`` is the largest difference where they are not (the baseline measures
pieces of the segments, whose cut points are rounded; the compiled scan
measures the segments themselves).

Run ``python benchmarks/bench_clearance.py --help``. The Markdown summary
replaces the ``## min_clearance: compiled scan`` section of
``benchmarks/RESULTS.md`` unless ``--no-write`` is given.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np
import numpy.typing as npt
from bench_planner import interleaved_medians, load_average, machine  # beside this script
from results_file import write_section

import maps
import planner
import planner.clearance
from iastar.data import default_movingai_dir
from maps.movingai import load_scenarios
from planner.grid import GridMap

SECTION = "## min_clearance: compiled scan"
MAPS = ("random512-40-0", "Berlin_0_512", "maze512-32-0")
NOTE = (
    "`same`: paths whose two values are the same float. The numpy baseline measured pieces of"
    " each segment (rounded cut points); the compiled scan measures the segments themselves, "
    "so its value is the brute-force minimum bit for bit (`tests/planner/test_clearance.py`) "
    "and differs from the baseline's by rounding only (`max |diff|`). The shares are the "
    "clearance's median time over `plan()`'s median wall time, both measured in the same "
    "rounds."
)


# -- the baseline: planner/clearance.py before the compiled scan, verbatim ---------------------
START_MARGIN_CELLS = 2
MAX_WINDOW_CELLS = 1_000_000


def _padded(grid: GridMap) -> npt.NDArray[np.bool_]:
    padded = np.ones((grid.height + 2, grid.width + 2), dtype=np.bool_)
    padded[1:-1, 1:-1] = grid.blocked
    return padded


def _pieces(points: npt.NDArray[np.float64], length: float) -> npt.NDArray[np.float64]:
    if points.shape[0] == 1:
        return np.concatenate([points, points], axis=1)
    starts = points[:-1]
    steps = points[1:] - points[:-1]
    seg_len = np.hypot(steps[:, 0], steps[:, 1])
    counts = np.maximum(np.ceil(seg_len / length).astype(np.int64), 1)
    which = np.repeat(np.arange(starts.shape[0]), counts)
    first = np.cumsum(counts) - counts
    j = np.arange(which.shape[0]) - first[which]
    n = counts[which].astype(np.float64)
    a = starts[which] + steps[which] * (j / n)[:, None]
    b = starts[which] + steps[which] * ((j + 1) / n)[:, None]
    last = j + 1 == counts[which]
    b[last] = points[1:][which[last]]
    return np.concatenate([a, b], axis=1)


def _min_over_windows(
    padded: npt.NDArray[np.bool_], res: float, pieces: npt.NDArray[np.float64], margin: int
) -> float:
    ax, ay, bx, by = pieces.T
    x0 = np.floor(np.minimum(ax, bx) / res - 0.5).astype(np.int64) - margin - 1
    y0 = np.floor(np.minimum(ay, by) / res - 0.5).astype(np.int64) - margin - 1
    x1 = np.ceil(np.maximum(ax, bx) / res - 0.5).astype(np.int64) + margin + 1
    y1 = np.ceil(np.maximum(ay, by) / res - 0.5).astype(np.int64) + margin + 1
    side = int(max((x1 - x0).max(), (y1 - y0).max())) + 1
    offsets = np.arange(side)
    rows, cols = padded.shape
    best = math.inf
    chunk = max(1, MAX_WINDOW_CELLS // (side * side))
    for lo in range(0, pieces.shape[0], chunk):
        hi = min(lo + chunk, pieces.shape[0])
        xs = x0[lo:hi, None] + offsets[None, :]
        ys = y0[lo:hi, None] + offsets[None, :]
        px = np.clip(xs + 1, 0, cols - 1)
        py = np.clip(ys + 1, 0, rows - 1)
        inside_x = (xs + 1 >= 0) & (xs + 1 < cols)
        inside_y = (ys + 1 >= 0) & (ys + 1 < rows)
        obstacle = padded[py[:, :, None], px[:, None, :]]
        obstacle &= inside_y[:, :, None] & inside_x[:, None, :]
        if not obstacle.any():
            continue
        n_idx, iy, ix = np.nonzero(obstacle)
        cx = (xs[n_idx, ix] + 0.5) * res
        cy = (ys[n_idx, iy] + 0.5) * res
        sax, say = ax[lo:hi][n_idx], ay[lo:hi][n_idx]
        abx, aby = bx[lo:hi][n_idx] - sax, by[lo:hi][n_idx] - say
        length2 = abx * abx + aby * aby
        safe_len = np.where(length2 == 0.0, 1.0, length2)
        t = np.where(
            length2 == 0.0, 0.0, np.clip(((cx - sax) * abx + (cy - say) * aby) / safe_len, 0, 1)
        )
        dx = cx - sax - t * abx
        dy = cy - say - t * aby
        best = min(best, float(np.sqrt(dx * dx + dy * dy).min()))
    return best


def old_min_clearance(grid: GridMap, path: npt.ArrayLike) -> float | None:
    """The numpy ``min_clearance`` the compiled scan replaced (the baseline)."""
    points = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if points.shape[0] == 0:
        return None
    padded = _padded(grid)
    res = float(grid.resolution)
    span = max(grid.width, grid.height) + 2
    margin = START_MARGIN_CELLS
    while True:
        pieces = _pieces(points, margin * res)
        best = _min_over_windows(padded, res, pieces, margin)
        if best <= margin * res or margin >= span:
            return best
        margin = min(margin * 4, span)


# -- the measurement ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Row:
    name: str
    plans: int
    paths: int
    points: float
    numpy_s: float
    compiled_s: float
    plan_numpy_s: float
    plan_compiled_s: float
    same: int
    max_diff: float


def measure(name: str, every: int, repeat: int) -> Row:
    folder = default_movingai_dir()
    grid = maps.load(folder / f"{name}.map")
    scenarios = load_scenarios(folder / f"{name}.map.scen", grid=grid)[::every]
    pairs = [(s.start, s.goal) for s in scenarios]
    paths = []
    for start, goal in pairs:
        result = planner.plan(grid, start, goal)
        if result.success:
            paths.append(np.asarray(result.path, dtype=np.float64))
    new_min = planner.clearance.min_clearance
    old = [old_min_clearance(grid, p) for p in paths]
    new = [new_min(grid, p) for p in paths]
    same = sum(a == b for a, b in zip(old, new, strict=True))
    diffs = [abs(a - b) for a, b in zip(old, new, strict=True) if a is not None and b is not None]

    def all_paths(fn: Callable[[GridMap, npt.ArrayLike], float | None]) -> Callable[[], None]:
        def run() -> None:
            for path in paths:
                fn(grid, path)

        return run

    def all_plans(fn: Callable[[GridMap, npt.ArrayLike], float | None]) -> Callable[[], None]:
        def run() -> None:
            planner.clearance.min_clearance = fn  # path_safety reads the module's name
            try:
                for start, goal in pairs:
                    planner.plan(grid, start, goal)
            finally:
                planner.clearance.min_clearance = new_min

        return run

    times = interleaved_medians(
        {
            "numpy": all_paths(old_min_clearance),
            "compiled": all_paths(new_min),
            "plan numpy": all_plans(old_min_clearance),
            "plan compiled": all_plans(new_min),
        },
        repeat,
    )
    return Row(
        name,
        len(pairs),
        len(paths),
        float(np.mean([len(p) for p in paths])),
        times["numpy"],
        times["compiled"],
        times["plan numpy"],
        times["plan compiled"],
        same,
        max(diffs, default=0.0),
    )


def markdown(rows: Sequence[Row], command: str, repeat: int, loads: tuple[str, str]) -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        SECTION,
        "",
        f"Command: `{command}` ({stamp}; medians of {repeat} interleaved rounds, each round "
        "every path or every plan of the map once; IA* defaults, `record=True`). Load average "
        f"(1, 5, 15 min) {loads[0]} at the start and {loads[1]} at the end: the machine is "
        "shared, so read the ratios.",
        "",
        f"Machine: {machine()}.",
        "",
        "| map | paths | points/path | numpy (ms/path) | compiled (ms/path) | numpy ÷ compiled "
        "| plan() (ms/plan), numpy | plan() (ms/plan), compiled | clearance share, numpy "
        "| clearance share, compiled | same | max \\|diff\\| (m) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        n, plans = max(r.paths, 1), max(r.plans, 1)
        lines.append(
            f"| {r.name} | {r.paths} | {r.points:.1f} | {r.numpy_s / n * 1e3:.3f} "
            f"| {r.compiled_s / n * 1e3:.3f} | {r.numpy_s / r.compiled_s:.0f}× "
            f"| {r.plan_numpy_s / plans * 1e3:.2f} | {r.plan_compiled_s / plans * 1e3:.2f} "
            f"| {r.numpy_s / r.plan_numpy_s:.1%} | {r.compiled_s / r.plan_compiled_s:.1%} "
            f"| {r.same}/{r.paths} | {r.max_diff:.1e} |"
        )
    lines += ["", NOTE, ""]
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="bench_clearance.py", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--maps", nargs="+", default=list(MAPS), help=f"Moving AI map names (default {MAPS})"
    )
    parser.add_argument(
        "--every", type=int, default=24, help="take every N-th scenario (default 24)"
    )
    parser.add_argument(
        "--repeat", type=int, default=5, help="timed rounds per row (default 5, at least 5)"
    )
    parser.add_argument(
        "--no-write", action="store_true", help="print only; leave benchmarks/RESULTS.md alone"
    )
    args = parser.parse_args(argv)
    if args.repeat < 5:
        parser.error(
            f"--repeat {args.repeat}: medians need at least 5 runs; pass --repeat 5 or more"
        )
    if args.every < 1:
        parser.error(f"--every {args.every}: must be ≥ 1; pass --every 12 for instance")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    planner.warm_up()
    start_load = load_average()
    rows = []
    for name in args.maps:
        began = time.perf_counter()
        rows.append(measure(name, args.every, args.repeat))
        print(f"{name}: {time.perf_counter() - began:.0f} s", file=sys.stderr)
    command = ".venv/bin/python benchmarks/bench_clearance.py " + " ".join(
        sys.argv[1:] if argv is None else argv
    )
    text = markdown(rows, command.strip(), args.repeat, (start_load, load_average()))
    print(text)
    if not args.no_write:
        write_section(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
