"""maps: where grids come from and go to.

Read and write every format (``load``, ``open_map``, ``save``), Moving AI
scenarios (``load_scenarios``), the built-in library (``library_names``),
seeded generators (``generate``, ``pick_start_goal``) and robot-radius
inflation (``inflate``). Coordinates follow ALGORITHM.md §1: cell ``(x, y)``,
origin at the lower left; formats whose rows run top to bottom are flipped.
"""

from maps.errors import MapFormatError
from maps.library import library_names
from maps.loader import FORMATS, load, open_map, save
from maps.model import LoadedMap, Scenario, StartGoal

__all__ = [
    "FORMATS",
    "LoadedMap",
    "MapFormatError",
    "Scenario",
    "StartGoal",
    "library_names",
    "load",
    "open_map",
    "save",
]
