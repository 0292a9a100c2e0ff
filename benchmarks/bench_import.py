"""What ``import planner`` costs, and what the first look at ``planner.ALGORITHMS`` adds.

Each sample is a fresh interpreter that times, with ``time.perf_counter``, ``import
planner`` and then ``list(planner.ALGORITHMS)`` (where the ``iastar.algorithms``
entry points are scanned, if they were not at import). With ``--baseline DIR``
(a folder holding another ``planner/``, e.g. ``git archive main planner | tar -x -C
DIR``) the same is measured on that copy, interleaved with this checkout's
samples so that the machine's load falls on both alike, and the ratio is printed. Both
copies are byte-compiled first.

Usage: ``.venv/bin/python benchmarks/bench_import.py [--repeats 31] [--baseline DIR]``
"""

from __future__ import annotations

import argparse
import compileall
import json
import statistics
import subprocess
import sys
from pathlib import Path

PROBE = """
import json, time
begin = time.perf_counter()
import planner
imported = time.perf_counter()
names = list(planner.ALGORITHMS)
listed = time.perf_counter()
print(json.dumps({"import": imported - begin, "list": listed - imported, "file": planner.__file__}))
"""

REPO = Path(__file__).resolve().parent.parent


def _sample(where: Path) -> dict[str, float]:
    out = subprocess.run(
        [sys.executable, "-c", PROBE], cwd=where, check=True, capture_output=True, text=True
    )
    sample = json.loads(out.stdout)
    assert Path(sample["file"]).resolve().is_relative_to(where.resolve()), sample["file"]
    return {"import": sample["import"], "list": sample["list"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=31)
    parser.add_argument("--baseline", type=Path, default=None)
    args = parser.parse_args()
    sources = {"this checkout": REPO}
    if args.baseline is not None:
        sources = {"baseline": args.baseline, **sources}
    samples: dict[str, list[dict[str, float]]] = {name: [] for name in sources}
    for where in sources.values():
        # Bytecode for both (PYTHONDONTWRITEBYTECODE would leave one compiling each time),
        # then one sample each to warm the file cache.
        compileall.compile_dir(where / "planner", quiet=1)
        _sample(where)
    for _ in range(args.repeats):
        for name, where in sources.items():
            samples[name].append(_sample(where))
    medians: dict[str, dict[str, float]] = {}
    print(f"{'source':<15} {'import planner (ms)':>19} {'first list (ms)':>16} {'both (ms)':>10}")
    for name, rows in samples.items():
        medians[name] = {
            key: statistics.median(row[key] for row in rows) for key in ("import", "list")
        }
        both = statistics.median(row["import"] + row["list"] for row in rows)
        m = medians[name]
        print(f"{name:<15} {m['import'] * 1e3:>19.1f} {m['list'] * 1e3:>16.1f} {both * 1e3:>10.1f}")
    if "baseline" in medians:
        ratio = medians["this checkout"]["import"] / medians["baseline"]["import"]
        print(f"import planner, this checkout / baseline: {ratio:.2f}")
    print(f"medians of {args.repeats} fresh interpreters each")


if __name__ == "__main__":
    main()
