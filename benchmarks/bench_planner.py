"""Planner speed and memory: the compiled planner against SciPy's Dijkstra and pyastar2d.

Three parts, each a table of ``benchmarks/RESULTS.md``'s ``## planner`` section:

1. **Speed** (one process; medians of ``--repeat`` interleaved rounds after one
   untimed call each, so load from other jobs hits every contender alike):
   random maps of 500², 1000², 2000² and 4000² cells (20 % obstacles; 500² and
   1000² also 35 %), a 1000² rooms map, and the longest scenario of each
   Moving AI map when that folder is there. Contenders:

   * ``ia-star``: ``plan(..., "ia-star", engine="kernel")`` with its defaults
     (weight ``1 − ln P``, the Fig. 7 child rules, bidirectional smoothing),
     with the sparse record (the default), with ``record=False`` and with
     ``log=True`` (record and event log);
   * ``astar``: ``plan(..., "astar", corner_cutting=False, engine="kernel")``,
     Euclidean, with the record and with ``record=False``;
   * ``theta-star``: ``plan(..., "theta-star", engine="kernel")``;
   * ``scipy``: ``scipy.sparse.csgraph.dijkstra(graph, indices=start)`` on the
     same 8-connected graph without corner cutting, built outside the timer.
     It solves single-source to *all* cells, which is what SciPy offers; the
     A* kernels stop at the goal;
   * ``pyastar2d``: its C++ A* with diagonal moves. Its model is easier
     (a diagonal costs 1 and may cut corners), so it expands fewer nodes and
     its paths are not valid under ours; only its time is comparable.

   astar, theta-star and SciPy run on maps up to 1000² here (on the larger
   maps they search most of the map; the scale table has them).

2. **Memory**: the peak RSS growth of one ``plan()`` on the 4000² map, for
   every algorithm with a kernel, each in a fresh process (tracemalloc does
   not see numba's allocations): the first plan on a map (it also builds the
   map's cached tables and the thread's reused scratch) and a second one.

3. **Scale**: time and peak RSS growth against map cells (250 k to 16 M,
   random 20 %, corner to corner) for astar (record), ia-star (record), SciPy
   and pyastar2d, each size and contender in a fresh process.

Run ``python benchmarks/bench_planner.py --help``; ``--quick`` is a short run.
The markdown summary replaces the ``## planner`` section of
``benchmarks/RESULTS.md`` unless ``--no-write`` is given.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from iastar.data import BUNDLED_MAPS, ENV_VAR, default_movingai_dir

if TYPE_CHECKING:
    from planner.grid import GridMap

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "RESULTS.md"
FULL_SEARCH_MAX_CELLS = 1000 * 1000
"""astar, theta-star and SciPy join the speed table on maps up to this many cells."""

KERNEL_ALGORITHMS = ("dijkstra", "astar", "ia-star", "theta-star")
"""Every algorithm with a compiled kernel (the memory table)."""

SCALE_SIDES = (500, 1000, 2000, 4000)
"""The scale table's maps: 250 k to 16 M cells."""

SCALE_CONTENDERS = ("astar", "ia-star", "scipy", "pyastar2d")


# -- maps ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One query to time: a map, S and G."""

    name: str
    grid: GridMap  # imported lazily, so that --help stays fast
    start: tuple[int, int]
    goal: tuple[int, int]


def _component_corners(
    blocked: npt.NDArray[np.bool_],
) -> tuple[tuple[int, int], tuple[int, int]]:
    """Free cells nearest the lower-left and upper-right corners in the largest component.

    Without corner cutting a diagonal move needs both cardinal cells free, so
    the reachable sets are exactly the 4-connected components.
    """
    from scipy import ndimage

    labels, count = ndimage.label(~blocked)
    if count == 0:
        raise ValueError("the map has no free cell")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    ys, xs = np.nonzero(labels == int(np.argmax(sizes)))
    height, width = blocked.shape
    near_origin = int(np.argmin(xs + ys))
    near_far = int(np.argmin((width - 1 - xs) + (height - 1 - ys)))
    return (int(xs[near_origin]), int(ys[near_origin])), (int(xs[near_far]), int(ys[near_far]))


def random_case(size: int, density: float, seed: int = 1) -> Case:
    from planner import GridMap

    occupancy = np.random.default_rng(seed).random((size, size)) < density
    start, goal = _component_corners(occupancy)
    return Case(f"random {size}² {density:.0%}", GridMap(occupancy), start, goal)


