"""``load``, ``open_map``, ``save``, ``loads`` and ``dumps``: one entry point over every format.

The format is chosen from the file's extension by :func:`maps.formats.format_for`
(the one suffix table; ``format=`` overrides it).

``loads(data, format=...)`` and ``dumps(map, format=...)`` do the same on
bytes (uploads, downloads), through the same reader and writer of each
format, with the same errors and limits; a ROS map as bytes is always a zip
(:mod:`maps.roszip`), and nothing reads a path named inside the data.

A string that is a built-in name (``maps.library_names()``) opens the library
map of that name (to open a file of the same name, write ``./name``). Names
resolve only through the library's index, never to a path outside it.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from maps import library, ros, roszip
from maps.errors import MapFormatError
from maps.formats import FORMATS, YAML_SUFFIXES, format_for, names_image, suffixes_of
from maps.limits import DEFAULT_MAX_BYTES, check_byte_count, read_bytes, read_text
from maps.model import LoadedMap
from planner.grid import GridMap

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
    return _read_file(kind, path, options)


def _read_file(kind: str, path: Path, options: dict[str, Any]) -> LoadedMap:
    options = dict(options)
    max_bytes = options.pop("max_bytes", DEFAULT_MAX_BYTES)
    if kind == "ros" and path.suffix.lower() != ".zip":
        # A YAML on disk names its image beside it (or anywhere the local user chose).
        _check_options(kind, options, path)
        return ros.read(path, max_bytes=max_bytes, **options)
    return _from_bytes(kind, read_bytes(path, max_bytes), path, max_bytes, options)


def _reader(kind: str) -> Callable[..., LoadedMap]:
    """The format's one reader: ``from_bytes(data, path, **options)`` (ROS: the zip's parts)."""
    if kind == "ros":
        return ros.from_parts
    reader: Callable[..., LoadedMap] = importlib.import_module(_MODULES[kind]).from_bytes
    return reader


def _check_options(kind: str, options: dict[str, Any], where: Path | None) -> None:
    """Refuse an option the format's reader does not take, naming the ones it does."""
    takes = [
        name
        for name, param in inspect.signature(_reader(kind)).parameters.items()
        if param.kind is inspect.Parameter.KEYWORD_ONLY
    ]
    unknown = sorted(set(options) - set(takes))
    if unknown:
        raise MapFormatError(
            where,
            found=", ".join(f"the option {name}=" for name in unknown),
            expected=f"an option of the {kind} format: {', '.join([*takes, 'max_bytes'])}",
        )


def _from_bytes(
    kind: str, data: bytes, where: Path, max_bytes: int, options: dict[str, Any]
) -> LoadedMap:
    """The one reading path of every format, for files and for bytes alike."""
    check_byte_count(where, len(data), max_bytes)
    _check_options(kind, options, where)
    if kind == "ros":
        if not roszip.is_zip(data):
            raise MapFormatError(
                where,
                found="a bare ROS YAML" if names_image(data) else "no zip",
                expected="a .zip holding the ROS map_server YAML and its image",
                hint="Upload the YAML and its image together as one .zip",
            )
        return roszip.from_zip(data, where, max_bytes=max_bytes, **options)
    return _reader(kind)(data, where, **options)


def loads(data: bytes, *, format: str, name: str = "upload", **options: Any) -> LoadedMap:
    """Read a map from bytes (an upload): :func:`open_map` without a file.

    Parameters
    ----------
    data : bytes
        The file's content. A ROS map is a ``.zip`` holding the YAML and its
        image; its ``image:`` must name a member of the zip.
    format : str
        One of :data:`FORMATS` (the bytes carry no extension to choose by).
    name : str, optional
        The sender's file name: named in errors (never a path of this
        machine) and the map's name (its stem).
    **options
        As for :func:`load` (``max_bytes=``, ``max_cells=``, ``resolution=``, …).

    Returns
    -------
    LoadedMap
        ``source`` is ``name``.

    Raises
    ------
    MapFormatError
        The data is malformed or too large, the format unknown, an option one
        the format does not take, or a ROS YAML without its image in a zip.

    Examples
    --------
    >>> loads(b"S.#\n..G\n", format="text", name="tiny.txt").default_pair.goal
    (2, 0)
    """
    where = Path(os.path.basename(str(name)) or "upload")
    kind = _check_format(format, where)
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise MapFormatError(
            where, found=f"a {type(data).__name__}", expected="bytes (the file's content)"
        )
    options = dict(options)
    max_bytes = options.pop("max_bytes", DEFAULT_MAX_BYTES)
    return _from_bytes(kind, bytes(data), where, max_bytes, options)


def _open_library(name: str, *, format: str | None, **options: Any) -> LoadedMap:
    item = library.entry(name)
    kind = _format_for_read(item.path, format, options.get("max_bytes"))
    reading = {key: value for key, value in options.items() if key != "max_bytes"}
    _check_options(kind, reading, Path(name))  # name the map, not its file
    if kind in ("text", "image", "npy"):  # formats that carry no resolution of their own
        options.setdefault("resolution", item.resolution)
    loaded = _read_file(kind, item.path, options)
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
    # A YAML is told by its content; the chosen reader parses (and size-checks) it again:
    # YAML files are small.
    yaml = path.suffix.lower() in YAML_SUFFIXES
    return format_for(path, read_text(path, max_bytes or DEFAULT_MAX_BYTES) if yaml else None)


