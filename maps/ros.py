"""ROS map_server maps: a YAML file and the image it names (PGM, PNG, …).

The YAML keys and their meaning follow ``nav2_map_server`` (ROS 2,
``map_io.cpp``), which keeps ROS 1 ``map_server``'s (``image_loader.cpp``)
semantics for the default mode:

- ``image`` (required): path of the image, relative to the YAML's folder
  unless absolute.
- ``resolution`` (required): metres per pixel.
- ``origin`` (required): ``[x, y, yaw]``, the pose of the lower-left pixel.
  ``x, y`` become ``LoadedMap.origin``; the grid has no rotation, so ``yaw``
  is checked to be a number and otherwise ignored (as "many parts of the
  system" do, says the ROS wiki).
- ``negate`` (required): 0/1 or a boolean; swaps black and white.
- ``occupied_thresh``, ``free_thresh`` (required): ``0 ≤ free < occupied ≤ 1``.
- ``mode`` (optional, default ``trinary``): ``trinary``, ``scale`` or ``raw``.

Each pixel becomes an occupancy value as map_server computes it (rows are
flipped: the image's top row is the map's top row):

- ``trinary``: ``shade`` is the mean of all channels (alpha included, as
  map_server does "to preserve existing behaviour"); ``occ = 1 − shade/255``
  (``shade/255`` with negate). ``occ > occupied_thresh`` → 100,
  ``occ < free_thresh`` → 0, otherwise unknown (−1).
- ``scale``: the mean of the colour channels; a pixel that is not fully
  opaque is unknown; between the thresholds the value is
  ``rint((occ − free)/(occupied − free) · 100)``.
- ``raw``: ``round(shade)`` where 0–100, unknown otherwise (ROS 2; ROS 1
  also applied ``negate`` and kept 101–254).

Then the grid: ``value ≥ lethal_threshold`` (default 100, costmap_2d's default)
is an obstacle; unknown is an obstacle unless ``unknown_as_free=True``.

Writing gives what ``map_saver`` writes in trinary mode: an 8-bit PGM (P5)
with free 254, occupied 0, and a YAML with ``negate: 0``,
``occupied_thresh: 0.65``, ``free_thresh: 0.25`` (nav2's defaults).

References
----------
http://wiki.ros.org/map_server (YAML format); ros-planning/navigation
``map_server/src/image_loader.cpp``; ros-navigation/navigation2
``nav2_map_server/src/map_io.cpp`` (``loadMapYaml``, ``loadMapFromFile``, ``tryWriteMapToFile``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from maps.errors import MapFormatError
from maps.image import decode, encode
from maps.limits import DEFAULT_MAX_BYTES, DEFAULT_MAX_CELLS, read_bytes, read_text
from maps.model import LoadedMap
from maps.yamlfile import Document, number, parse_mapping
from planner.grid import GridMap

MODES = ("trinary", "scale", "raw")
UNKNOWN = -1
OCCUPIED = 100
FREE = 0

_REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")


def parse_yaml(text: str, path: Path | None) -> dict[str, object]:
    """Validate a map_server YAML; return its settings (``image`` resolved against ``path``).

    Raises
    ------
    MapFormatError
        Not YAML, a required key missing, a value of the wrong type or range,
        thresholds out of order, an unknown mode.
    """
    doc = parse_mapping(text, path, what="a ROS map_server YAML")
    data = doc.data
    for key in _REQUIRED:
        if key not in data:
            raise MapFormatError(
                path,
                found=f"no {key!r} key",
                expected="the keys " + ", ".join(_REQUIRED),
                hint="See http://wiki.ros.org/map_server#YAML_format",
            )
    image = data["image"]
    if not isinstance(image, str) or not image.strip():
        raise doc.error("image", found=f"image: {image!r}", expected="an image file name")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = (path.parent if path is not None else Path(".")) / image_path
    resolution = number(doc, "resolution", data["resolution"])
    if resolution <= 0:
        raise doc.error(
            "resolution", found=f"resolution: {resolution}", expected="metres per pixel > 0"
        )
    origin = data["origin"]
    if not isinstance(origin, list) or len(origin) != 3:
        raise doc.error("origin", found=f"origin: {origin!r}", expected="[x, y, yaw]")
    ox, oy, _yaw = (number(doc, "origin", value) for value in origin)
    negate = data["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        raise doc.error("negate", found=f"negate: {negate!r}", expected="0, 1, true or false")
    occupied = number(doc, "occupied_thresh", data["occupied_thresh"])
    free = number(doc, "free_thresh", data["free_thresh"])
    if not 0.0 <= free < occupied <= 1.0:
        raise doc.error(
            "free_thresh",
            found=f"free_thresh {free} and occupied_thresh {occupied}",
            expected="0 ≤ free_thresh < occupied_thresh ≤ 1",
        )
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        raise doc.error("mode", found=f"mode: {mode!r}", expected="trinary, scale or raw")
    return {
        "doc": doc,
        "image": image_path,
        "resolution": resolution,
        "origin": (ox, oy),
        "negate": bool(negate),
        "occupied_thresh": occupied,
        "free_thresh": free,
        "mode": mode,
    }


def occupancy_values(
    colour: np.ndarray,
    alpha: np.ndarray | None,
    *,
    mode: str,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
) -> np.ndarray:
    """map_server's ``int8`` occupancy values (−1, 0..100), in image row order."""
    if mode == "trinary" and alpha is not None:
        shade = np.concatenate([colour, alpha[:, :, np.newaxis]], axis=2).mean(axis=2)
    else:
        shade = colour.mean(axis=2)
    if mode == "raw":
        raw = np.round(shade)
        return np.where((raw >= FREE) & (raw <= OCCUPIED), raw, UNKNOWN).astype(np.int16)
    occ = shade / 255.0 if negate else 1.0 - shade / 255.0
    values = np.full(shade.shape, UNKNOWN, dtype=np.int16)
    if mode == "scale":
        ratio = (occ - free_thresh) / (occupied_thresh - free_thresh)
        values[:] = np.rint(ratio * 100.0).astype(np.int16)
        if alpha is not None:
            values[alpha < 255.0] = UNKNOWN
            opaque = alpha >= 255.0
        else:
            opaque = np.ones(shade.shape, dtype=bool)
        values[(occ > occupied_thresh) & opaque] = OCCUPIED
        values[(occ < free_thresh) & opaque] = FREE
        return values
    values[occ > occupied_thresh] = OCCUPIED
    values[occ < free_thresh] = FREE
    return values