def rooms_case(size: int, room: int = 50, door: int = 4, seed: int = 2) -> Case:
    """Square rooms of ``room`` cells with one-cell walls and a ``door``-wide gap in each wall."""
    from planner import GridMap

    rng = np.random.default_rng(seed)
    occupancy = np.zeros((size, size), dtype=bool)
    for wall in range(room, size, room + 1):
        occupancy[wall, :] = True
        occupancy[:, wall] = True
    for wall in range(room, size, room + 1):
        for lo in range(0, size, room + 1):
            hi = min(lo + room, size)
            if hi - lo <= door:
                continue
            a = int(rng.integers(lo, hi - door))
            occupancy[wall, a : a + door] = False  # door in a horizontal wall
            b = int(rng.integers(lo, hi - door))
            occupancy[b : b + door, wall] = False  # door in a vertical wall
    start, goal = _component_corners(occupancy)
    return Case(f"rooms {size}²", GridMap(occupancy), start, goal)


def movingai_cases(count: int, folder: Path) -> list[Case]:
    """The ``count`` longest scenarios of each Moving AI map in ``folder``."""
    missing = [name for name in BUNDLED_MAPS if not (folder / f"{name}.map.scen").exists()]
    if missing:
        raise SystemExit(
            f"bench_planner: {folder} lacks {', '.join(missing)} (.map + .map.scen); pass "
            "--dir FOLDER, or leave it out for the repository's benchmarks/movingai"
        )
    import maps
    from maps.movingai import load_scenarios

    cases = []
    for name in BUNDLED_MAPS:
        grid = maps.load(folder / f"{name}.map")
        scenarios = load_scenarios(folder / f"{name}.map.scen")
        longest = sorted(scenarios, key=lambda s: s.optimal_length)[-count:]
        for i, scenario in enumerate(longest):
            label = f"{name} #{i + 1}" if count > 1 else name
            cases.append(Case(label, grid, scenario.start, scenario.goal))
    return cases


# -- the SciPy baseline -------------------------------------------------------------------------
def scipy_graph(blocked: npt.NDArray[np.bool_], resolution: float) -> object:
    """The 8-connected graph without corner cutting as a CSR matrix (cell ``y * W + x``).

    Built row by row in cell order (int32 indices, no COO step), so a 16 M-cell
    map needs about the graph's own size and not several times it.
    """
    from scipy.sparse import csr_matrix

    height, width = blocked.shape
    n = height * width
    free = np.pad(~blocked, 1)  # a blocked border: no bounds tests
    flat = np.arange(n, dtype=np.int32).reshape(height, width)
    moves = ((-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0))
    ok = np.empty((height, width, len(moves)), dtype=bool)
    cols = np.empty((height, width, len(moves)), dtype=np.int32)
    for k, (dx, dy) in enumerate(moves):
        here = free[1:-1, 1:-1]
        there = free[1 + dy : 1 + dy + height, 1 + dx : 1 + dx + width]
        allowed = here & there
        if dx and dy:  # both cardinal cells beside the diagonal
            allowed &= free[1 : 1 + height, 1 + dx : 1 + dx + width]
            allowed &= free[1 + dy : 1 + dy + height, 1 : 1 + width]
        ok[:, :, k] = allowed
        cols[:, :, k] = flat + dy * width + dx
    step = np.array([resolution * (math.sqrt(2.0) if dx and dy else 1.0) for dx, dy in moves])
    counts = ok.reshape(n, len(moves)).sum(axis=1)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    indices = cols.reshape(-1)[ok.reshape(-1)]
    del cols
    data = np.broadcast_to(step, (height, width, len(moves))).reshape(-1)[ok.reshape(-1)]
    return csr_matrix((data, indices, indptr), shape=(n, n))


