"""Progress in a log: one plain line per finished chunk, throttled, first and last always."""

from __future__ import annotations

import io

import pytest
from rich.console import Console

from iastar.bench import progress


class _Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_a_log_gets_plain_lines_first_throttled_and_last(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock()
    monkeypatch.setattr(progress.time, "monotonic", clock)
    stream = io.StringIO()
    shown = progress.make_progress(Console(file=stream, width=200))
    assert isinstance(shown, progress.LogProgress)  # a StringIO is no terminal
    task = shown.add_task("movingai", total=100)
    for _ in range(10):  # ten chunks of 10 queries, 3 s apart
        clock.now += 3.0
        shown.advance(task, 10)
    lines = stream.getvalue().splitlines()
    # The first chunk (t=3), then one LOG_EVERY_S or more after it (t=15), t=27, and the last.
    assert [line.split("  ")[1].split(" ")[0] for line in lines] == [
        "10/100",
        "50/100",
        "90/100",
        "100/100",
    ]
    assert lines[0] == "movingai  10/100 queries (10 %), 3 s elapsed, ~27 s left"
    assert lines[-1] == "movingai  100/100 queries (100 %), 30 s elapsed"


def test_a_terminal_gets_the_rich_bar() -> None:
    console = Console(file=io.StringIO(), force_terminal=True)
    assert not isinstance(progress.make_progress(console), progress.LogProgress)


@pytest.mark.parametrize(
    ("seconds", "text"), [(0.4, "0 s"), (89, "89 s"), (600, "10 min"), (9000, "2.5 h")]
)
def test_spans_read_in_the_unit_a_person_would_use(seconds: float, text: str) -> None:
    assert progress.line("x", 1, 1, seconds).endswith(f"{text} elapsed")
