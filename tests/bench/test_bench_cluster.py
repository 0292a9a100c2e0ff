"""The benchmark on Dask: a scheduler and two workers on 127.0.0.1, each in its own process.

Everything runs on this machine's loopback: ``dask scheduler --host 127.0.0.1 --port 0``
and ``dask worker`` processes started from a folder of their own. The checks: the
cluster's records equal a run in this process in every path measure; a worker killed
mid-run has its tasks rerun and the report says so; Ctrl-C cancels the futures and
writes what finished.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import pytest

pytest.importorskip("distributed", reason="pip install 'iastar[cluster]'")

from interrupting import CLI_WITH_CTRL_C, wait_for_first_chunk

from iastar.bench import BenchConfig, run_bench
from iastar.bench.backends import make_backend
from iastar.bench.movingai import build
from iastar.bench.records import RunRecord
from iastar.bench.runner import execute
from iastar.bench.work import WorkerSetup

REPO = Path(__file__).resolve().parents[2]
DASK = Path(sys.executable).with_name("dask")
SMALL_MAPS = ("arena2", "ht_chantry", "Boston_0_256")


@dataclass
class Cluster:
    """A scheduler and its workers, as processes of their own."""

    address: str
    scheduler: subprocess.Popen[bytes]
    workers: list[subprocess.Popen[bytes]] = field(default_factory=list)

    def stop(self) -> None:
        for process in [*self.workers, self.scheduler]:
            if process.poll() is None:
                process.terminate()
        for process in [*self.workers, self.scheduler]:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=20)


def _start_cluster(folder: Path, workers: int = 2) -> Cluster:
    folder.mkdir(parents=True, exist_ok=True)
    scheduler_file = folder / "scheduler.json"
    log = open(folder / "scheduler.log", "wb")  # noqa: SIM115  (closed with the process)
    scheduler = subprocess.Popen(
        [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
         "--scheduler-file", str(scheduler_file)],
        cwd=folder, stdout=log, stderr=subprocess.STDOUT,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while not scheduler_file.exists():
        if time.monotonic() > deadline or scheduler.poll() is not None:
            scheduler.kill()
            raise RuntimeError((folder / "scheduler.log").read_text())
        time.sleep(0.2)
    time.sleep(0.2)  # the file is written in one go, but give it a moment
    address = json.loads(scheduler_file.read_text())["address"]
    assert address.startswith("tcp://127.0.0.1:")
    cluster = Cluster(address, scheduler)
    for index in range(workers):
        # Each worker runs from a folder of its own: it reads no map file, only bytes.
        home = folder / f"worker{index}"
        home.mkdir(exist_ok=True)
        wlog = open(home / "worker.log", "wb")  # noqa: SIM115
        cluster.workers.append(
            subprocess.Popen(
                [
                    str(DASK),
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                    "--name",
                    f"w{index}",
                    "--local-directory",
                    str(home),
                ],
                cwd=home,
                stdout=wlog,
                stderr=subprocess.STDOUT,
                env={**os.environ, "PYTHONPATH": str(REPO)},
            )
        )  # fmt: skip
    from distributed import Client

    with Client(address, timeout=60) as client:
        client.wait_for_workers(workers, timeout=120)
    return cluster


@pytest.fixture(scope="module")
def small_dir(tmp_path_factory: pytest.TempPathFactory, movingai_dir: Path) -> Path:
    """Three of the smaller Moving AI maps, copied into a folder of their own."""
    folder = tmp_path_factory.mktemp("cluster_movingai")
    for name in SMALL_MAPS:
        for suffix in (".map", ".map.scen"):
            (folder / f"{name}{suffix}").write_bytes(
                (movingai_dir / f"{name}{suffix}").read_bytes()
            )
    return folder


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    running = _start_cluster(tmp_path_factory.mktemp("dask"))
    try:
        yield running
    finally:
        running.stop()


def _measures(records: list[RunRecord]) -> list[tuple[object, ...]]:
    # Every path measure; only the clock may differ between runs.
    return [
        (r.key, r.variant, r.status, r.success, r.expanded, r.generated, r.length_m, r.turns,
         r.turn_angle_deg, r.obstacle_rate, r.weight, r.engine, r.path)
        for r in records
    ]  # fmt: skip


def test_a_remote_cluster_gives_the_records_of_a_local_run(
    cluster: Cluster, small_dir: Path, tmp_path: Path
) -> None:
    config = BenchConfig(workers=1, limit=8, movingai_dir=small_dir, charts=False)
    local = run_bench("movingai", config)
    remote = run_bench(
        "movingai", replace(config, cluster=cluster.address, workers=5), out=tmp_path
    )
    (a,), (b,) = local.sections, remote.sections
    assert len(a.execution.records) == 3 * 8 * len(SMALL_MAPS)
    assert _measures(a.execution.records) == _measures(b.execution.records)
    assert b.execution.workers == 2  # the scheduler's two single-threaded workers, not 5
    assert any("--workers is ignored" in note for note in remote.notes)
    assert cluster.address in remote.backend
    assert b.execution.retried_queries == 0 and not b.execution.failed
    suite = json.loads((tmp_path / "results.json").read_text())["suites"][0]
    assert suite["backend"] == remote.backend and suite["retried_queries"] == 0


def test_a_local_dask_cluster_gives_the_records_of_a_local_run(small_dir: Path) -> None:
    config = BenchConfig(workers=1, limit=4, movingai_dir=small_dir, charts=False)
    local = run_bench("movingai", config)
    dask_local = run_bench("movingai", replace(config, cluster="local"))
    assert "local Dask cluster" in dask_local.backend
    assert _measures(local.sections[0].execution.records) == _measures(
        dask_local.sections[0].execution.records
    )


def test_a_worker_lost_mid_run_has_its_tasks_rerun(
    small_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from iastar.bench import cluster as cluster_module

    monkeypatch.setattr(cluster_module, "SETTLE_BATCH", 4)  # settle (and release) mid-run too
    own = _start_cluster(tmp_path / "dask")
    try:
        plan = build(BenchConfig(limit=12, movingai_dir=small_dir, repeats=2))
        expected = execute(plan.queries, workers=1).records
        killed: list[int] = []

        def kill_one_worker(_: int) -> None:
            # After the first task comes back both workers hold tasks: kill one (no nanny,
            # so nothing restarts it) while it plans.
            if not killed:
                own.workers[0].send_signal(signal.SIGKILL)
                killed.append(own.workers[0].pid)

        with make_backend(1, own.address) as backend:
            backend.start(WorkerSetup())
            execution = execute(
                plan.queries, chunk_size=2, backend=backend, on_progress=kill_one_worker
            )
        assert killed and own.workers[0].wait(timeout=20) == -signal.SIGKILL
        assert execution.retried_queries > 0
        assert not execution.failed and not execution.interrupted
        assert execution.queries_done == len(plan.queries)
        assert _measures(execution.records) == _measures(expected)
    finally:
        own.stop()


def test_ctrl_c_cancels_the_futures_and_writes_what_finished(
    cluster: Cluster, small_dir: Path, tmp_path: Path
) -> None:
    out = tmp_path / "report"
    process = subprocess.Popen(
        [*CLI_WITH_CTRL_C, "bench", "movingai", "--dir", str(small_dir),
         "--cluster", cluster.address, "--repeats", "5", "--out", str(out), "--no-charts",
         "--no-progress"],
        cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    # The whole run is minutes of both workers; stop it once a task has finished.
    from distributed import Client

    def finished_tasks(dask_scheduler: object) -> int:  # runs on the scheduler (by value)
        tasks = dask_scheduler.tasks  # type: ignore[attr-defined]
        return sum(
            1 for k, t in tasks.items() if str(k).startswith("iastar-bench") and t.state == "memory"
        )

    with Client(cluster.address, timeout=30) as watcher:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and not watcher.run_on_scheduler(finished_tasks):
            time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=300)  # running tasks finish first; slow when busy
    assert process.returncode == 130, stderr
    data = json.loads((out / "results.json").read_text())
    suite = data["suites"][0]
    assert data["interrupted"] is True
    assert 0 < suite["queries_done"] < suite["queries_total"]
    assert len(data["runs"]) == 3 * suite["queries_done"]
    # Nothing of the run is left on the cluster: its futures were cancelled.
    with Client(cluster.address, timeout=30) as client:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            left = client.run_on_scheduler(
                lambda dask_scheduler: [
                    str(k) for k in dask_scheduler.tasks if str(k).startswith("iastar-bench")
                ]
            )
            if not left:
                break
            time.sleep(0.5)
        assert left == []


def test_every_cluster_worker_imports_the_plugins_first(cluster: Cluster, tmp_path: Path) -> None:
    marks = tmp_path / "marks"
    marks.mkdir()
    plugin = tmp_path / "cluster_marking_plugin.py"
    plugin.write_text(
        f"import os, pathlib\npathlib.Path({str(marks)!r}, str(os.getpid())).touch()\n"
    )
    with make_backend(1, cluster.address) as backend:
        backend.start(WorkerSetup(plugins=(str(plugin),)))
    assert {int(p.name) for p in marks.iterdir()} == {w.pid for w in cluster.workers}


def test_ctrl_c_from_a_terminal_stops_a_local_cluster_run(small_dir: Path, tmp_path: Path) -> None:
    """A terminal sends SIGINT to the whole process group, the cluster's workers included."""
    out = tmp_path / "report"
    process = subprocess.Popen(
        [*CLI_WITH_CTRL_C, "bench", "movingai", "--dir", str(small_dir),
         "--cluster", "local", "--workers", "2", "--repeats", "5", "--out", str(out),
         "--no-charts"],
        cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)}, start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    # Stderr is a pipe, so progress comes as a line per finished chunk: Ctrl-C goes to the
    # whole group (the workers too) once one chunk is done. What counts is that the command,
    # not the workers, decides: it writes what finished and exits 130.
    heard = wait_for_first_chunk(process)
    os.killpg(process.pid, signal.SIGINT)
    _, rest = process.communicate(timeout=300)  # running tasks finish first; slow when busy
    stderr = "".join(heard) + rest
    assert process.returncode == 130, stderr
    data = json.loads((out / "results.json").read_text())
    suite = data["suites"][0]
    assert data["interrupted"] is True
    assert 0 < suite["queries_done"] < suite["queries_total"]
    assert len(data["runs"]) == 3 * suite["queries_done"]
    assert "Traceback" not in stderr
