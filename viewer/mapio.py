"""Where the viewer's maps come from and go to: the map table, uploads, downloads, random maps.

The Map dropdown resolves names through one table (:class:`MapTable`): the
built-in library's names plus the one MAP given on the command line. A name
from a browser is looked up there and never used as a path. Uploads and
downloads travel as bytes through ``maps.loads`` / ``maps.dumps``
(:func:`read_upload`, :func:`write_download`): nothing touches the file system,
and nothing reads a path named inside an upload (a ROS map comes as one ``.zip``).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

import maps
from planner.errors import PlannerError
from planner.grid import Cell, GridMap
from viewer.errors import InvalidAction, MapRejected

MAX_MAP_CELLS = 1024 * 1024
"""Largest map (width × height) the viewer accepts: 1000×1000 must stay usable."""

MAX_UPLOAD_BYTES = 32 * 2**20
"""Largest uploaded file (bytes)."""

MAX_RANDOM_SIDE = 1024
"""Largest side of a random map (cells)."""

MAX_DENSITY = 0.9
"""Largest obstacle density of a random map."""


class MapTable:
    """The maps the Map dropdown offers: library names, and the command-line MAP if any.

    Parameters
    ----------
    command_line : str or path-like, optional
        The MAP the viewer was started with; a library name adds nothing.

    Examples
    --------
    >>> table = MapTable()
    >>> "paper-exp1" in table.names
    True
    >>> "/etc/passwd" in table.names
    False
    """

    def __init__(self, command_line: str | Path | None = None) -> None:
        self._sources: dict[str, str | Path] = {name: name for name in maps.library_names()}
        if command_line is not None and str(command_line) not in self._sources:
            self._sources[Path(command_line).name or str(command_line)] = command_line

    @property
    def names(self) -> tuple[str, ...]:
        """The names, library first, then the command-line MAP."""
        return tuple(self._sources)

    def source(self, name: object) -> str | Path:
        """What ``name`` opens (a library name or the command-line file).

        Raises
        ------
        MapRejected
            ``name`` is not in the table.
        """
        if not isinstance(name, str) or name not in self._sources:
            raise MapRejected(
                f"No map named {name!r} in the Map list; choose one of the list, or upload a "
                'file with "Upload map".'
            )
        return self._sources[name]


def open_source(source: str | Path) -> maps.LoadedMap:
    """Open a library map or a map file the user named on the command line (or in Python).

    Raises
    ------
    MapRejected
        Unreadable, malformed or larger than :data:`MAX_MAP_CELLS`.
    """
    try:
        loaded = maps.open_map(source, max_cells=MAX_MAP_CELLS)
    except (ValueError, OSError) as error:
        raise MapRejected(f"Cannot open map {Path(str(source)).name!r}: {error}") from None
    return checked(loaded)


DOWNLOAD_FORMATS: dict[str, tuple[str, dict[str, Any]]] = {
    "txt": ("text", {}),
    "map": ("movingai", {}),
    "png": ("image", {"extension": ".png"}),
    "npy": ("npy", {}),
    "json": ("description", {"extension": ".json"}),
    "zip": ("ros", {}),
}
"""What "Download map" offers: suffix → ``maps.dumps`` format and options (ROS: YAML + PGM
in one ``.zip``)."""


def read_upload(filename: str, content: bytes) -> maps.LoadedMap:
    """An uploaded map file, in the format its name's suffix says (``maps.format_for``).

    Raises
    ------
    MapRejected
        Larger than :data:`MAX_UPLOAD_BYTES`, an unknown suffix, not a map, or too large a map.
    """
    safe_name = Path(str(filename)).name[:120] or "upload"
    if len(content) > MAX_UPLOAD_BYTES:
        raise MapRejected(
            f"{safe_name!r} is {len(content)} bytes; uploads are limited to "
            f"{MAX_UPLOAD_BYTES} bytes. Upload a smaller map."
        )
    try:
        # maps' one suffix table; a ROS YAML then needs its image in a .zip (maps.loads).
        fmt = maps.format_for(safe_name, content)
    except maps.MapFormatError:
        suffix = Path(safe_name).suffix.lower()
        raise MapRejected(
            f"Cannot open {safe_name!r}: its suffix {suffix or '(none)'!r} names no map format; "
            f"upload one of {', '.join(maps.SUFFIXES)}."
        ) from None
    try:
        loaded = maps.loads(
            content, format=fmt, name=safe_name, max_cells=MAX_MAP_CELLS, max_bytes=MAX_UPLOAD_BYTES
        )
    except (ValueError, OSError) as error:
        raise MapRejected(f"Cannot open map {safe_name!r}: {error}") from None
    return checked(loaded)


def download(
    loaded: maps.LoadedMap, grid: GridMap, start: Cell, goal: Cell, fmt: str
) -> tuple[str, bytes]:
    """The edited map as a download: S/G are its first pair, older pairs kept where still free."""
    still_free = tuple(
        p
        for p in loaded.pairs
        if grid.is_free(p.start) and grid.is_free(p.goal) and (p.start, p.goal) != (start, goal)
    )
    pairs = (maps.StartGoal("current", start, goal), *still_free)
    return write_download(replace(loaded, grid=grid, pairs=pairs), fmt)


def write_download(loaded: maps.LoadedMap, fmt: str) -> tuple[str, bytes]:
    """``loaded`` as ``(filename, bytes)`` in ``fmt``, a key of :data:`DOWNLOAD_FORMATS`.

    Raises
    ------
    InvalidAction
        An unknown format, or the map cannot be written in it.
    """
    suffix = str(fmt).lstrip(".").lower()
    if suffix not in DOWNLOAD_FORMATS:
        raise InvalidAction(
            f"Cannot download the map as {fmt!r}; choose one of {', '.join(DOWNLOAD_FORMATS)} "
            "(zip: a ROS map, its YAML and PGM)."
        )
    kind, options = DOWNLOAD_FORMATS[suffix]
    stem = "".join(c if c.isalnum() or c in "-_" else "_" for c in loaded.name) or "map"
    try:
        return f"{stem}.{suffix}", maps.dumps(loaded, format=kind, **options)
    except (ValueError, OSError) as error:
        raise InvalidAction(f"Cannot export the map as {fmt!r}: {error}") from None


def random_map(width: object, height: object, density: object, seed: object) -> maps.LoadedMap:
    """A seeded random map with a random free S and G as its pair.

    Raises
    ------
    MapRejected
        A size outside 2..:data:`MAX_RANDOM_SIDE` or beyond :data:`MAX_MAP_CELLS`, a density
        outside [0, :data:`MAX_DENSITY`], or no two free cells to use as S and G.
    """
    values: dict[str, int] = {}
    for name, value in (("width", width), ("height", height), ("seed", seed)):
        whole = isinstance(value, (int, np.integer)) or (
            isinstance(value, float) and value.is_integer()
        )
        if isinstance(value, bool) or not whole:
            raise MapRejected(f"Random map {name} must be a whole number; got {value!r}.")
        assert isinstance(value, (int, float, np.integer))
        values[name] = int(value)
    w, h, s = values["width"], values["height"], values["seed"]
    for name, side in (("width", w), ("height", h)):
        if not 2 <= side <= MAX_RANDOM_SIDE:
            raise MapRejected(
                f"Random map {name}={side} is out of range; pick 2..{MAX_RANDOM_SIDE} cells."
            )
    if w * h > MAX_MAP_CELLS:
        raise MapRejected(
            f"A {w}×{h} map has {w * h} cells; the viewer takes at most {MAX_MAP_CELLS}. "
            "Pick a smaller size."
        )
    if not (0 <= s <= 2**31 - 1):
        raise MapRejected(f"Random map seed={s} is out of range; pick 0..{2**31 - 1}.")
    if isinstance(density, bool) or not isinstance(density, (int, float)):
        raise MapRejected(f"Random map density must be between 0 and 0.9; got {density!r}.")
    rate = float(density)
    if not 0.0 <= rate <= MAX_DENSITY:
        raise MapRejected(f"Random map density must be between 0 and 0.9; got {density!r}.")
    try:
        grid = maps.generate("random", w, h, seed=s, density=rate)
        pair = maps.pick_start_goal(grid, seed=s)
    except (ValueError, PlannerError) as error:
        raise MapRejected(f"Cannot make that random map: {error}") from None
    return maps.LoadedMap(
        grid,
        f"random-{w}x{h}-{rate:g}-seed{s}",
        f"random obstacles, density {rate:g}, seed {s}",
        (maps.StartGoal("random", pair.start, pair.goal),),
    )


def in_memory(grid: GridMap) -> maps.LoadedMap:
    """A grid given in Python, as a map named ``custom``."""
    return maps.LoadedMap(grid, "custom", "a grid given in memory")


def checked(loaded: maps.LoadedMap) -> maps.LoadedMap:
    """``loaded`` if it fits the viewer (at most :data:`MAX_MAP_CELLS`), else MapRejected."""
    grid = loaded.grid
    if grid.width * grid.height > MAX_MAP_CELLS:
        raise MapRejected(
            f"Map {loaded.name!r} is {grid.width}×{grid.height} = {grid.width * grid.height} "
            f"cells; the viewer takes at most {MAX_MAP_CELLS}."
        )
    return loaded
