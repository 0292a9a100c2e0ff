"""The built-in map library: named maps stored as small data files in ``maps/library/``.

``maps/library/index.yaml`` lists every map: its data file (a plain file name
in that folder), a description that says how the map was made, an optional
resolution and its named start/goal pairs. A name resolves only through that
index, and the file it names must sit directly in the library folder, so no
name can reach a path outside it (``"../x"``, ``"/etc/passwd"`` are not names).

The paper (Processes 2024, 12(5), 855) does not publish its maps; the
``paper-*`` maps are ours, built in the spirit of its figures, and each
description says how.

References
----------
Processes 2024, 12(5), 855, §4.1-4.2, Fig. 12, 14-15, 17-19, Tables 1 and 3-6.
DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from maps.errors import MapFormatError
from maps.model import StartGoal

LIBRARY_DIR = Path(__file__).resolve().parent / "library"
"""Folder that holds the library's data files and ``index.yaml``."""

INDEX_FILE = LIBRARY_DIR / "index.yaml"

_NAME = re.compile(r"^[a-z0-9][a-z0-9-]{0,63}$")


@dataclass(frozen=True)
class LibraryEntry:
    """One built-in map as the index describes it."""

    name: str
    """The name users type (``paper-exp1``)."""
    path: Path
    """Its data file, inside :data:`LIBRARY_DIR`."""
    description: str
    """How the map was made (and, for ``paper-*``, that the paper publishes none)."""
    pairs: tuple[StartGoal, ...]
    """Named start/goal pairs, in index order."""
    resolution: float
    """Metres per cell."""


def is_name(value: object) -> bool:
    """Whether ``value`` is a string shaped like a library name (lower-case, digits, ``-``)."""
    return isinstance(value, str) and bool(_NAME.match(value))


def library_names() -> list[str]:
    """Names of the built-in maps, in the order ``iastar maps list`` shows them.

    Examples
    --------
    >>> "paper-exp1" in library_names()
    True
    """
    return list(_index())


def entry(name: str) -> LibraryEntry:
    """The index entry of the built-in map ``name``.

    Raises
    ------
    KeyError
        ``name`` is not a built-in map (the message lists the names).
    """
    index = _index()
    if name not in index:
        raise KeyError(
            f"{name!r} is not a built-in map; built-in maps: {', '.join(index)}. "
            "Pass a file path to load a file."
        )
    return index[name]


@cache
def _index() -> dict[str, LibraryEntry]:
    import yaml  # deferred: importing maps should stay cheap

    data = yaml.safe_load(INDEX_FILE.read_text(encoding="utf-8"))
    entries: dict[str, LibraryEntry] = {}
    for name, raw in data.items():
        entries[name] = _entry(name, raw)
    return entries


def _entry(name: str, raw: dict[str, Any]) -> LibraryEntry:
    # The index ships with the package, but it is still checked: a bad edit must fail loudly.
    if not is_name(name):
        raise MapFormatError(INDEX_FILE, found=repr(name), expected="a lower-case library name")
    file_name = str(raw["file"])
    path = (LIBRARY_DIR / file_name).resolve()
    if "/" in file_name or "\\" in file_name or path.parent != LIBRARY_DIR:
        raise MapFormatError(
            INDEX_FILE, found=repr(file_name), expected="a file name inside maps/library/"
        )
    pairs = tuple(
        StartGoal(
            str(pair["name"]),
            (int(pair["start"][0]), int(pair["start"][1])),
            (int(pair["goal"][0]), int(pair["goal"][1])),
        )
        for pair in raw.get("pairs", ())
    )
    return LibraryEntry(
        name,
        path,
        " ".join(str(raw.get("description", "")).split()),
        pairs,
        float(raw.get("resolution", 1.0)),
    )
