"""Size bounds (refused before reading whole) and the ``iastar maps`` command."""

from __future__ import annotations

import builtins
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

import maps
from iastar import cli
from maps.errors import MapFormatError


def test_large_file_is_refused_before_it_is_opened(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "huge.txt"
    with open(path, "wb") as stream:
        stream.truncate(200 * 2**20)  # sparse: 200 MiB on paper, nothing on disk
    opened: list[object] = []
    real_open = builtins.open

    def spy(file: object, *args: object, **kwargs: object) -> object:
        opened.append(file)
        return real_open(file, *args, **kwargs)  # type: ignore[call-overload]

    monkeypatch.setattr(builtins, "open", spy)
    with pytest.raises(MapFormatError, match="at most 67108864 bytes") as caught:
        maps.load(path)
    assert caught.value.found == f"{200 * 2**20} bytes"
    assert path not in opened and str(path) not in opened


def test_the_byte_bound_is_configurable(tmp_path: Path) -> None:
    path = tmp_path / "a.txt"
    path.write_text("..\n..\n")
    with pytest.raises(MapFormatError, match="at most 5 bytes"):
        maps.load(path, max_bytes=5)
    assert maps.load(path, max_bytes=6).shape == (2, 2)


@pytest.mark.parametrize(
    ("name", "data"),
    [
        ("big.map", b"type octile\nheight 100000\nwidth 100000\nmap\n...\n"),
        ("big.txt", b"." * 5000 + b"\n"),
    ],
)
def test_cell_bound_is_checked_from_the_header(name: str, data: bytes, tmp_path: Path) -> None:
    (tmp_path / name).write_bytes(data)
    with pytest.raises(MapFormatError, match="max_cells"):
        maps.load(tmp_path / name, max_cells=4000)


def test_image_and_npy_cell_bounds(tmp_path: Path) -> None:
    iio.imwrite(tmp_path / "a.png", np.zeros((100, 100), np.uint8))
    with pytest.raises(MapFormatError, match="100 × 100 map"):
        maps.load(tmp_path / "a.png", max_cells=9999)
    np.save(tmp_path / "a.npy", np.zeros((100, 100), np.uint8))
    with pytest.raises(MapFormatError, match="100 × 100 map"):
        maps.load(tmp_path / "a.npy", max_cells=9999)


def test_unknown_extension_and_format(tmp_path: Path) -> None:
    (tmp_path / "a.xyz").write_text("...")
    with pytest.raises(MapFormatError, match=r"'\.xyz'"):
        maps.load(tmp_path / "a.xyz")
    assert maps.load(tmp_path / "a.xyz", format="text").shape == (1, 3)
    with pytest.raises(MapFormatError, match="format='bogus'"):
        maps.load(tmp_path / "a.xyz", format="bogus")


# -- the command line -------------------------------------------------------------------------
def test_list_names_every_built_in_map(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["maps", "list"]) == 0
    out = capsys.readouterr().out
    for name in maps.library_names():
        assert name in out
    assert "(2, 2)→(18, 20)" in out


def test_show_prints_the_grid_top_row_first(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["maps", "show", "u-trap"]) == 0
    out = capsys.readouterr().out.splitlines()
    grid_lines = out[-30:]
    loaded = maps.open_map("u-trap")
    assert grid_lines[0] == "".join("#" if loaded.grid.occupancy[29, x] else "." for x in range(30))
    assert grid_lines[29 - 14][14] == "S" and grid_lines[29 - 14][27] == "G"


def test_generate_writes_a_map_with_a_reachable_pair(tmp_path: Path) -> None:
    target = tmp_path / "m.txt"
    argv = ["maps", "generate", "maze", "21", "15", "--seed", "4", "-o", str(target)]
    assert cli.main(argv) == 0
    loaded = maps.open_map(target)
    assert loaded.grid == maps.generate("maze", 21, 15, seed=4)
    pair = loaded.default_pair
    assert pair is not None and maps.connected(loaded.grid, pair.start, pair.goal)


def test_convert_library_map_to_ros_and_back(tmp_path: Path) -> None:
    assert cli.main(["maps", "convert", "paper-exp2", str(tmp_path / "e2.yaml")]) == 0
    assert (tmp_path / "e2.pgm").exists()
    assert maps.load(tmp_path / "e2.yaml") == maps.load("paper-exp2")


@pytest.mark.parametrize(
    "argv",
    [
        ["maps", "show", "no/such/file.txt"],
        ["maps", "generate", "blobs", "5", "5", "-o", "x.txt"],
        ["maps", "generate", "maze", "0", "5", "-o", "x.txt"],
        ["maps", "convert", "paper-exp1", "out.weird"],
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    argv: list[str],
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("iastar maps: error: ") and err.count("\n") == 1


def test_convert_with_inflation_writes_inflated_cells_as_obstacles(tmp_path: Path) -> None:
    target = tmp_path / "robot.map"
    assert cli.main(["maps", "convert", "paper-exp1", str(target), "--inflate", "1"]) == 0
    expected = maps.inflate(maps.load("paper-exp1"), 1.0)
    assert maps.load(target).occupancy.tolist() == expected.blocked.tolist()