# -- timing and memory --------------------------------------------------------------------------
def interleaved_medians(runs: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Median wall time of each callable over ``repeat`` rounds, after one untimed warm-up each.

    Each round calls every callable once, in turn, so that a burst of load
    from other jobs on the machine slows all of them alike and the ratios
    between them stay fair.
    """
    for run in runs.values():
        run()
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            began = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - began)
    return {name: statistics.median(values) for name, values in times.items()}


def _status_kb(key: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"/proc/self/status has no {key}")


def peak_growth_mb(run: Callable[[], object]) -> float:
    """How far one call raises the process's peak RSS above its RSS before the call, in MB.

    Linux's ``clear_refs`` (value 5) resets the peak first, so earlier peaks
    (building the map) do not hide this call's.
    """
    Path("/proc/self/clear_refs").write_text("5")
    before = _status_kb("VmRSS")
    run()
    return (_status_kb("VmHWM") - before) / 1024.0


# -- contenders -------------------------------------------------------------------------------
def _pyastar2d() -> Any:
    try:
        import pyastar2d
    except ImportError:
        return None
    return pyastar2d


def contender(name: str, case: Case, graph: object | None = None) -> Callable[[], object] | None:
    """A callable that runs contender ``name`` on ``case`` once (None if it is not installed)."""
    from planner import plan

    grid, s, g = case.grid, case.start, case.goal
    if name == "scipy":
        from scipy.sparse.csgraph import dijkstra

        assert graph is not None
        source = s[1] * grid.width + s[0]
        return lambda: dijkstra(graph, indices=source)
    if name == "pyastar2d":
        peer = _pyastar2d()
        if peer is None:
            return None
        weights = np.where(grid.blocked, np.inf, 1.0).astype(np.float32)
        # pyastar2d takes (row, column) = (y, x); our row 0 is the bottom, which it does not mind.
        return lambda: peer.astar_path(weights, (s[1], s[0]), (g[1], g[0]), allow_diagonal=True)
    variants: dict[str, tuple[str, dict[str, Any]]] = {
        "ia-star": ("ia-star", {}),
        "ia-star no-rec": ("ia-star", {"record": False}),
        "ia-star log": ("ia-star", {"log": True}),
        "astar": ("astar", {"corner_cutting": False}),
        "astar no-rec": ("astar", {"corner_cutting": False, "record": False}),
        "theta-star": ("theta-star", {}),
        "dijkstra": ("dijkstra", {}),
    }
    algorithm, options = variants[name]
    return lambda: plan(grid, s, g, algorithm, engine="kernel", **options)


SPEED_SMALL = (
    "ia-star",
    "ia-star no-rec",
    "ia-star log",
    "astar",
    "astar no-rec",
    "theta-star",
    "scipy",
    "pyastar2d",
)
SPEED_LARGE = ("ia-star", "ia-star no-rec", "ia-star log", "pyastar2d")


@dataclass
class SpeedRow:
    """The medians of one case of the speed table (seconds), with counts."""

    case: str
    cells: int
    times: dict[str, float]
    expanded: dict[str, int]
    agree: bool | None


def measure_speed(case: Case, repeat: int) -> SpeedRow:
    from scipy.sparse.csgraph import dijkstra

    from planner import plan

    grid = case.grid
    cells = grid.width * grid.height
    names = SPEED_SMALL if cells <= FULL_SEARCH_MAX_CELLS else SPEED_LARGE
    graph = scipy_graph(grid.blocked, grid.resolution) if "scipy" in names else None
    runs = {}
    for name in names:
        run = contender(name, case, graph)
        if run is not None:
            runs[name] = run
    times = interleaved_medians(runs, repeat)
    expanded = {}
    for name in ("ia-star", "astar"):
        if name in runs:
            result = runs[name]()
            expanded[name] = int(result.metrics.expanded)  # type: ignore[attr-defined]
    agree = None
    if graph is not None:
        s, g = case.start, case.goal
        optimum = float(dijkstra(graph, indices=s[1] * grid.width + s[0])[g[1] * grid.width + g[0]])
        found = plan(grid, s, g, "astar", corner_cutting=False, record=False)
        agree = bool(abs(found.metrics.length_m - optimum) < 1e-6)
    return SpeedRow(case.name, cells, times, expanded, agree)


# -- fresh-process measurements -----------------------------------------------------------------
def child(spec: dict[str, Any]) -> dict[str, Any]:
    """One measurement in this (fresh) process; ``spec`` says which. Returns JSON-ready values."""
    import planner

    planner.warm_up()
    case = random_case(int(spec["side"]), 0.20)
    name = str(spec["contender"])
    graph = None
    graph_mb = None
    if name == "scipy":
        before = _status_kb("VmRSS")
        graph = scipy_graph(case.grid.blocked, case.grid.resolution)
        graph_mb = (_status_kb("VmRSS") - before) / 1024.0
    run = contender(name, case, graph)
    if run is None:
        return {"missing": True}
    first_mb = peak_growth_mb(run)
    second_mb = peak_growth_mb(run)
    repeat = int(spec.get("repeat", 1))
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        out = run()
        times.append(time.perf_counter() - began)
    expanded = getattr(getattr(out, "metrics", None), "expanded", None)
    return {
        "first_mb": first_mb,
        "second_mb": second_mb,
        "time_s": statistics.median(times),
        "expanded": expanded,
        "graph_mb": graph_mb,
    }


def in_fresh_process(spec: dict[str, Any], timeout: float) -> dict[str, Any]:
    """:func:`child` in a new interpreter (so its memory is its own)."""
    done = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--child", json.dumps(spec)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=REPO,
    )
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "?"}
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


# -- reporting ----------------------------------------------------------------------------------
def _ratio(value: float | None) -> str:
    if value is None:
        return "–"
    return f"{value:.1f}×" if value >= 1 else f"{value:.2f}×"


def _ms(seconds: float | None) -> str:
    if seconds is None:
        return "–"
    return f"{seconds * 1e3:.1f}" if seconds < 10 else f"{seconds * 1e3:.0f}"


def machine() -> str:
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy

    return (
        f"{os.cpu_count()} CPUs (`nproc`), {model}; Python {platform.python_version()}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}, numba {numba.__version__}"
    )


def write_results(section: str, path: Path = RESULTS) -> None:
    """Replace the ``## planner`` section of ``path`` (create the file if needed)."""
    from results_file import write_section  # beside this script

    write_section(section, path)


def load_average() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "?"


TARGET_MAPS = (
    "random 1000² 20%",
    "random 1000² 35%",
    "rooms 1000²",
    "random 2000² 20%",
    "random 4000² 20%",
)
"""The maps where ia-star with its record should beat pyastar2d."""


def speed_section(rows: Sequence[SpeedRow]) -> list[str]:
    def t(row: SpeedRow, name: str) -> float | None:
        return row.times.get(name)

    def over(row: SpeedRow | None, a: str, b: str) -> float | None:
        if row is None:
            return None
        x, y = t(row, a), t(row, b)
        return None if x is None or y is None else x / y

    lines = [
        "### Speed",
        "",
        "Median ms of one `plan()` (or one SciPy / pyastar2d call); the ratio columns divide "
        "two medians of the same run. `rec` is the sparse record (the default), `no-rec` "
        "`record=False`, `log` `log=True` (record and event log). SciPy and pyastar2d are "
        "described in the module docstring; `ok`: astar's length equals SciPy's distance.",
        "",
        "| map | ia-star rec | no-rec | log | rec ÷ no-rec | pyastar2d | pyastar2d ÷ ia-star "
        "| astar rec | no-rec | SciPy | SciPy ÷ astar | theta-star | expanded ia-star / astar "
        "| ok |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: "
        "| ---: | :-: |",
    ]
    for r in rows:
        ok = "–" if r.agree is None else ("yes" if r.agree else "NO")
        lines.append(
            f"| {r.case} | {_ms(t(r, 'ia-star'))} | {_ms(t(r, 'ia-star no-rec'))} "
            f"| {_ms(t(r, 'ia-star log'))} | {_ratio(over(r, 'ia-star', 'ia-star no-rec'))} "
            f"| {_ms(t(r, 'pyastar2d'))} | {_ratio(over(r, 'pyastar2d', 'ia-star'))} "
            f"| {_ms(t(r, 'astar'))} | {_ms(t(r, 'astar no-rec'))} | {_ms(t(r, 'scipy'))} "
            f"| {_ratio(over(r, 'scipy', 'astar'))} | {_ms(t(r, 'theta-star'))} "
            f"| {r.expanded.get('ia-star', '–')} / {r.expanded.get('astar', '–')} | {ok} |"
        )
    by_name = {r.case: r for r in rows}
    lines += ["", "Targets:", ""]
    beats = []
    for name in TARGET_MAPS:
        row = by_name.get(name)
        ratio = over(row, "pyastar2d", "ia-star") if row else None
        if ratio is not None:
            beats.append(f"{name} {_ratio(ratio)} {'✔' if ratio > 1 else '✘'}")
    lines.append(
        "- ia-star with its record faster than pyastar2d (pyastar2d ÷ ia-star > 1): "
        + ("; ".join(beats) if beats else "not measured")
        + "."
    )
    big = by_name.get("random 4000² 20%")
    cost = over(big, "ia-star", "ia-star no-rec") if big else None
    if cost is not None:
        lines.append(
            f"- On the 4000² map the record costs {_ratio(cost)} of ia-star's `record=False` "
            f"time (target ≤ 1.5×) {'✔' if cost <= 1.5 else '✘'}; with the log too "
            f"{_ratio(over(big, 'ia-star log', 'ia-star no-rec'))}."
        )
    scipy_rows = [r for r in rows if r.cells == 1_000_000 and over(r, "scipy", "astar") is not None]
    if scipy_rows:
        parts = []
        for r in scipy_rows:
            ratio = over(r, "scipy", "astar")
            assert ratio is not None
            parts.append(f"{r.case} {_ratio(ratio)} {'✔' if ratio > 1 else '✘'}")
        lines.append(
            "- astar with its record faster than SciPy's Dijkstra (SciPy ÷ astar > 1) on every "
            "1000² map: " + "; ".join(parts) + "."
        )
    return lines


def memory_section(side: int, rows: dict[str, dict[str, Any]]) -> list[str]:
    lines = [
        "",
        f"### Memory: one `plan()` on the random {side}² map (20 %), fresh process each",
        "",
        "Peak RSS growth during the call, in MB (Linux `VmHWM` after resetting it through "
        "`/proc/self/clear_refs`, minus `VmRSS` before). The first plan on a map also builds "
        "the map's cached tables (padded mask; for IA* and Theta* the summed-area table) "
        "and the thread's reused scratch pages; the second is what every later query costs.",
        "",
        "| algorithm | first plan (MB) | second plan (MB) | time (s) | expanded |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for name, r in rows.items():
        if "error" in r or "missing" in r:
            lines.append(f"| {name} | {r.get('error', 'not installed')} | | | |")
            continue
        lines.append(
            f"| {name} | {r['first_mb']:.1f} | {r['second_mb']:.1f} | {r['time_s']:.2f} "
            f"| {r['expanded']} |"
        )
    return lines


def scale_section(rows: dict[int, dict[str, dict[str, Any]]]) -> list[str]:
    lines = [
        "",
        "### Scale: random maps at 20 %, corner to corner, fresh process per cell",
        "",
        "Median ms of one call / peak RSS growth of the first call in MB (as above; SciPy's "
        "graph is built outside both, its size is given apart). astar and ia-star are "
        "`plan(..., engine='kernel')` with the record; astar without corner cutting.",
        "",
        "| cells | " + " | ".join(SCALE_CONTENDERS) + " | SciPy graph (MB) |",
        "| ---: | " + " | ".join("---:" for _ in SCALE_CONTENDERS) + " | ---: |",
    ]
    for side, by_name in rows.items():
        cells = []
        graph = "–"
        for name in SCALE_CONTENDERS:
            r = by_name.get(name, {})
            if "time_s" not in r:
                cells.append(r.get("error", "not installed" if r.get("missing") else "–"))
                continue
            cells.append(f"{_ms(r['time_s'])} ms / {r['first_mb']:.0f} MB")
            if r.get("graph_mb") is not None:
                graph = f"{r['graph_mb']:.0f}"
        lines.append(f"| {side}² = {side * side:,} | " + " | ".join(cells) + f" | {graph} |")
    return lines


def markdown(
    speed: Sequence[SpeedRow],
    memory: tuple[int, dict[str, dict[str, Any]]] | None,
    scale: dict[int, dict[str, dict[str, Any]]] | None,
    command: str,
    repeat: int,
    loads: tuple[str, str],
    compile_s: float,
) -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "## planner",
        "",
        f"Command: `{command}` ({stamp}; speed medians of {repeat} interleaved rounds). "
        f"Load average (1, 5, 15 min) {loads[0]} at the start and {loads[1]} at the end: the "
        "machine is shared, so read the ratios, not the milliseconds.",
        "",
        f"Machine: {machine()}. Kernel compilation (or cache load) by `planner.warm_up()`: "
        f"{compile_s:.2f} s, excluded from every time.",
        "",
    ]
    if speed:
        lines += speed_section(speed)
    if memory is not None:
        lines += memory_section(*memory)
    if scale is not None:
        lines += scale_section(scale)
    lines.append("")
    return "\n".join(lines)


# -- main ---------------------------------------------------------------------------------------
def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="bench_planner.py",
        description=(
            "Median planning times of the compiled planner (ia-star, astar, theta-star), "
            "SciPy's Dijkstra and pyastar2d; peak memory of one plan per kernel algorithm; "
            "a scale table from 250 k to 16 M cells. Ratios come from one run."
        ),
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a short run: 500² and 1000² maps, memory on 1000², scale up to 1000²",
    )
    parser.add_argument(
        "--repeat", type=int, default=None, help="timed rounds per speed row (default 7, quick 5)"
    )
    parser.add_argument(
        "--scale-repeat", type=int, default=3, help="timed runs per scale cell (default 3)"
    )
    parser.add_argument(
        "--parts",
        default="speed,memory,scale",
        help="comma-separated parts to run: speed, memory, scale (default all)",
    )
    parser.add_argument(
        "--no-movingai", action="store_true", help="leave the Moving AI scenarios out"
    )
    parser.add_argument(
        "--dir",
        type=Path,
        default=default_movingai_dir(),
        metavar="DIR",
        help=f"the Moving AI maps (default: ${ENV_VAR}, else benchmarks/movingai)",
    )
    parser.add_argument(
        "--no-write", action="store_true", help="print only; leave benchmarks/RESULTS.md alone"
    )
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.repeat is None:
        args.repeat = 5 if args.quick else 7
    if args.repeat < 5:
        parser.error(
            f"--repeat {args.repeat}: medians need at least 5 runs; pass --repeat 5 or more"
        )
    if args.scale_repeat < 1:
        parser.error(f"--scale-repeat {args.scale_repeat}: pass 1 or more")
    parts = {p.strip() for p in args.parts.split(",") if p.strip()}
    unknown = parts - {"speed", "memory", "scale"}
    if unknown:
        parser.error(f"--parts: unknown {', '.join(sorted(unknown))}; use speed, memory, scale")
    args.parts = parts
    return args


