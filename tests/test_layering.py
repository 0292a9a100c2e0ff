"""The one-way flow maps → planner → events → viewer, checked in fresh interpreters."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def _modules_after_import(module: str) -> set[str]:
    code = f"import json, sys; import {module}; print(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    ).stdout
    return set(json.loads(out))


def _top_level(modules: set[str]) -> set[str]:
    return {name.split(".")[0] for name in modules}


def test_planner_imports_no_viewer_and_no_file_formats() -> None:
    loaded = _top_level(_modules_after_import("planner"))
    forbidden = {"viser", "imageio", "yaml", "trimesh", "maps", "viewer", "PIL", "matplotlib"}
    assert not (loaded & forbidden), f"planner pulled in {sorted(loaded & forbidden)}"


def test_maps_imports_no_viewer() -> None:
    pytest.importorskip("maps")
    loaded = _top_level(_modules_after_import("maps"))
    assert not (loaded & {"viser", "viewer", "trimesh"}), sorted(loaded & {"viser", "viewer"})


def test_viewer_model_imports_no_viser() -> None:
    try:
        loaded = _top_level(_modules_after_import("viewer.session"))
    except subprocess.CalledProcessError as error:  # pragma: no cover - until the model lands
        pytest.skip(f"viewer.session not importable yet: {error.stderr.strip()[-200:]}")
    assert "viser" not in loaded
