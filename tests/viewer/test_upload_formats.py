"""The viewer's uploads take their format from maps' one suffix table (maps.format_for)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import maps
from maps.formats import BY_SUFFIX
from viewer import mapio
from viewer.errors import MapRejected

GRID = maps.generate("random", 9, 7, seed=3, density=0.3)


@pytest.mark.parametrize("suffix", sorted({*BY_SUFFIX} - {".zip"}))
def test_the_loader_and_an_upload_read_every_suffix_the_table_has(
    tmp_path: Path, suffix: str
) -> None:
    fmt = maps.format_for(f"m{suffix}")
    options = {"extension": suffix} if fmt in ("image", "description") else {}
    data = maps.dumps(GRID, format=fmt, **options)
    (tmp_path / f"m{suffix}").write_bytes(data)
    assert np.array_equal(maps.load(tmp_path / f"m{suffix}").occupancy, GRID.occupancy)
    uploaded = mapio.read_upload(f"m{suffix.upper()}", data)
    assert np.array_equal(uploaded.grid.occupancy, GRID.occupancy)


def test_an_upload_is_refused_by_the_same_table() -> None:
    with pytest.raises(MapRejected, match=r"'\.exe' names no map format") as caught:
        mapio.read_upload("m.exe", b"x")
    assert all(suffix in str(caught.value) for suffix in maps.SUFFIXES)
    assert not hasattr(mapio, "UPLOAD_FORMATS")


def test_a_ros_upload_is_one_zip_and_a_bare_ros_yaml_is_refused() -> None:
    data = maps.dumps(GRID, format="ros")
    assert np.array_equal(mapio.read_upload("m.zip", data).grid.occupancy, GRID.occupancy)
    bare = b"image: m.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\n"
    with pytest.raises(MapRejected, match=r"one \.zip"):
        mapio.read_upload("m.yaml", bare)