def _progress(message: str) -> None:
    print(f"  {message}", file=sys.stderr, flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    if args.child:
        print(json.dumps(child(json.loads(args.child))))
        return 0
    moving: list[Case] = []
    if "speed" in args.parts and not args.no_movingai and not args.quick:
        moving = movingai_cases(1, args.dir)  # a wrong --dir fails before compiling
    import planner

    load_start = load_average()
    compile_s = planner.warm_up()
    speed_rows: list[SpeedRow] = []
    if "speed" in args.parts:
        sides = (500, 1000) if args.quick else (500, 1000, 2000, 4000)
        cases = []
        for side in sides:
            densities = (0.20, 0.35) if side <= 1000 else (0.20,)
            cases += [random_case(side, density) for density in densities]
        cases.insert(len([c for c in cases if c.grid.width <= 1000]), rooms_case(1000))
        cases += moving
        for i, case in enumerate(cases, start=1):
            _progress(f"speed [{i}/{len(cases)}] {case.name}")
            speed_rows.append(measure_speed(case, args.repeat))
    memory = None
    if "memory" in args.parts:
        side = 1000 if args.quick else 4000
        memory_rows = {}
        names = (*KERNEL_ALGORITHMS, "ia-star log")
        for i, name in enumerate(names, start=1):
            _progress(f"memory [{i}/{len(names)}] {name} on {side}²")
            memory_rows[name] = in_fresh_process(
                {"side": side, "contender": name, "repeat": 1}, timeout=900
            )
        memory = (side, memory_rows)
    scale: dict[int, dict[str, dict[str, Any]]] | None = None
    if "scale" in args.parts:
        sides = SCALE_SIDES[:2] if args.quick else SCALE_SIDES
        table: dict[int, dict[str, dict[str, Any]]] = {}
        total = len(sides) * len(SCALE_CONTENDERS)
        done = 0
        for side in sides:
            table[side] = {}
            for name in SCALE_CONTENDERS:
                done += 1
                _progress(f"scale [{done}/{total}] {name} on {side}²")
                table[side][name] = in_fresh_process(
                    {"side": side, "contender": name, "repeat": args.scale_repeat}, timeout=1800
                )
        scale = table
    given = list(argv if argv is not None else sys.argv[1:])
    command = " ".join([".venv/bin/python benchmarks/bench_planner.py", *given])
    text = markdown(
        speed_rows,
        memory,
        scale,
        command,
        args.repeat,
        (load_start, load_average()),
        compile_s,
    )
    print(text)
    if not args.no_write:
        write_results(text)
        print(f"wrote the ## planner section of {RESULTS.relative_to(REPO)}", file=sys.stderr)
    return 0 if all(r.agree is not False for r in speed_rows) else 1


if __name__ == "__main__":
    sys.exit(main())
