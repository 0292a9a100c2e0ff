"""Where the CPU of ``iastar bench movingai`` goes: kernels, planner Python, runner, map loading.

Runs ``--limit`` scenarios per Moving AI map (A*, IA*, Theta*) in one process under
py-spy (``pip install py-spy``; a sampling profiler, so the Python parts are not
inflated the way a tracing profiler inflates them) and sorts every sample inside
``runner.execute`` into one of these groups by its stack:

- kernel: A*/IA* search, Theta* search, smoothing (the compiled numba code; py-spy
  sees the Python line that called it);
- planner Python around the kernels (validation, metrics, path conversion);
- runner (records, tasks) and map loading/decoding.

Prints the shares, and the planner's busiest Python functions. ``--run`` is the
workload alone (what py-spy samples).
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def workload(limit: int, folder: Path | None) -> None:
    sys.path.insert(0, str(REPO))
    from iastar.bench import BenchConfig, movingai, work
    from iastar.bench.runner import execute

    config = (
        BenchConfig(limit=limit)
        if folder is None
        else BenchConfig(limit=limit, movingai_dir=folder)
    )
    plan = movingai.build(config)
    work.warm_up()
    began, cpu = time.perf_counter(), time.process_time()
    execution = execute(plan.queries, workers=1)
    planning = sum(r.time_s for r in execution.records)
    print(
        f"{len(execution.records):,} plans in {time.perf_counter() - began:.1f} s wall, "
        f"{time.process_time() - cpu:.1f} CPU s; planner's own timer: {planning:.1f} s"
    )


def group(stack: str) -> str:
    frames = stack.split(";")
    leaf = frames[-1]
    if "kernel_smooth" in stack:
        return (
            "kernel: smoothing"
            if "fast.py" in leaf or "planner/kernel/" in leaf
            else "planner Python"
        )
    if "_search (planner/fast.py" in leaf:  # py-spy names a compiled call by its caller
        return "kernel: Theta* search" if "kernel_theta_star" in stack else "kernel: A*/IA* search"
    if "plan (planner/plan.py" in stack:
        return "planner Python"
    if "grid_of" in stack or "load_source" in stack or "from_source" in stack:
        return "map loading and decoding"
    return "runner (records, tasks)"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="profile_bench.py", description=__doc__.split("\n")[0])
    parser.add_argument("--limit", type=int, default=100, help="scenarios per map (default 100)")
    parser.add_argument("--dir", type=Path, default=None, help="Moving AI folder")
    parser.add_argument("--run", action="store_true", help="only run the workload")
    args = parser.parse_args(argv)
    if args.run:
        workload(args.limit, args.dir)
        return 0
    spy = shutil.which("py-spy") or str(Path(sys.executable).with_name("py-spy"))
    if not Path(spy).exists():
        print("py-spy is not installed: pip install py-spy", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "samples.txt"
        command = [sys.executable, __file__, "--run", "--limit", str(args.limit)]
        if args.dir is not None:
            command += ["--dir", str(args.dir)]
        subprocess.run(
            [spy, "record", "-r", "250", "-f", "raw", "-o", str(raw), "--", *command], check=True
        )
        lines = raw.read_text().splitlines()
    groups: collections.Counter[str] = collections.Counter()
    planner_leaves: collections.Counter[str] = collections.Counter()
    for line in lines:
        stack, count = line.rsplit(" ", 1)
        if "execute (iastar/bench/runner.py" not in stack:
            continue  # imports, warm-up, building the suite
        name = group(stack)
        groups[name] += int(count)
        if name == "planner Python":
            planner_leaves[re.sub(r":\d+\)", ")", stack.split(";")[-1])] += int(count)
    total = sum(groups.values())
    print(f"\n{total:,} samples inside runner.execute")
    for name, count in groups.most_common():
        print(f"  {name:<32} {100 * count / total:5.1f} %")
    print("busiest planner Python functions (share of all samples):")
    for name, count in planner_leaves.most_common(8):
        print(f"  {100 * count / total:5.1f} %  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
