"""The Moving AI folder: bundled by default, overridable, and never silently missing in CI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from iastar import data
from iastar.bench import movingai

REPO = Path(__file__).resolve().parent.parent
A_TEST_THAT_NEEDS_THE_FOLDER = (
    "tests/bench/test_bench_movingai_rules.py::test_printed_lengths_read_the_ninth_field"
)


def test_default_is_the_bundled_folder_with_all_twelve_maps(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    monkeypatch.chdir(REPO)
    assert data.default_movingai_dir() == Path("benchmarks/movingai")
    monkeypatch.chdir("/")
    folder = data.default_movingai_dir()
    assert folder == REPO / "benchmarks" / "movingai"
    assert len(movingai.discover(folder)) == 12
    assert sorted(p.name.removesuffix(".map") for p in folder.glob("*.map")) == sorted(
        data.BUNDLED_MAPS
    )


def test_the_environment_variable_overrides_it(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    assert data.default_movingai_dir() == tmp_path


def test_bench_and_its_config_read_the_same_default(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from iastar.bench import BenchConfig
    from iastar.cli import build_parser

    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    assert BenchConfig().movingai_dir == tmp_path
    assert build_parser().parse_args(["bench", "movingai"]).dir == tmp_path


def _run_needing_the_folder(ci: bool) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env[data.ENV_VAR] = "/nonexistent/movingai"
    if ci:
        env["CI"] = "true"
    pytest_argv = ["-m", "pytest", "-q", "-p", "no:cacheprovider", A_TEST_THAT_NEEDS_THE_FOLDER]
    return subprocess.run(
        [sys.executable, *pytest_argv],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_missing_folder_skips_locally_and_fails_under_ci() -> None:
    local = _run_needing_the_folder(ci=False)
    assert local.returncode == 0 and "1 skipped" in local.stdout, local.stdout
    ci = _run_needing_the_folder(ci=True)
    assert ci.returncode == 1 and "1 error" in ci.stdout, ci.stdout  # the fixture failed
    assert "Moving AI maps not found at /nonexistent/movingai" in ci.stdout
