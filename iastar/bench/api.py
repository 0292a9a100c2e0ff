"""Run a suite (or a group of suites) end to end: plan, execute with progress, tabulate, report."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from iastar.bench import machine
from iastar.bench.backends import Backend, make_backend
from iastar.bench.progress import make_progress
from iastar.bench.report import Section, write_report
from iastar.bench.runner import execute
from iastar.bench.suite import BenchConfig, Suite, resolve
from iastar.bench.work import WorkerSetup


@dataclass(frozen=True)
class BenchOutcome:
    """What :func:`run_bench` did."""

    sections: list[Section]
    """One per suite that ran, in order."""
    interrupted: bool
    """Ctrl-C cut the run short."""
    skipped: list[str]
    """Suites that never started."""
    wall_s: float
    """Wall time of everything, seconds."""
    files: list[Path]
    """Report files written (empty without ``out``)."""
    backend: str = ""
    """Where the work ran."""
    notes: tuple[str, ...] = ()
    """What the user was told about where the work runs (also printed when the run starts)."""


def run_bench(
    name: str,
    config: BenchConfig,
    *,
    out: Path | None = None,
    command: str = "iastar bench",
    progress: bool = False,
    console: Any | None = None,
) -> BenchOutcome:
    """Run the suite(s) ``name`` stands for, and write a report folder when ``out`` is given.

    Parameters
    ----------
    name : str
        A suite or group name (``iastar.bench.SUITES``, ``iastar.bench.GROUPS``).
    config : BenchConfig
        Workers, limit, repeats, folder, seed, engine, charts.
    out : Path, optional
        Report folder.
    command : str, optional
        The command line, recorded in the report.
    progress : bool, optional
        Show the progress with the time left on ``console``'s stream: a rich bar on a
        terminal, a plain line per finished chunk in a log (``iastar.bench.progress``).
    console : rich.console.Console, optional
        Where the progress bar goes (default: stderr).

    Returns
    -------
    BenchOutcome

    Raises
    ------
    LookupError
        ``name`` is no suite.
    FileNotFoundError
        ``movingai`` found no maps in ``config.movingai_dir``.
    ImportError
        ``config.cluster`` is set and Dask is not installed, or a plugin fails to import.
    ConnectionError
        No scheduler (or no worker) answers at ``config.cluster``.
    """
    suites = resolve(name)
    started = time.perf_counter()
    with make_backend(config.workers, config.cluster) as backend:
        warm_up_s = backend.start(WorkerSetup(plugins=config.plugins))
        for note in backend.notes:
            if console is not None:
                console.print(note, highlight=False)
        sections, interrupted, skipped = _run_suites(
            suites, config, backend, warm_up_s, progress, console
        )
        description, notes = backend.description, tuple(backend.notes)
    wall_s = time.perf_counter() - started
    files: list[Path] = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for section in sections:
            _draw(section, out, config)
        files = write_report(
            out,
            sections,
            command=command,
            machine=machine.describe(config.engine),
            wall_s=wall_s,
            interrupted=interrupted,
            skipped=skipped,
        )
    return BenchOutcome(sections, interrupted, skipped, wall_s, files, description, notes)


def _run_suites(
    suites: list[Suite],
    config: BenchConfig,
    backend: Backend,
    warm_up_s: float,
    progress: bool,
    console: Any | None,
) -> tuple[list[Section], bool, list[str]]:
    sections: list[Section] = []
    skipped: list[str] = []
    interrupted = False
    bar = make_progress(console) if progress else None
    try:
        if bar is not None:
            bar.start()
        for index, suite in enumerate(suites):
            if interrupted:
                skipped.append(suite.name)
                continue
            try:
                plan = suite.build(config)
            except KeyboardInterrupt:
                interrupted = True
                skipped.extend(s.name for s in suites[index:])
                break
            task = None
            if bar is not None:
                task = bar.add_task(suite.name, total=len(plan.queries))

            def advance(n: int, task: Any = task) -> None:
                if bar is not None and task is not None:
                    bar.advance(task, n)

            execution = execute(
                plan.queries,
                engine=config.engine,
                chunk_size=suite.chunk_size,
                on_progress=advance,
                backend=backend,
            )
            if not sections:
                execution = replace(execution, warm_up_s=warm_up_s)
            interrupted = interrupted or execution.interrupted
            output = suite.tabulate(plan, execution.records, execution, config)
            sections.append(Section(suite, plan, execution, output))
    finally:
        if bar is not None:
            bar.stop()
    return sections, interrupted, skipped


def _draw(section: Section, out: Path, config: BenchConfig) -> None:
    from iastar.bench import charts

    suite: Suite = section.suite
    if suite.chart is None or not section.execution.records:
        return
    if not config.charts:
        section.chart_note = "Charts skipped (--no-charts)."
        return
    if not charts.available():
        section.chart_note = (
            "Charts skipped: matplotlib is not installed (pip install 'iastar[plots]')."
        )
        return
    section.charts = suite.chart(section.plan, section.execution.records, out)
