"""Where the Moving AI maps live: the bundled folder, its override, and the download cache.

The repository carries twelve Moving AI maps with their scenario files in
``benchmarks/movingai/`` (its README names the sources and the citation). Every
default that needs Moving AI data reads :func:`default_movingai_dir`: the tests,
``iastar bench movingai`` and ``benchmarks/bench_planner.py``. The environment
variable ``IASTAR_MOVINGAI_DIR`` (and the commands' ``--dir``) point elsewhere.

``iastar maps fetch movingai SET`` downloads whole sets into
:func:`default_fetch_dir` unless told another folder.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "IASTAR_MOVINGAI_DIR"
"""Environment variable naming a folder of ``.map`` + ``.map.scen`` files to use by default."""

REPO = Path(__file__).resolve().parent.parent
"""The checkout this package runs from (an editable install, as ``make install`` makes)."""

BUNDLED_MOVINGAI_DIR = REPO / "benchmarks" / "movingai"
"""The twelve maps and their scenarios committed with the repository."""

BUNDLED_MAPS = (
    "arena2",
    "ht_chantry",
    "AR0011SR",
    "Aftershock",
    "maze512-1-0",
    "maze512-32-0",
    "random512-10-0",
    "random512-40-0",
    "8room_000",
    "64room_000",
    "Berlin_0_512",
    "Boston_0_256",
)
"""The names (file stems) of the twelve bundled maps: two from each of six families."""

CACHE_ENV_VAR = "XDG_CACHE_HOME"
"""The XDG base-directory variable for per-user caches (``~/.cache`` when unset)."""


def default_movingai_dir() -> Path:
    """``$IASTAR_MOVINGAI_DIR`` if set, else the bundled ``benchmarks/movingai``.

    The bundled folder is given as ``benchmarks/movingai`` when the working
    directory is the repository (so reports written from there say that).
    """
    override = os.environ.get(ENV_VAR, "").strip()
    if override:
        return Path(override)
    if Path.cwd().resolve() == REPO:
        return BUNDLED_MOVINGAI_DIR.relative_to(REPO)
    return BUNDLED_MOVINGAI_DIR


def default_fetch_dir(set_name: str) -> Path:
    """The per-user cache folder for a downloaded Moving AI set.

    ``$XDG_CACHE_HOME/iastar/movingai/SET``, with ``~/.cache`` when the
    variable is unset (the XDG base-directory rule).
    """
    base = os.environ.get(CACHE_ENV_VAR, "").strip()
    root = Path(base) if base else Path.home() / ".cache"
    return root / "iastar" / "movingai" / set_name
