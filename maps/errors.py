"""The one exception that every map reader and writer raises for bad input.

A map file that cannot be read raises :class:`MapFormatError` and nothing is
half-loaded: readers parse into local arrays and build the ``GridMap`` only at
the end. The error names the file, the line and column where there is one,
what was expected there and what was found, so a user can fix the file.
"""

from __future__ import annotations

from os import PathLike


class MapFormatError(ValueError):
    """A map file (or map description) is malformed, too large, or unreadable.

    Parameters
    ----------
    path : str or path-like or None
        The file concerned (``None`` for in-memory input such as a dict).
    line : int, optional
        1-based line number, when the format is line-oriented.
    column : int, optional
        1-based column number within ``line``.
    found : str
        What the reader found (quoted or described), e.g. ``"'x'"``.
    expected : str
        What the reader expected there, e.g. ``"'#', '.', 'S' or 'G'"``.
    hint : str, optional
        How to fix it, appended to the message.

    Examples
    --------
    >>> error = MapFormatError("a.txt", 3, 5, found="'x'", expected="'#' or '.'")
    >>> str(error)
    "a.txt:3:5: expected '#' or '.', found 'x'"
    >>> isinstance(error, ValueError)
    True
    """

    def __init__(
        self,
        path: str | PathLike[str] | None,
        line: int | None = None,
        column: int | None = None,
        *,
        found: str,
        expected: str,
        hint: str | None = None,
    ) -> None:
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        self.found = found
        self.expected = expected
        self.hint = hint
        where = self.path if self.path is not None else "<map>"
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        message = f"{where}: expected {expected}, found {found}"
        if hint:
            message += f". {hint}"
        super().__init__(message)

    def __reduce__(self) -> tuple[object, ...]:
        # Keyword-only fields: pickle (multiprocessing in the benches) needs the full recipe.
        return (_rebuild, (self.path, self.line, self.column, self.found, self.expected, self.hint))


def _rebuild(
    path: str | None,
    line: int | None,
    column: int | None,
    found: str,
    expected: str,
    hint: str | None,
) -> MapFormatError:
    return MapFormatError(path, line, column, found=found, expected=expected, hint=hint)
