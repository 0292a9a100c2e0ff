"""Theta* with ``clearance``: the compiled kernel against the reference generator.

Per map (random 64², 128² and 256² at 20 % obstacles, random 256² at 35 %, a
256² rooms map; S and G the free cells nearest two opposite corners of the
largest component) and per clearance (0.8 m and 1.5 m at 1 m cells), the median
of ``--repeat`` interleaved rounds (after one untimed call each) of

* ``reference``: ``plan(grid, s, g, "theta-star", clearance=c, engine="reference",
  record=False)``, the generator;
* ``kernel``: the same with ``engine="kernel"`` (what ``engine="auto"`` takes);
* ``kernel, no clearance``: ``plan(..., "theta-star", engine="kernel", record=False)``,
  to show what the clearance test costs the kernel.

Each row also says whether the two engines gave the same raw path and counts
(column ``same``; the script exits with status 1 if one differs).

Run ``python benchmarks/bench_theta_clearance.py --help``. The Markdown summary
replaces the ``## Theta* clearance`` section of ``benchmarks/RESULTS.md`` unless
``--no-write`` is given.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from bench_planner import (  # beside this script
    Case,
    interleaved_medians,
    load_average,
    machine,
    random_case,
    rooms_case,
)
from results_file import write_section

REPO = Path(__file__).resolve().parent.parent
SECTION = "## Theta* clearance: kernel against the generator"
CLEARANCES = (0.8, 1.5)
"""Metres, at 1 m cells: just above r = 1/√2 (the smoothing's default D), and 1.5 cells."""


@dataclass(frozen=True)
class Row:
    case: str
    clearance: float
    reference_s: float
    kernel_s: float
    plain_s: float
    expanded: int
    same: bool


def measure(case: Case, clearance: float, repeat: int) -> Row:
    import planner

    def run(engine: str, c: float) -> planner.PlanResult:
        return planner.plan(
            case.grid,
            case.start,
            case.goal,
            "theta-star",
            engine=engine,
            record=False,
            clearance=c,
        )

    reference, kernel = run("reference", clearance), run("kernel", clearance)
    same = (reference.status, reference.raw_path, reference.metrics.expanded) == (
        kernel.status,
        kernel.raw_path,
        kernel.metrics.expanded,
    ) and reference.metrics.generated == kernel.metrics.generated
    times = interleaved_medians(
        {
            "reference": lambda: run("reference", clearance),
            "kernel": lambda: run("kernel", clearance),
            "plain": lambda: run("kernel", 0.0),
        },
        repeat,
    )
    return Row(
        case.name,
        clearance,
        times["reference"],
        times["kernel"],
        times["plain"],
        kernel.metrics.expanded,
        same,
    )


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f}" if seconds < 10 else f"{seconds * 1e3:.0f}"


def markdown(rows: Sequence[Row], command: str, repeat: int, loads: tuple[str, str]) -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        SECTION,
        "",
        f"Command: `{command}` ({stamp}; medians of {repeat} interleaved rounds, "
        f"`record=False`). Load average (1, 5, 15 min) {loads[0]} at the start and "
        f"{loads[1]} at the end: the machine is shared, so read the ratios.",
        "",
        f"Machine: {machine()}.",
        "",
        "| map | clearance (m) | expanded | reference (ms) | kernel (ms) "
        "| reference ÷ kernel | kernel, no clearance (ms) | kernel ÷ no clearance | same |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r.case} | {r.clearance:g} | {r.expanded:,} | {_ms(r.reference_s)} "
            f"| {_ms(r.kernel_s)} | {r.reference_s / r.kernel_s:.0f}× | {_ms(r.plain_s)} "
            f"| {r.kernel_s / r.plain_s:.2f}× | {'yes' if r.same else 'NO'} |"
        )
    lines.append("")
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="bench_theta_clearance.py", description=__doc__.splitlines()[0]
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
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    import planner

    load_start = load_average()
    planner.warm_up()
    cases = [random_case(side, 0.20) for side in (64, 128, 256)]
    cases += [random_case(256, 0.35), rooms_case(256)]
    rows = []
    for i, case in enumerate(cases, start=1):
        for clearance in CLEARANCES:
            print(f"  [{i}/{len(cases)}] {case.name}, clearance {clearance:g} m", file=sys.stderr)
            rows.append(measure(case, clearance, args.repeat))
    given = list(argv if argv is not None else sys.argv[1:])
    command = " ".join([".venv/bin/python benchmarks/bench_theta_clearance.py", *given])
    text = markdown(rows, command, args.repeat, (load_start, load_average()))
    print(text)
    if not args.no_write:
        write_section(text)
        print(f"wrote the {SECTION} section of benchmarks/RESULTS.md", file=sys.stderr)
    return 0 if all(r.same for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