def read(
    path: Path,
    *,
    unknown_as_free: bool = False,
    lethal_threshold: int = OCCUPIED,
    resolution: float | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    max_cells: int = DEFAULT_MAX_CELLS,
) -> LoadedMap:
    """Read a ROS map: the YAML at ``path`` and the image it names.

    Parameters
    ----------
    path : Path
        The YAML file.
    unknown_as_free : bool, optional
        Treat unknown cells (−1) as free instead of obstacles.
    lethal_threshold : int, optional
        Occupancy value (1–100) from which a cell is an obstacle.
    resolution : float, optional
        Ignored unless given, then it must equal the YAML's (it exists so the
        library can pass one for every format).
    max_bytes, max_cells : int, optional
        Size bounds for the YAML and the image.

    Returns
    -------
    LoadedMap
        ``origin`` is the YAML's ``(x, y)``.

    Raises
    ------
    MapFormatError
        A bad YAML (see :func:`parse_yaml`), a missing or undecodable image.
    """
    settings = parse_yaml(read_text(path, max_bytes), path)
    doc: Document = settings["doc"]  # type: ignore[assignment]
    if not 1 <= lethal_threshold <= OCCUPIED:
        raise MapFormatError(
            path,
            found=f"lethal_threshold={lethal_threshold}",
            expected="1 ≤ lethal_threshold ≤ 100",
        )
    image_path: Path = settings["image"]  # type: ignore[assignment]
    if not image_path.is_file():
        raise doc.error(
            "image",
            found=f"image {str(image_path)!r}, which does not exist",
            expected="an existing image file",
            hint="Paths are relative to the YAML file's folder",
        )
    colour, alpha = decode(read_bytes(image_path, max_bytes), image_path, max_cells=max_cells)
    values = occupancy_values(
        colour,
        alpha,
        mode=str(settings["mode"]),
        negate=bool(settings["negate"]),
        occupied_thresh=float(settings["occupied_thresh"]),  # type: ignore[arg-type]
        free_thresh=float(settings["free_thresh"]),  # type: ignore[arg-type]
    )
    occupancy = values >= lethal_threshold
    if not unknown_as_free:
        occupancy |= values == UNKNOWN
    map_resolution = float(settings["resolution"])  # type: ignore[arg-type]
    if resolution is not None and not math.isclose(resolution, map_resolution):
        raise doc.error(
            "resolution",
            found=f"resolution {map_resolution}",
            expected=f"the resolution {resolution} asked for",
        )
    grid = GridMap(occupancy[::-1], map_resolution)
    origin: tuple[float, float] = settings["origin"]  # type: ignore[assignment]
    description = f"ROS map_server map ({settings['mode']} mode, image {image_path.name})"
    return LoadedMap(grid, path.stem, description, (), origin, source=str(path))


def format_yaml(image_name: str, resolution: float, origin: tuple[float, float]) -> str:
    """The YAML ``map_saver`` would write for a trinary image named ``image_name``."""
    return (
        f"image: {image_name}\n"
        "mode: trinary\n"
        f"resolution: {resolution!r}\n"
        f"origin: [{float(origin[0])!r}, {float(origin[1])!r}, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.25\n"
    )


def write(loaded: LoadedMap, path: Path, *, image_format: str = "pgm") -> None:
    """Write ``path`` (YAML) and its image beside it (same stem, ``.pgm`` or ``.png``).

    Obstacles become 0, free cells 254 (what ``map_saver`` writes); inflated
    cells are written as free, since map_server has no such class.

    Raises
    ------
    ValueError
        ``image_format`` is not ``pgm`` or ``png``, or ``path`` is not a ``.yaml`` file.
    """
    if image_format not in ("pgm", "png"):
        raise ValueError(f"image_format must be 'pgm' or 'png'; got {image_format!r}.")
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise ValueError(f"a ROS map is written to a .yaml file; got {path.name!r}.")
    grid = loaded.grid
    image_path = path.with_suffix(f".{image_format}")
    pixels = np.where(grid.occupancy[::-1], 0, 254).astype(np.uint8)
    image_path.write_bytes(encode(pixels, f".{image_format}"))
    path.write_text(format_yaml(image_path.name, grid.resolution, loaded.origin), encoding="utf-8")
