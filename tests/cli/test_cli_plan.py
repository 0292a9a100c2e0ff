"""``iastar plan``: JSON shape, every algorithm, and one-line errors with exit status 2."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

TEXT_MAP = """\
..........
..........
...####...
......#...
......#...
..S...#.G.
..........
"""


def _iastar(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "iastar.cli", *args], capture_output=True, text=True, timeout=120
    )


@pytest.fixture(scope="module")
def text_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("maps") / "wall.txt"
    path.write_text(TEXT_MAP)
    return path


@pytest.mark.parametrize("algo", ["dijkstra", "astar", "ia-star", "theta-star", "aco"])
def test_plan_json_every_algorithm(text_map: Path, algo: str) -> None:
    extra = ["-o", "iterations=20"] if algo == "aco" else []
    done = _iastar(
        "plan", str(text_map), "--start", "0,0", "--goal", "9,6", "--algo", algo, "--json", *extra
    )
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["success"] is True
    assert out["raw_path"][0] == [0, 0] and out["raw_path"][-1] == [9, 6]
    # path in metres: first and last points are the cell centres of S and G (res 1 m)
    assert out["path"][0] == [0.5, 0.5] and out["path"][-1] == [9.5, 6.5]
    assert set(out["metrics"]) == {
        "time_s",
        "expanded",
        "generated",
        "length_m",
        "turns",
        "turn_angle_deg",
    }
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(out["path"]))
    assert out["metrics"]["length_m"] == pytest.approx(length)
    assert out["metrics"]["length_m"] >= math.dist((0.5, 0.5), (9.5, 6.5))
    if algo == "ia-star":
        assert 0 < out["obstacle_rate"] < 1
        assert out["weight"] == pytest.approx(1 - math.log(out["obstacle_rate"]))


def test_plan_uses_the_maps_own_start_and_goal(text_map: Path) -> None:
    done = _iastar("plan", str(text_map), "--algo", "astar", "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    # S is in the second row from the bottom (row 1), column 2; G in column 8
    assert out["raw_path"][0] == [2, 1] and out["raw_path"][-1] == [8, 1]


def test_plan_table_output(text_map: Path) -> None:
    done = _iastar("plan", str(text_map), "--start", "0,0", "--goal", "9,6")
    assert done.returncode == 0, done.stderr
    assert "turning angle" in done.stdout and "obstacle rate P" in done.stdout


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--start", "0,0", "--goal", "99,6"], "goal"),
        (["--start", "3,4", "--goal", "9,6"], "start"),  # (3, 4) is inside the wall
        (["--start", "0,0", "--goal", "9,6", "--D", "0.5"], "D"),
        (["--start", "0,0", "--goal", "9,6", "--k", "0"], "k"),
        (["--start", "0,0", "--goal", "9,6", "--algo", "bogus"], "bogus"),
        (["--start", "0,0", "--goal", "9,6", "-o", "nonsense=1"], "nonsense"),
        (["--start", "zero,0", "--goal", "9,6"], "start"),
    ],
)
def test_plan_bad_input_is_one_line_and_exit_2(
    text_map: Path, args: list[str], needle: str
) -> None:
    done = _iastar("plan", str(text_map), *args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "Traceback" not in done.stderr
    assert needle in lines[0]


def test_plan_missing_map_file_is_one_line(tmp_path: Path) -> None:
    done = _iastar("plan", str(tmp_path / "nope.txt"), "--start", "0,0", "--goal", "1,1")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
    assert "nope.txt" in done.stderr


def test_plan_unreachable_goal_is_an_outcome_not_an_error(tmp_path: Path) -> None:
    path = tmp_path / "walled.txt"
    path.write_text("..#..\n..#..\n..#..\n")
    done = _iastar(
        "plan", str(path), "--start", "0,0", "--goal", "4,0", "--algo", "astar", "--json"
    )
    assert done.returncode == 1
    out = json.loads(done.stdout)
    assert out["success"] is False and out["raw_path"] == [] and out["path"] == []
    assert out["metrics"]["expanded"] == 6  # the whole left region, nothing else


def test_every_subcommand_has_help() -> None:
    done = _iastar("--help")
    assert done.returncode == 0
    for command in ("plan",):
        sub = _iastar(command, "--help")
        assert sub.returncode == 0 and "usage: iastar " + command in sub.stdout