def _check_format(format: str, path: Path | None) -> str:
    if format not in FORMATS:
        raise MapFormatError(
            path, found=f"format={format!r}", expected="format= one of " + ", ".join(FORMATS)
        )
    return format


def _format_for_write(path: Path, format: str | None) -> str:
    if format is not None:
        return _check_format(format, path)
    return format_for(path)  # a .yaml is written as ROS; format="description" otherwise


def _prepared(
    grid_or_loaded: GridMap | LoadedMap, name: str, include_inflation: bool, caller: str
) -> LoadedMap:
    loaded = grid_or_loaded
    if isinstance(loaded, GridMap):
        loaded = LoadedMap(loaded, name)
    if not isinstance(loaded, LoadedMap):
        raise TypeError(f"{caller}() takes a GridMap or LoadedMap; got {type(grid_or_loaded)!r}")
    if include_inflation and loaded.grid.inflated is not None:
        baked = GridMap(loaded.grid.blocked, loaded.grid.resolution)
        loaded = LoadedMap(
            baked, loaded.name, loaded.description, loaded.pairs, loaded.origin, loaded.source
        )
    return loaded


_DEFAULT_EXTENSION = {"image": ".png", "description": ".yaml"}
"""What ``dumps`` writes when no ``extension=`` is given (a file's own suffix otherwise)."""


_WRITER_OPTIONS = {"ros": ("image_format",)}
"""Options a format's writer takes (``image`` and ``description`` also take ``extension``)."""


def _check_write_options(kind: str, options: dict[str, Any]) -> None:
    takes = _WRITER_OPTIONS.get(kind, ())
    unknown = sorted(set(options) - set(takes))
    if unknown:
        raise MapFormatError(
            None,
            found=", ".join(f"the option {name}=" for name in unknown),
            expected=f"an option of the {kind} writer: {', '.join(takes) or 'none'}",
        )


def _to_bytes(kind: str, loaded: LoadedMap, extension: str, options: dict[str, Any]) -> bytes:
    """The one writing path of every format but the two-file ROS pair."""
    _check_write_options(kind, options)
    if kind == "ros":
        return roszip.to_zip(loaded, _safe_stem(loaded.name), **options)
    module = importlib.import_module(_MODULES[kind])
    if kind in _DEFAULT_EXTENSION:
        known = sorted(suffixes_of(kind))
        if extension.lower() not in known:
            raise MapFormatError(
                None, found=f"extension={extension!r}", expected="one of " + ", ".join(known)
            )
        options = {"extension": extension, **options}
    data: bytes = module.to_bytes(loaded, **options)
    return data


def _safe_stem(name: str) -> str:
    """A member name for a zip made from a map's name (which may come from anyone)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "map"


def dumps(
    grid_or_loaded: GridMap | LoadedMap,
    *,
    format: str,
    include_inflation: bool = False,
    **options: Any,
) -> bytes:
    """A map as the bytes of a file (a download): :func:`save` without a file.

    Parameters
    ----------
    grid_or_loaded : GridMap or LoadedMap
        A :class:`LoadedMap` keeps its pairs, description and origin where the
        format has room for them (text: the default pair as S and G).
    format : str
        One of :data:`FORMATS`. ``ros`` gives a ``.zip`` of the YAML and its
        image (``image_format="pgm"`` or ``"png"``).
    include_inflation : bool, optional
        As for :func:`save`.
    **options
        The format's writer options; ``image`` and ``description`` take
        ``extension=`` (``".png"``, ``".pgm"``, …; ``".yaml"`` or ``".json"``).

    Raises
    ------
    MapFormatError
        Unknown format or extension.
    ValueError
        The map cannot be written in that format.

    Examples
    --------
    >>> loads(dumps(load("paper-exp1"), format="npy"), format="npy") == load("paper-exp1")
    True
    """
    kind = _check_format(format, None)
    options = dict(options)
    if kind in _DEFAULT_EXTENSION:
        extension = options.pop("extension", _DEFAULT_EXTENSION[kind])
    else:
        extension = ""  # an extension= here is refused as an option the format lacks
    loaded = _prepared(grid_or_loaded, "map", include_inflation, "dumps")
    return _to_bytes(kind, loaded, extension, options)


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
        The file to write. For ``ros`` the image goes beside the ``.yaml`` (same
        stem, ``.pgm``); a ``.zip`` holds both.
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
    loaded = _prepared(grid_or_loaded, target.stem, include_inflation, "save")
    kind = _format_for_write(target, format)
    suffix = target.suffix.lower()
    if kind == "ros" and suffix != ".zip":
        if suffix not in YAML_SUFFIXES:
            raise ValueError(
                f"a ROS map is written to a .yaml file (or one .zip); got {target.name!r}."
            )
        _check_write_options(kind, options)
        for name, content in ros.to_parts(loaded, target.name, **options).items():
            (target.parent / name).write_bytes(content)  # the YAML and its image beside it
        return
    target.write_bytes(_to_bytes(kind, loaded, suffix or ".png", options))
