"""A result table, and its three renderings: terminal (rich), Markdown and CSV.

A :class:`Table` holds raw values (numbers stay numbers, so the CSV keeps full
precision); each renderer formats them. ``None`` is an empty cell: the paper
has no figure there, or the measure does not apply.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

Value = str | int | float | bool | None


@dataclass(frozen=True)
class Table:
    """One table of a report.

    Attributes
    ----------
    name : str
        File stem of its CSV (``table1`` → ``table1.csv``); unique within a report.
    title : str
        Heading shown above it.
    columns : tuple of str
        Column headers.
    rows : tuple of tuple of Value
        The cells, raw.
    notes : tuple of str
        Sentences printed under the table (what differs from the paper and why).
    formats : dict of str to str
        Optional per-column format spec for the text renderings (e.g. ``".4f"``).
    in_text : bool
        Whether the terminal and ``report.md`` show it (False: too long, CSV only).
    """

    name: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Value, ...], ...]
    notes: tuple[str, ...] = ()
    formats: dict[str, str] = field(default_factory=dict)
    in_text: bool = True

    def column(self, header: str) -> list[Value]:
        """The values of one column, by header."""
        index = self.columns.index(header)
        return [row[index] for row in self.rows]

    def cell_text(self, column: str, value: Value) -> str:
        """One cell as text, with the column's format."""
        return format_value(value, self.formats.get(column))


def format_value(value: Value, spec: str | None = None) -> str:
    """A cell as text: floats to 4 significant figures unless ``spec`` says otherwise.

    Examples
    --------
    >>> format_value(43.36473)
    '43.36'
    >>> format_value(0.000123456)
    '0.0001235'
    >>> format_value(None)
    ''
    >>> format_value(True)
    'yes'
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        if math.isinf(value):
            return "∞"
        if spec:
            return format(value, spec)
        if value == 0:
            return "0"
        magnitude = abs(value)
        if magnitude >= 1000:
            return f"{value:,.0f}"
        decimals = max(0, 3 - math.floor(math.log10(magnitude)))
        return f"{value:.{decimals}f}"
    if isinstance(value, int):
        return f"{value:,}" if abs(value) >= 10000 else str(value)
    return str(value)


def to_markdown(table: Table) -> str:
    """The table as GitHub Markdown (heading, pipe table, notes as a list)."""
    lines = [f"### {table.title}", ""]
    lines.append("| " + " | ".join(table.columns) + " |")
    lines.append("| " + " | ".join(_align(table, c) for c in table.columns) + " |")
    for row in table.rows:
        texts = (table.cell_text(c, v) for c, v in zip(table.columns, row, strict=True))
        cells = [text.replace("|", "\\|") for text in texts]
        lines.append("| " + " | ".join(cells) + " |")
    if table.notes:
        lines.append("")
        lines.extend(f"- {note}" for note in table.notes)
    lines.append("")
    return "\n".join(lines)


def _align(table: Table, column: str) -> str:
    values = [v for v in table.column(column) if v is not None]
    numeric = values and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
    )
    return "---:" if numeric else "---"


def to_csv(table: Table) -> str:
    """The table as CSV with raw values (floats at full precision, empty for None)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(table.columns)
    for row in table.rows:
        writer.writerow(["" if v is None else _csv_value(v) for v in row])
    return buffer.getvalue()


def _csv_value(value: Value) -> str:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "nan")
    return str(value)


def to_rich(table: Table) -> Any:
    """The table as a ``rich.table.Table`` (imported here: rich is only needed to print)."""
    from rich.table import Table as RichTable

    rich_table = RichTable(title=table.title, title_justify="left", show_lines=False)
    for column in table.columns:
        values = [v for v in table.column(column) if v is not None]
        numeric = values and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
        )
        rich_table.add_column(column, justify="right" if numeric else "left")
    for row in table.rows:
        style = "dim" if row and row[0] == "" else None
        rich_table.add_row(
            *(table.cell_text(c, v) for c, v in zip(table.columns, row, strict=True)), style=style
        )
    return rich_table


def print_tables(tables: Sequence[Table], console: Any | None = None) -> None:
    """Print tables and their notes on the terminal."""
    from rich.console import Console

    console = console or Console()
    for table in tables:
        console.print(to_rich(table))
        for note in table.notes:
            console.print(f"  • {note}", highlight=False)
        console.print()
