"""Which map format a file is: the one table from a name's suffix to a format.

======================  ==============  =========================================
suffix                  format          module
======================  ==============  =========================================
``.txt``                ``text``        :mod:`maps.text`
``.map``                ``movingai``    :mod:`maps.movingai`
``.yaml`` / ``.yml``    ``ros`` or      :mod:`maps.ros` (it names an ``image``) or
                        ``description`` :mod:`maps.description`
``.json``               ``description`` :mod:`maps.description`
``.png`` ``.pgm`` …     ``image``       :mod:`maps.image`
``.npy``                ``npy``         :mod:`maps.npy`
``.zip``                ``ros``         :mod:`maps.roszip` (the YAML and its image)
======================  ==============  =========================================

A YAML is told apart by its content (:func:`names_image`): a ROS map_server
YAML names its image, a geometric description never does. Whether a ROS map
may come as a bare YAML (from disk, yes; as bytes, only as a ``.zip``) is the
reader's rule (:mod:`maps.loader`), not this table's.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from types import MappingProxyType

from maps.errors import MapFormatError

FORMATS = ("text", "movingai", "ros", "description", "image", "npy")
"""Every format name ``format=`` accepts."""

IMAGE_SUFFIXES = (
    ".png",
    ".pgm",
    ".ppm",
    ".pbm",
    ".bmp",
    ".gif",
    ".jpg",
    ".jpeg",
    ".tif",
    ".tiff",
    ".webp",
)
"""The suffixes read and written as ``image``."""

YAML_SUFFIXES = (".yaml", ".yml")
"""The suffixes of a YAML file: ``ros`` or ``description`` by its content."""

BY_SUFFIX = MappingProxyType(
    {
        ".txt": "text",
        ".map": "movingai",
        ".json": "description",
        ".npy": "npy",
        **dict.fromkeys(IMAGE_SUFFIXES, "image"),
        ".zip": "ros",
    }
)
"""Suffix (lower case, with its dot) → format, for every suffix but the YAML ones."""

SUFFIXES = tuple(sorted({*BY_SUFFIX, *YAML_SUFFIXES}))
"""Every suffix :func:`format_for` knows, sorted (for messages and file pickers)."""

_IMAGE_KEY = re.compile(r"(?m)^image\s*:")


def names_image(content: bytes | str) -> bool:
    """Whether a YAML's content names an image: a ROS map_server YAML does, a description not.

    Examples
    --------
    >>> names_image(b"image: map.pgm\\nresolution: 0.05\\n"), names_image("width: 10\\n")
    (True, False)
    """
    text = content.decode("utf-8", "replace") if isinstance(content, bytes) else content
    return _IMAGE_KEY.search(text) is not None


def format_for(name: str | os.PathLike[str], content: bytes | str | None = None) -> str:
    """The format of a map file named ``name``, by its suffix (case does not matter).

    A ``.yaml`` / ``.yml`` is ``ros`` when its ``content`` names an image and
    ``description`` otherwise; without content (a file about to be written) it is
    ``ros``, what most users writing a ``.yaml`` want.

    Raises
    ------
    MapFormatError
        The suffix names no map format (a ``.scen`` is a scenario file: the error says
        to use ``maps.load_scenarios``).

    Examples
    --------
    >>> format_for("maze.MAP"), format_for("m.yaml", b"width: 4\\n"), format_for("ros.zip")
    ('movingai', 'description', 'ros')
    """
    path = Path(name)
    suffix = path.suffix.lower()
    if suffix in YAML_SUFFIXES:
        return "ros" if content is None or names_image(content) else "description"
    if suffix in BY_SUFFIX:
        return BY_SUFFIX[suffix]
    if suffix == ".scen":
        raise MapFormatError(
            path,
            found="a Moving AI scenario file",
            expected="a map file",
            hint="Use maps.load_scenarios() for .scen files",
        )
    raise MapFormatError(
        path,
        found=f"the extension {suffix or '(none)'!r}",
        expected="one of " + ", ".join(SUFFIXES),
        hint="Pass format= to choose the format",
    )


def suffixes_of(format: str) -> tuple[str, ...]:
    """The suffixes :func:`format_for` gives ``format`` for (``description``: ``.json`` and
    the YAML ones), in the table's order."""
    if format == "description":
        return (".json", *YAML_SUFFIXES)
    return tuple(suffix for suffix, kind in BY_SUFFIX.items() if kind == format)
