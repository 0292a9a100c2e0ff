"""Time the compiled best-first loop through ``plan()``: A*, IA*, Theta* on a Moving AI sample.

Every ``--every``-th scenario of each map in ``--maps`` is planned with
``plan(..., record=False, engine="kernel")`` for A* (no corner cutting, the
benchmark's rule), IA* and Theta*, in ``--repeats`` interleaved rounds. Each
round sums the CPU time of the ``plan`` calls per algorithm
(``time.thread_time``: other processes' load stays out of it, their cache
and memory contention does not). The script prints the median round per
algorithm, its nodes expanded, the time per expansion, and a digest of
every answer (length, nodes expanded, path cells), so two code versions are checked for equal
answers as well as timed. (On this sample ``best_first`` is about 89 % of
A*'s ``plan`` time, 75 % of IA*'s, 95 % of Theta*'s, by cProfile.)

``--code DIR`` imports ``planner`` (and ``maps``) from another tree, e.g. an
archive of ``main`` (``git archive main | tar -x -C /tmp/base``), so the same
script times the baseline and the change. Run the two alternately, several
times, and compare the medians::

    .venv/bin/python benchmarks/bench_kernel_loop.py --code /tmp/base
    .venv/bin/python benchmarks/bench_kernel_loop.py
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]

MAPS = ("Berlin_0_512", "maze512-32-0", "random512-40-0", "AR0011SR", "64room_000", "arena2")
ALGORITHMS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("A*", "astar", {"corner_cutting": False}),
    ("IA*", "ia-star", {}),
    ("Theta*", "theta-star", {}),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--code", type=Path, default=REPO, help="tree to import planner from")
    parser.add_argument("--maps", nargs="+", default=list(MAPS))
    parser.add_argument("--every", type=int, default=50, help="take every N-th scenario")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    sys.path.insert(0, str(args.code.resolve()))

    import maps
    import maps.movingai
    from planner import plan
    from planner.fast import warm_up

    folder = REPO / "benchmarks" / "movingai"
    queries = []
    for name in args.maps:
        grid = maps.load(folder / f"{name}.map")
        scenarios = maps.movingai.load_scenarios(folder / f"{name}.map.scen", grid=grid)
        queries += [(grid, s.start, s.goal) for s in scenarios[:: args.every]]
    warm_up()

    times: dict[str, list[float]] = {label: [] for label, _, _ in ALGORITHMS}
    digests: dict[str, str] = {}
    expanded: dict[str, int] = {}
    for _ in range(args.repeats):
        for label, algorithm, options in ALGORITHMS:
            total = 0.0
            digest = hashlib.sha256()
            nodes = 0
            for grid, start, goal in queries:
                before = time.thread_time()
                result = plan(
                    grid, start, goal, algorithm, engine="kernel", record=False, **options
                )
                total += time.thread_time() - before
                nodes += result.metrics.expanded
                measures = (result.metrics.length_m, result.metrics.expanded, result.path)
                digest.update(repr(measures).encode())
            times[label].append(total)
            expanded[label] = nodes
            digests.setdefault(label, digest.hexdigest()[:16])
            if digests[label] != digest.hexdigest()[:16]:
                raise SystemExit(f"{label}: the paths changed between rounds")
    load = os.getloadavg()[0]
    print(
        f"code {args.code.resolve()}: {len(queries)} queries from {len(args.maps)} maps "
        f"(every {args.every}th scenario), {args.repeats} rounds, load {load:.2f}"
    )
    for label, _, _ in ALGORITHMS:
        median = statistics.median(times[label])
        per = median / expanded[label] * 1e9
        print(
            f"  {label:7s} median {median:7.3f} s  min {min(times[label]):7.3f} s  "
            f"{expanded[label]} expanded, {per:.0f} ns each  paths {digests[label]}"
        )
    print(f"  sum     median {sum(statistics.median(t) for t in times.values()):7.3f} s")


if __name__ == "__main__":
    start = time.perf_counter()
    main()
    print(f"  (script {time.perf_counter() - start:.0f} s)")
