"""maps: where grids come from and go to.

Read and write every format, files (``load``, ``open_map``, ``save``) or
bytes (``loads``, ``dumps``; a ROS map as a ``.zip``), Moving AI
scenarios (``load_scenarios``), the built-in library (``library_names``),
seeded generators (``generate``, ``pick_start_goal``) and robot-radius
inflation (``inflate``). Which format a file name says: ``format_for`` (the one
suffix table, ``SUFFIXES``). Coordinates follow docs/ALGORITHM.md §1: cell ``(x, y)``,
origin at the lower left; formats whose rows run top to bottom are flipped.
"""

from maps.errors import MapFormatError
from maps.formats import FORMATS, SUFFIXES, format_for
from maps.generators import KINDS, connected, generate, pick_start_goal
from maps.inflate import inflate
from maps.library import library_names
from maps.limits import DEFAULT_MAX_BYTES, DEFAULT_MAX_CELLS
from maps.loader import dumps, load, loads, open_map, save
from maps.model import LoadedMap, Scenario, StartGoal
from maps.movingai import load_scenarios

__all__ = [
    "DEFAULT_MAX_BYTES",
    "DEFAULT_MAX_CELLS",
    "FORMATS",
    "KINDS",
    "SUFFIXES",
    "LoadedMap",
    "MapFormatError",
    "Scenario",
    "StartGoal",
    "connected",
    "dumps",
    "format_for",
    "generate",
    "inflate",
    "library_names",
    "load",
    "load_scenarios",
    "loads",
    "open_map",
    "pick_start_goal",
    "save",
]
