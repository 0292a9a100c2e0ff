"""``load``, ``open_map`` and ``save``: one entry point over every format.

The format is chosen from the file's extension (``format=`` overrides it):

======================  ==============  =========================================
extension               ``format``      module
======================  ==============  =========================================
``.txt``                ``text``        :mod:`maps.text`
``.map``                ``movingai``    :mod:`maps.movingai`
``.yaml`` / ``.yml``    ``ros`` or      :mod:`maps.ros` (has an ``image`` key) or
                        ``description`` :mod:`maps.description`
``.json``               ``description`` :mod:`maps.description`
``.png`` ``.pgm`` …     ``image``       :mod:`maps.image`
``.npy``                ``npy``         :mod:`maps.npy`
======================  ==============  =========================================

A string that is a built-in name (``maps.library_names()``) opens the library
map of that name (to open a file of the same name, write ``./name``). Names
resolve only through the library's index, never to a path outside it.
"""

from __future__ import annotations

import importlib
import os
import re
from pathlib import Path
from typing import Any

from maps import library
from maps.errors import MapFormatError
from maps.limits import DEFAULT_MAX_BYTES, read_text
from maps.model import LoadedMap
from planner.grid import GridMap

FORMATS = ("text", "movingai", "ros", "description", "image", "npy")
"""Every format name ``format=`` accepts."""

_BY_SUFFIX = {
    ".txt": "text",
    ".map": "movingai",
    ".json": "description",
    ".npy": "npy",
    ".png": "image",
    ".pgm": "image",
    ".ppm": "image",
    ".pbm": "image",
    ".bmp": "image",
    ".gif": "image",
    ".jpg": "image",
    ".jpeg": "image",
    ".tif": "image",
    ".tiff": "image",
    ".webp": "image",
}
_YAML_SUFFIXES = (".yaml", ".yml")

_MODULES = {
    "text": "maps.text",
    "movingai": "maps.movingai",
    "ros": "maps.ros",
    "description": "maps.description",
    "image": "maps.image",
    "npy": "maps.npy",
}


def load(
    path_or_name: str | os.PathLike[str], *, format: str | None = None, **options: Any
) -> GridMap:
    """Read a map file (or a built-in map) and return its grid.

    Parameters
    ----------
    path_or_name : str or path-like
        A file path, or the name of a built-in map (``"paper-exp1"``).
    format : str, optional
        One of :data:`FORMATS`; by default chosen from the extension.
    **options
        Passed to the format's reader (e.g. ``resolution=`` for text grids,
        ``threshold=`` for images, ``unknown_as_free=`` for ROS maps,
        ``max_bytes=``/``max_cells=`` for every format).

    Returns
    -------
    GridMap

    Raises
    ------
    MapFormatError
        The file is missing, malformed, too large, or its format unknown.
    TypeError
        An option the format's reader does not take.

    Examples
    --------
    >>> load("paper-exp1").shape
    (30, 30)
    """
    return open_map(path_or_name, format=format, **options).grid


def open_map(
    path_or_name: str | os.PathLike[str], *, format: str | None = None, **options: Any
) -> LoadedMap:
    """Read a map file (or a built-in map) with its name, description and start/goal pairs.

    Takes the same arguments as :func:`load`.

    Returns
    -------
    LoadedMap

    Raises
    ------
    MapFormatError
        The file is missing, malformed, too large, or its format unknown.

    Examples
    --------
    >>> loaded = open_map("paper-exp1")
    >>> loaded.name, loaded.default_pair.start
    ('paper-exp1', (1, 1))
    """
    # A built-in name always means the library map (write ./maze to open a file called maze).
    if isinstance(path_or_name, str) and path_or_name in library.library_names():
        return _open_library(path_or_name, format=format, **options)
    path = Path(os.fspath(path_or_name)).expanduser()
    if not path.exists() and isinstance(path_or_name, str) and library.is_name(path_or_name):
        raise MapFormatError(
            path,
            found="no such file and no built-in map of that name",
            expected="a map file or one of: " + ", ".join(library.library_names()),
        )
    kind = _format_for_read(path, format, options.get("max_bytes"))
    module = importlib.import_module(_MODULES[kind])
    loaded: LoadedMap = module.read(path, **options)
    return loaded


