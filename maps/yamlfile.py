"""Safe YAML/JSON parsing that keeps line numbers for error messages.

Both the ROS map_server YAML and the geometric map descriptions are parsed
here, with ``yaml.safe_load`` semantics (no arbitrary objects). ``line_of``
finds the line of a key, so a bad value is reported where it is written.
JSON is a subset of YAML 1.2 in practice, so JSON descriptions go through the
same parser (``json`` is tried first for an exact JSON error position).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from maps.errors import MapFormatError


class Document:
    """A parsed YAML/JSON mapping with the line number of each top-level key."""

    def __init__(self, data: dict[str, Any], lines: dict[str, int], path: Path | None) -> None:
        self.data = data
        self.lines = lines
        self.path = path

    def line_of(self, key: str) -> int | None:
        """1-based line of ``key`` (``None`` when absent or unknown)."""
        return self.lines.get(key)

    def error(
        self, key: str | None, *, found: str, expected: str, hint: str | None = None
    ) -> MapFormatError:
        """A :class:`MapFormatError` placed at ``key``'s line."""
        line = self.line_of(key) if key is not None else None
        return MapFormatError(self.path, line, found=found, expected=expected, hint=hint)


def parse_mapping(text: str, path: Path | None, *, what: str) -> Document:
    """Parse ``text`` (YAML or JSON) into a top-level mapping.

    Raises
    ------
    MapFormatError
        Not valid YAML/JSON, or the top level is not a mapping.
    """
    import yaml  # deferred: maps should import fast

    is_json = path is not None and path.suffix.lower() == ".json"
    if is_json:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise MapFormatError(
                path, error.lineno, error.colno, found=error.msg, expected="valid JSON"
            ) from None
        except RecursionError:
            raise MapFormatError(path, found="nesting too deep", expected="valid JSON") from None
        return _document(data, {}, path, what)
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        column = mark.column + 1 if mark is not None else None
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise MapFormatError(
            path, line, column, found=str(problem), expected="valid YAML"
        ) from None
    except (RecursionError, ValueError, TypeError, OverflowError) as error:
        # PyYAML raises these on pathological scalars or nesting (e.g. huge ints, deep lists).
        raise MapFormatError(path, found=f"{type(error).__name__}", expected="valid YAML") from None
    lines: dict[str, int] = {}
    if isinstance(node, yaml.MappingNode):
        for key_node, _value in node.value:
            if isinstance(key_node, yaml.ScalarNode):
                lines.setdefault(str(key_node.value), key_node.start_mark.line + 1)
    return _document(data, lines, path, what)


def _document(data: object, lines: dict[str, int], path: Path | None, what: str) -> Document:
    if not isinstance(data, dict):
        raise MapFormatError(
            path, found=f"a {type(data).__name__} at the top level", expected=f"a mapping ({what})"
        )
    return Document({str(key): value for key, value in data.items()}, lines, path)


def number(doc: Document, key: str, value: object) -> float:
    """``value`` as a finite float, or a :class:`MapFormatError` at ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise doc.error(key, found=f"{key}: {value!r}", expected=f"a number for {key!r}")
    try:
        result = float(value)
    except OverflowError:
        raise doc.error(key, found=f"{key}: {value!r}", expected="a finite number") from None
    if result != result or result in (float("inf"), float("-inf")):
        raise doc.error(key, found=f"{key}: {value!r}", expected="a finite number")
    return result
