"""``iastar bench``: reproduce the paper's tables and test its claims on the Moving AI maps."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

from iastar import plugins
from iastar.data import ENV_VAR, default_movingai_dir

EPILOG = """\
examples:
  iastar bench paper --out docs/results/paper
  iastar bench movingai --out docs/results/movingai --workers 2
  iastar bench movingai --limit 20               (a quick look: 20 scenarios per map)
  iastar bench movingai --limit 1 --with-taut    (+ IA* + taut, IA* + taut + repair)
  iastar bench paper-table3 --repeats 5 --workers 1
  iastar bench movingai --cluster local --workers 2   (a Dask cluster on this machine)
  iastar bench movingai --dir DIR --cluster tcp://10.0.0.5:8786   (a running scheduler)

Times are medians of repeated runs of search + smoothing (compilation and warm-up excluded);
the paper's are MATLAB seconds, so compare ratios, never seconds. Ctrl-C stops the run and
still writes the report of what finished.
"""


def _suite_help() -> str:
    from iastar.bench import GROUP_SUMMARIES, SUITE_ORDER, SUITES

    lines = ["suites:"]
    for name in SUITE_ORDER:
        summary = SUITES[name].summary if name in SUITES else GROUP_SUMMARIES[name]
        lines.append(f"  {name:<15} {summary}")
    return "\n".join(lines)


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1; got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1; got {value}")
    return value


def _cluster(text: str) -> str:
    from iastar.bench.cluster import cluster_address

    try:
        return cluster_address(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def register(subparsers: Any) -> None:
    """Add the ``bench`` subcommand."""
    from iastar.bench import SUITE_ORDER

    parser = subparsers.add_parser(
        "bench",
        help="reproduce the paper's tables; Moving AI benchmark",
        description=(
            "Run a benchmark suite, print its tables beside the paper's figures and, with "
            "--out, write a report folder (report.md, one CSV per table, results.json or "
            "results.json.gz above 5 MB, PNG charts).\n\n" + _suite_help()
        ),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("suite", metavar="SUITE", choices=SUITE_ORDER, help="which suite to run")
    parser.add_argument("--out", metavar="DIR", type=Path, help="write the report folder here")
    parser.add_argument(
        "--workers", metavar="N", type=_positive, default=None,
        help="worker processes (default: the machine's cores; 1 runs in this process)",
    )  # fmt: skip
    parser.add_argument(
        "--cluster", metavar="ADDRESS", type=_cluster, default=None,
        help="run the tasks on Dask (pip install 'iastar[cluster]'): tcp://HOST:PORT of a "
        "running `dask scheduler` (its workers need no shared files; --workers is then "
        "ignored), or 'local' for a cluster of --workers processes here",
    )  # fmt: skip
    parser.add_argument(
        "--limit", metavar="N", type=_positive, default=None,
        help="at most N queries per map (Moving AI scenarios, spread over the buckets; "
        "Table 2 maps; Table 3 groups) for a quick look",
    )  # fmt: skip
    parser.add_argument(
        "--repeats", metavar="N", type=_positive, default=None,
        help="timing repeats per query, median kept (default: 20 for Tables 1, 3, 4-6; "
        "5 for Table 2; 3 for the ablation; 1 for movingai)",
    )  # fmt: skip
    parser.add_argument(
        "--dir", metavar="DIR", type=Path, default=default_movingai_dir(),
        help=(
            f"folder of .map + .map.scen files (default: ${ENV_VAR}, else the "
            "repository's benchmarks/movingai)"
        ),
    )  # fmt: skip
    parser.add_argument(
        "--seed", metavar="S", type=int, default=0,
        help="seed of the generated maps (Table 2) and of ACO (default: 0)",
    )  # fmt: skip
    parser.add_argument(
        "--engine", choices=("auto", "kernel", "reference"), default="auto",
        help="planner engine (default: auto, the compiled kernel where it can)",
    )  # fmt: skip
    parser.add_argument(
        "--algo", metavar="NAME", action="append", default=[],
        help="also run this registered algorithm (repeatable; e.g. one a --plugin registers) "
        "with its default options, as a column beside the suite's own",
    )  # fmt: skip
    parser.add_argument(
        "--with-taut", action="store_true",
        help="movingai only: also run 'IA* + taut' and 'IA* + taut + repair' beside the "
        "paper's IA*. Off by default because the taut smoothing costs about 20x the search "
        "(0.01-0.5 s a query on 512x512 maps, benchmarks/RESULTS.md): pair it with --limit N "
        "for a quick look",
    )  # fmt: skip
    plugins.add_argument(parser)
    parser.add_argument("--no-charts", action="store_true", help="do not draw PNG charts")
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="show no progress (a bar on a terminal, a line per finished chunk in a log)",
    )
    parser.set_defaults(func=run)


def _known_algorithms(names: list[str], suite: str) -> list[str]:
    """``--algo`` names, each checked against the registry (after ``--plugin`` ran)."""
    import planner

    if names and suite != "movingai":
        raise planner.InvalidParameter(
            f"--algo applies to the movingai suite only; got suite {suite!r}. "
            "Run `iastar bench movingai --algo NAME`."
        )
    for name in names:
        if name not in planner.ALGORITHMS:
            raise planner.UnknownAlgorithm(
                f"--algo {name!r} is not registered; the registered ones are: "
                f"{', '.join(planner.ALGORITHMS)} (load yours with --plugin FILE.py)."
            )
    return names


def _with_taut(asked: bool, suite: str) -> bool:
    """``--with-taut``, refused for the suites it does not change."""
    import planner

    if asked and suite != "movingai":
        raise planner.InvalidParameter(
            f"--with-taut applies to the movingai suite only; got suite {suite!r} (the "
            "ablation in `iastar bench paper` already has both taut rows). "
            "Run `iastar bench movingai --limit N --with-taut`."
        )
    return asked


def run(args: argparse.Namespace) -> int:
    """Run the suite, print its tables, write the report; 0 when done, 130 when interrupted."""
    from rich.console import Console

    from iastar.bench import BenchConfig, run_bench
    from iastar.bench.report import execution_notes
    from iastar.bench.runner import default_workers
    from iastar.bench.tables import print_tables

    config = BenchConfig(
        workers=args.workers or default_workers(),
        limit=args.limit,
        repeats=args.repeats,
        movingai_dir=args.dir,
        seed=args.seed,
        engine=args.engine,
        charts=not args.no_charts,
        algorithms=tuple(_known_algorithms(args.algo, args.suite)),
        cluster=args.cluster,
        plugins=tuple(plugins.LOADED),
        taut=_with_taut(args.with_taut, args.suite),
    )
    console = Console()
    if not console.is_terminal:  # piped into a file: do not squeeze the tables into 80 columns
        console = Console(width=200)
    err = Console(stderr=True)
    command = "iastar " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv else ""
    try:
        outcome = run_bench(
            args.suite,
            config,
            out=args.out,
            command=command or f"iastar bench {args.suite}",
            progress=not args.no_progress,
            console=err,
        )
    except ImportError as error:  # no Dask, or a plugin that does not import
        print(f"iastar bench: error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    for section in outcome.sections:
        console.rule(section.suite.title)
        for line in section.output.summary:
            console.print(line, highlight=False)
        for note in section.plan.notes:
            console.print(f"• {note}", highlight=False, style="dim")
        print_tables([t for t in section.output.tables if t.in_text], console)
        for note in section.output.notes:
            console.print(f"• {note}", highlight=False)
        for line in execution_notes(section.execution):
            if line:
                err.print(line.replace("**", ""), highlight=False)
        if section.chart_note:
            console.print(section.chart_note, style="yellow")
    console.print(f"Total wall time: {outcome.wall_s:.1f} s on {outcome.backend}", highlight=False)
    if outcome.files:
        console.print(f"Report written to {args.out}/ ({len(outcome.files)} files + charts)")
    if outcome.interrupted:
        skipped = f"; not started: {', '.join(outcome.skipped)}" if outcome.skipped else ""
        err.print(f"interrupted: wrote what finished{skipped}")
        return 130
    return 0
