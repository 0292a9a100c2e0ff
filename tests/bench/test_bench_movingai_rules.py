"""The Moving AI suite's tolerance and sampling rules (issue 5; the folder's README)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from iastar.bench import movingai


def test_tolerance_follows_each_files_print_precision() -> None:
    # Newer files: fixed 8 decimals -> the strict 1e-3.
    assert movingai.tolerances(["3.82842712", "0.00000000"]) == [1e-3, 1e-3]
    # Older hog2 files: 6 significant digits, trailing zeros dropped.
    old = movingai.tolerances(["4.24264", "2076", "1234.57", "999.999"])
    assert old[0] == 1e-3  # 5 decimals printed: far finer than 1e-3
    assert old[1] == pytest.approx(0.005, rel=1e-5)  # 2075.99617... printed as 2076
    assert old[2] == pytest.approx(0.005, rel=1e-5)
    assert old[3] == 1e-3  # 6 significant digits under 1000: last digit 1e-3, half is 5e-4
    # AR0011SR: fixed 2 decimals.
    assert movingai.tolerances(["244.95", "1.00", "13.24"]) == pytest.approx([0.005] * 3, rel=1e-5)


def test_tolerance_accepts_the_readmes_worst_cases() -> None:
    # "maze512-32-0 prints 2076 for a true length of 2075.99617..."
    (tol,) = movingai.tolerances(["2076", "4.5"])[:1]
    assert abs(2076 - 2075.99617) <= tol
    # and is not so loose that a one-cell error (≥ 0.41 m) would pass.
    assert tol < 0.4


def test_printed_lengths_read_the_ninth_field(movingai_dir: Path) -> None:
    tokens = movingai.printed_lengths(movingai_dir / "AR0011SR.map.scen")  # space separated
    assert len(tokens) == 1280
    assert all("." in t and len(t.split(".")[1]) == 2 for t in tokens)
    newer = movingai.printed_lengths(movingai_dir / "arena2.map.scen")  # tab separated
    assert len(newer) == 910 and all(len(t.split(".")[1]) == 8 for t in newer)


@given(st.integers(1, 500), st.integers(1, 600))
def test_spread_is_sorted_distinct_and_covers_both_ends(count: int, limit: int) -> None:
    chosen = movingai.spread(count, limit)
    assert chosen == sorted(set(chosen))
    assert all(0 <= i < count for i in chosen)
    assert len(chosen) == min(count, limit)
    if limit >= 2 and count >= 2:
        assert chosen[0] == 0 and chosen[-1] == count - 1


def test_discover_pairs_maps_with_their_scenarios(tmp_path: Path) -> None:
    (tmp_path / "a.map").write_text("x")
    (tmp_path / "a.map.scen").write_text("version 1\n")
    (tmp_path / "b.map").write_text("x")  # no scenario file: not a benchmark map
    assert movingai.discover(tmp_path) == [(tmp_path / "a.map", tmp_path / "a.map.scen")]
    assert movingai.discover(tmp_path / "missing") == []
