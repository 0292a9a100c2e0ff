"""A package's own import graph, read from its source with ``ast``, and its cycles.

Shared by the structure tests of ``planner`` and ``viewer``. Every import
statement counts, wherever it stands: at the top, inside a function, or under
``if TYPE_CHECKING:`` (a cycle hidden there is still a cycle in the design).
"""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path


def module_name(path: Path, root: Path) -> str:
    """The dotted name of ``path`` in the package whose folder is ``root``."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, root: Path, modules: set[str]) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
            # ``from planner import fast`` imports planner.fast; ``from planner.grid import
            # GridMap`` depends on planner.grid.
            submodules = {f"{node.module}.{alias.name}" for alias in node.names} & modules
            names |= submodules or {node.module}
    return (names & modules) - {module_name(path, root)}


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module of the package at ``root`` → the package's modules it imports."""
    paths = sorted(root.rglob("*.py"))
    modules = {module_name(path, root) for path in paths}
    return {module_name(path, root): _imports(path, root, modules) for path in paths}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle (its first module repeated at the end), or None."""
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as error:
        found: list[str] = error.args[1]
        return found
    return None
