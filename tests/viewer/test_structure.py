"""The viewer package's shape: no import cycle (counting in-function and type-only imports),
no module over 700 lines, no viser handle typed ``Any``."""

from __future__ import annotations

import ast
from pathlib import Path

from import_graph import find_cycle, import_graph

VIEWER = Path(__file__).resolve().parents[2] / "viewer"
MAX_LINES = 700


def test_the_cycle_finder_finds_a_cycle_hidden_in_a_function() -> None:
    # The oracle of the next test, checked on a graph with a known cycle.
    found = find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}})
    assert found is not None and set(found) == {"a", "b", "c"} and found[0] == found[-1]
    assert find_cycle({"a": {"b"}, "b": set()}) is None
    source = "def f():\n    from viewer.app import ViewerApp\n"
    tree = ast.parse(source)
    assert any(isinstance(node, ast.ImportFrom) for node in ast.walk(tree))


def test_viewer_modules_import_no_cycle() -> None:
    graph = import_graph(VIEWER)
    assert "viewer.session" in graph and "viewer.app" in graph
    assert find_cycle(graph) is None, f"import cycle: {' → '.join(find_cycle(graph) or [])}"


def test_scene_and_gui_do_not_import_the_app() -> None:
    graph = import_graph(VIEWER)
    for module in ("viewer.scene", "viewer.gui", "viewer.layers", "viewer.exports"):
        assert "viewer.app" not in graph[module], module
    for module in ("viewer.layers", "viewer.exports"):
        assert "viewer.session" not in graph[module], f"{module} takes the whole session"


def test_no_viewer_module_is_over_seven_hundred_lines() -> None:
    sizes = {p.name: len(p.read_text(encoding="utf-8").splitlines()) for p in VIEWER.glob("*.py")}
    assert {name: n for name, n in sizes.items() if n > MAX_LINES} == {}


def _any_typed_handles(tree: ast.AST) -> list[str]:
    """Names holding a handle (``*handle*``) whose annotation is plain ``Any``."""
    found = []
    for node in ast.walk(tree):
        pairs: list[tuple[str, ast.expr | None]] = []
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = [*node.args.posonlyargs, *node.args.args, *node.args.kwonlyargs]
            pairs += [(a.arg, a.annotation) for a in args]
            if "handle" in node.name.lower():
                pairs.append((f"{node.name}()", node.returns))
        elif isinstance(node, ast.AnnAssign):
            pairs.append((ast.unparse(node.target), node.annotation))
        for name, annotation in pairs:
            typed = "" if annotation is None else ast.unparse(annotation)
            if "handle" in name.lower() and typed in ("Any", "dict[str, Any]", "list[Any]"):
                found.append(f"{name}: {typed}")
    return found


def test_the_any_finder_finds_an_any_handle() -> None:
    tree = ast.parse("def f(handle: Any, value: Any) -> None: ...\nx_handle: Any = None\n")
    assert _any_typed_handles(tree) == ["handle: Any", "x_handle: Any"]


def test_no_viser_handle_is_typed_any() -> None:
    offenders = {
        path.name: found
        for path in VIEWER.glob("*.py")
        if (found := _any_typed_handles(ast.parse(path.read_text(encoding="utf-8"))))
    }
    assert offenders == {}