def _open_library(name: str, *, format: str | None, **options: Any) -> LoadedMap:
    item = library.entry(name)
    kind = _format_for_read(item.path, format, options.get("max_bytes"))
    if kind in ("text", "image", "npy"):  # formats that carry no resolution of their own
        options.setdefault("resolution", item.resolution)
    module = importlib.import_module(_MODULES[kind])
    loaded: LoadedMap = module.read(item.path, **options)
    pairs = item.pairs or loaded.pairs
    for pair in pairs:
        for role, cell in (("start", pair.start), ("goal", pair.goal)):
            if not loaded.grid.is_free(cell):
                raise MapFormatError(
                    item.path, found=f"{role} {cell} of {pair.name!r} blocked", expected="free"
                )
    return LoadedMap(
        loaded.grid,
        name,
        item.description or loaded.description,
        pairs,
        loaded.origin,
        source=f"library:{name}",
    )


def _format_for_read(path: Path, format: str | None, max_bytes: int | None = None) -> str:
    if format is not None:
        return _check_format(format, path)
    suffix = path.suffix.lower()
    if suffix in _YAML_SUFFIXES:
        return _sniff_yaml(path, max_bytes or DEFAULT_MAX_BYTES)
    if suffix == ".scen":
        raise MapFormatError(
            path,
            found="a Moving AI scenario file",
            expected="a map file",
            hint="Use maps.load_scenarios() for .scen files",
        )
    if suffix not in _BY_SUFFIX:
        raise MapFormatError(
            path,
            found=f"the extension {suffix or '(none)'!r}",
            expected="one of " + ", ".join(sorted({*_BY_SUFFIX, *_YAML_SUFFIXES})),
            hint="Pass format= to read it anyway",
        )
    return _BY_SUFFIX[suffix]


def _sniff_yaml(path: Path, max_bytes: int) -> str:
    # A ROS map_server YAML names its image; a geometric description never does. The
    # chosen reader parses (and size-checks) the file again: YAML files are small.
    text = read_text(path, max_bytes)
    return "ros" if re.search(r"(?m)^image\s*:", text) else "description"


def _check_format(format: str, path: Path | None) -> str:
    if format not in FORMATS:
        raise MapFormatError(
            path, found=f"format={format!r}", expected="format= one of " + ", ".join(FORMATS)
        )
    return format


def _format_for_write(path: Path, format: str | None) -> str:
    if format is not None:
        return _check_format(format, path)
    suffix = path.suffix.lower()
    if suffix in _YAML_SUFFIXES:
        return "ros"  # what most users writing a .yaml want; format="description" otherwise
    if suffix not in _BY_SUFFIX:
        raise MapFormatError(
            path,
            found=f"the extension {suffix or '(none)'!r}",
            expected="one of " + ", ".join(sorted({*_BY_SUFFIX, *_YAML_SUFFIXES})),
            hint="Pass format= to choose the format",
        )
    return _BY_SUFFIX[suffix]


def save(
    grid_or_loaded: GridMap | LoadedMap,
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    include_inflation: bool = False,
    **options: Any,
) -> None:
    """Write a map; ``load(path)`` then gives back the same cells (and resolution, where kept).

    Parameters
    ----------
    grid_or_loaded : GridMap or LoadedMap
        A :class:`LoadedMap` also writes its pairs, description and origin
        where the format has room for them.
    path : str or path-like
        The file to write. For ``ros`` the image goes beside it (same stem, ``.pgm``).
    format : str, optional
        One of :data:`FORMATS`; by default from the extension (``.yaml`` → ``ros``).
    include_inflation : bool, optional
        Write inflated cells as obstacles (a map for a robot of that size). By
        default only ``.npy`` keeps inflation; other formats drop it and keep
        the real obstacles, so re-inflating after a load gives the same grid.
    **options
        Passed to the format's writer.

    Raises
    ------
    MapFormatError
        Unknown extension or format.
    ValueError
        The map cannot be written in that format (e.g. a pair on an obstacle).
    OSError
        The file cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> save(load("paper-exp1"), folder / "exp1.map")
    >>> load(folder / "exp1.map") == load("paper-exp1")
    True
    >>> import shutil; shutil.rmtree(folder)
    """
    target = Path(os.fspath(path)).expanduser()
    loaded = grid_or_loaded
    if isinstance(loaded, GridMap):
        loaded = LoadedMap(loaded, target.stem)
    if not isinstance(loaded, LoadedMap):
        raise TypeError(f"save() takes a GridMap or LoadedMap; got {type(grid_or_loaded)!r}")
    if include_inflation and loaded.grid.inflated is not None:
        baked = GridMap(loaded.grid.blocked, loaded.grid.resolution)
        loaded = LoadedMap(
            baked, loaded.name, loaded.description, loaded.pairs, loaded.origin, loaded.source
        )
    kind = _format_for_write(target, format)
    module = importlib.import_module(_MODULES[kind])
    module.write(loaded, target, **options)
