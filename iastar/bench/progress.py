"""How a bench run shows its progress: a rich bar on a terminal, plain lines in a log.

A run on a cluster or under CI writes to a file or a pipe, where a live bar
shows nothing until the end. There, :class:`LogProgress` prints one line per
finished chunk (at most one every :data:`LOG_EVERY_S` seconds per suite, plus the
first and the last), so a log shows how far a run got and when.
"""

from __future__ import annotations

import time
from typing import Any, Protocol

LOG_EVERY_S = 10.0
"""Least seconds between two plain progress lines of one suite (first and last always print)."""


class Progress(Protocol):
    """What a bench run needs of its progress display (rich's ``Progress`` has it)."""

    def start(self) -> None: ...
    def stop(self) -> None: ...
    def add_task(self, description: str, *, total: float | None = ...) -> Any: ...
    def advance(self, task_id: Any, advance: float = ...) -> None: ...


def make_progress(console: Any | None) -> Progress:
    """A rich bar when ``console`` (default: stderr) is a terminal, else :class:`LogProgress`."""
    from rich.console import Console

    console = console or Console(stderr=True)
    if not console.is_terminal:
        return LogProgress(console)
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    return Bar(
        TextColumn("{task.description:<15}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("elapsed"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        transient=False,
    )


class _Task:
    def __init__(self, description: str, total: int) -> None:
        self.description = description
        self.total = total
        self.done = 0
        self.started = time.monotonic()
        self.last_line = -float("inf")  # so the first finished chunk prints


class LogProgress:
    """Progress as plain lines: ``movingai  2,800/33,600 queries (8 %), 12 s elapsed, ~2 min left``.

    A suite prints a line at its first and its last finished chunk, and between them at most
    one every :data:`LOG_EVERY_S` seconds.
    """

    def __init__(self, console: Any) -> None:
        self._console = console
        self._tasks: list[_Task] = []

    def start(self) -> None:
        """Nothing to set up: lines are printed as work finishes."""

    def stop(self) -> None:
        """Nothing to tear down."""

    def add_task(self, description: str, *, total: float | None = None) -> int:
        """Start counting a suite of ``total`` queries; returns its task id."""
        self._tasks.append(_Task(description, int(total or 0)))
        return len(self._tasks) - 1

    def advance(self, task_id: int, advance: float = 1) -> None:
        """Count ``advance`` more finished queries, and print a line when one is due."""
        task = self._tasks[task_id]
        task.done += int(advance)
        now = time.monotonic()
        if task.done < task.total and now - task.last_line < LOG_EVERY_S:
            return
        task.last_line = now
        self._console.print(line(task.description, task.done, task.total, now - task.started))


def line(description: str, done: int, total: int, elapsed_s: float) -> str:
    """One progress line; the time left assumes the rest goes at the pace so far."""
    share = done / total if total else 1.0
    text = f"{description}  {done:,}/{total:,} queries ({100 * share:.0f} %)"
    text += f", {_span(elapsed_s)} elapsed"
    if 0 < done < total:
        text += f", ~{_span(elapsed_s * (total - done) / done)} left"
    return text


def _span(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
