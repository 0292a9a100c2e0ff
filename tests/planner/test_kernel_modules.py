"""The shape of the planner's modules: no import cycle; the kernel package small and cached.

Read with ``ast`` (imports inside functions and under ``TYPE_CHECKING`` count):

- no import cycle among ``planner``'s modules, the kernel package's included;
- every module of ``planner/kernel/`` under ``KERNEL_MAX_LINES`` lines;
- every ``@njit`` of ``planner/kernel/`` with ``cache=True`` and ``nogil=True``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from import_graph import find_cycle, import_graph

PLANNER = Path(__file__).resolve().parents[2] / "planner"
KERNEL = PLANNER / "kernel"
KERNEL_MAX_LINES = 400


def test_the_cycle_finder_finds_a_cycle_hidden_in_a_function(tmp_path: Path) -> None:
    # The oracle of the next test, checked on a package with a known cycle.
    package = tmp_path / "planner"
    (package / "kernel").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "kernel" / "__init__.py").write_text("from planner.kernel.loop import best_first\n")
    (package / "kernel" / "loop.py").write_text("from planner.kernel.heap import push\n")
    (package / "kernel" / "heap.py").write_text(
        "def push():\n    from planner.kernel import loop\n"
    )
    graph = import_graph(package)
    assert graph["planner.kernel.heap"] == {"planner.kernel.loop"}
    found = find_cycle(graph)
    assert found is not None and set(found) == {"planner.kernel.loop", "planner.kernel.heap"}
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_planner_modules_import_no_cycle() -> None:
    graph = import_graph(PLANNER)
    assert "planner.kernel.loop" in graph and "planner.fast" in graph
    found = find_cycle(graph)
    assert found is None, f"import cycle: {' → '.join(found or [])}"


@pytest.mark.parametrize("path", sorted(KERNEL.glob("*.py")), ids=lambda path: path.name)
def test_kernel_modules_are_small(path: Path) -> None:
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines < KERNEL_MAX_LINES, f"{path.name} has {lines} lines; split it by concern"


def _njit_calls(tree: ast.AST) -> list[ast.Call]:
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "njit"
    ]


@pytest.mark.parametrize("path", sorted(KERNEL.glob("*.py")), ids=lambda path: path.name)
def test_every_kernel_is_cached_and_releases_the_gil(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    bare = [
        node.lineno
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef)
        for decorator in node.decorator_list
        if isinstance(decorator, ast.Name) and decorator.id == "njit"
    ]
    assert not bare, f"{path.name}: a bare @njit on lines {bare}"
    for call in _njit_calls(tree):
        keywords = {k.arg: k.value for k in call.keywords}
        for name in ("cache", "nogil"):
            value = keywords.get(name)
            assert isinstance(value, ast.Constant) and value.value is True, (
                f"{path.name}:{call.lineno}: @njit needs {name}=True"
            )
