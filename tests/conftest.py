"""Shared test configuration: the ``--run-slow`` flag and the Moving AI folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

REPO = Path(__file__).resolve().parent.parent
MOVINGAI_DIR = Path(
    os.environ.get("IASTAR_MOVINGAI_DIR", REPO.parent / "shared" / "benchmarks" / "movingai")
)

settings.register_profile(
    "ci", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--run-slow", action="store_true", default=False, help="also run tests marked slow"
    )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--run-slow"):
        return
    skip_slow = pytest.mark.skip(reason="slow: run with --run-slow (make slow)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip_slow)


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    """The shared Moving AI folder (read-only); skips if this checkout has none beside it."""
    if not (MOVINGAI_DIR / "arena2.map").exists():
        pytest.skip(f"Moving AI maps not found at {MOVINGAI_DIR} (set IASTAR_MOVINGAI_DIR)")
    return MOVINGAI_DIR
