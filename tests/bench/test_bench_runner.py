"""The runner: worker-count independence, Ctrl-C keeps finished work, median timing, the CLI."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from interrupting import CLI_WITH_CTRL_C, wait_for_first_chunk

from iastar.bench import BenchConfig, run_bench, runner, work
from iastar.bench.records import MapSource, Query, RunRecord, Variant

REPO = Path(__file__).resolve().parents[2]
SMALL_MAPS = ("arena2", "ht_chantry", "Boston_0_256")


@pytest.fixture(scope="module")
def small_dir(tmp_path_factory: pytest.TempPathFactory, movingai_dir: Path) -> Path:
    """Three of the smaller Moving AI maps, linked into a folder of their own."""
    folder = tmp_path_factory.mktemp("small_movingai")
    for name in SMALL_MAPS:
        for suffix in (".map", ".map.scen"):
            (folder / f"{name}{suffix}").symlink_to(movingai_dir / f"{name}{suffix}")
    return folder


def _measures(records: list[RunRecord]) -> list[tuple[object, ...]]:
    # Everything but the clock: times differ run to run, measures must not.
    return [
        (r.key, r.status, r.expanded, r.generated, r.length_m, r.turns, r.turn_angle_deg, r.weight)
        for r in records
    ]


def test_results_do_not_depend_on_the_worker_count(small_dir: Path) -> None:
    config = BenchConfig(workers=1, limit=12, movingai_dir=small_dir)
    one = run_bench("movingai", config)
    two = run_bench("movingai", replace(config, workers=2))
    (a,), (b,) = one.sections, two.sections
    assert b.execution.workers == 2
    assert len(a.execution.records) == 3 * 12 * len(SMALL_MAPS)
    assert _measures(a.execution.records) == _measures(b.execution.records)
    assert [t.rows for t in a.output.tables if "time" not in " ".join(t.columns)] == [
        t.rows for t in b.output.tables if "time" not in " ".join(t.columns)
    ]


def test_chunks_hold_one_map_each_and_cover_every_query() -> None:
    def query(map_ref: str, index: int) -> Query:
        return Query("s", MapSource("library", map_ref), map_ref, 0, index, "", (0, 0), (1, 1), ())

    queries = [query("a", 0), query("b", 0), query("a", 1), query("a", 2), query("b", 1)]
    chunks = runner.chunk_queries(queries, 2)
    assert [[q.source.ref for q in c] for c in chunks] == [["a", "a"], ["a"], ["b", "b"]]
    assert sorted((q.source.ref, q.query_index) for c in chunks for q in c) == sorted(
        (q.source.ref, q.query_index) for q in queries
    )


def test_time_is_the_median_of_the_repeats(monkeypatch: pytest.MonkeyPatch) -> None:
    import maps
    import planner

    loaded = maps.open_map("paper-exp1")
    pair = loaded.default_pair
    assert pair is not None
    fake_times = iter([9.0, 5.0, 1.0, 3.0])  # the first (warm-up) run is dropped
    real_plan = planner.plan

    def timed_plan(*args: object, **kwargs: object) -> object:
        result = real_plan(*args, **kwargs)  # type: ignore[arg-type]
        metrics = replace(result.metrics, time_s=next(fake_times))
        return replace(result, metrics=metrics)

    monkeypatch.setattr(planner, "plan", timed_plan)
    query = Query(
        "s", MapSource("library", "paper-exp1"), "paper-exp1", 0, 0, "", pair.start, pair.goal,
        (Variant("A*", "astar"),), repeats=3,
    )  # fmt: skip
    (record,) = work.run_query(query)
    assert record.times_s == (5.0, 1.0, 3.0)
    assert record.time_s == 3.0
    assert record.deterministic


def test_a_refused_query_is_recorded_not_fatal() -> None:
    query = Query(
        "s", MapSource("library", "paper-exp1"), "paper-exp1", 0, 0, "", (0, 0), (999, 999),
        (Variant("A*", "astar"),),
    )  # fmt: skip
    (record,) = work.run_query(query)
    assert record.status == "error" and not record.success
    assert "GoalOutOfBounds" in record.extra["error"]


def test_ctrl_c_in_process_keeps_what_finished(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, small_dir: Path
) -> None:
    real = work.run_query
    calls = {"n": 0}

    def interrupted_after_five(
        query: Query, engine: str = "auto", grid: object = None
    ) -> list[RunRecord]:
        calls["n"] += 1
        if calls["n"] > 5:
            raise KeyboardInterrupt
        return real(query, engine, grid)

    monkeypatch.setattr(work, "run_query", interrupted_after_five)
    config = BenchConfig(workers=1, limit=4, movingai_dir=small_dir)
    outcome = run_bench("movingai", config, out=tmp_path)
    assert outcome.interrupted
    (section,) = outcome.sections
    assert section.execution.queries_done == 5
    assert len(section.execution.records) == 5 * 3
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["interrupted"] is True and len(data["runs"]) == 15
    assert "Interrupted (Ctrl-C)" in (tmp_path / "report.md").read_text()


def test_ctrl_c_with_workers_writes_the_report(tmp_path: Path, movingai_dir: Path) -> None:
    out = tmp_path / "report"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    process = subprocess.Popen(
        [*CLI_WITH_CTRL_C, "bench", "movingai", "--dir", str(movingai_dir), "--limit", "10",
         "--workers", "2", "--repeats", "5", "--out", str(out), "--no-charts"],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    # Twelve chunks, one a map. Stderr is a pipe, so progress comes as a line per finished
    # chunk: Ctrl-C goes the moment the first chunk is done, with ten or more still to run.
    heard = wait_for_first_chunk(process)
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=300)  # running tasks finish first
    stderr = "".join(heard) + rest
    assert process.returncode == 130, stderr
    data = json.loads((out / "results.json").read_text())
    assert data["interrupted"] is True
    suite = data["suites"][0]
    assert 0 < suite["queries_done"] < suite["queries_total"]
    assert len(data["runs"]) == 3 * suite["queries_done"]
    assert "interrupted" in stderr


def test_cli_help_lists_every_suite() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "iastar.cli", "bench", "--help"],
        cwd=REPO, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 0
    suites = ("paper-table1", "paper-table2", "paper-table3", "paper-table4-6", "ablation")
    flags = ("--workers", "--limit", "--repeats", "--dir", "--seed", "--out")
    for name in (*suites, "movingai", "paper", *flags):
        assert name in result.stdout


def test_cli_refuses_unknown_suites_and_bad_numbers() -> None:
    for args in (["bench", "table7"], ["bench", "movingai", "--workers", "0"]):
        result = subprocess.run(
            [sys.executable, "-m", "iastar.cli", *args],
            cwd=REPO, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert result.returncode == 2
        assert "table7" in result.stderr or "≥ 1" in result.stderr


def test_cli_missing_movingai_folder_is_one_line_exit_2(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "iastar.cli", "bench", "movingai", "--dir", str(tmp_path)],
        cwd=REPO, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2
    assert str(tmp_path) in result.stderr and "--dir" in result.stderr
    assert "Traceback" not in result.stderr


def test_charts_are_skipped_with_a_note_without_matplotlib(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from iastar.bench import charts

    monkeypatch.setattr(charts, "available", lambda: False)
    outcome = run_bench("paper-table4-6", BenchConfig(workers=1, repeats=1), out=tmp_path)
    assert not list(tmp_path.glob("*.png"))
    assert "matplotlib is not installed" in (tmp_path / "report.md").read_text()
    assert outcome.sections[0].chart_note
