"""warm_up() compiles every kernel plan() reaches, so no timed query pays numba's compilation.

Checked in a fresh interpreter (this test process may have compiled kernels already):
after ``warm_up()`` every dispatcher ``planner.kernel`` exports has a compiled signature,
and running ``plan()`` on every kernel path (A*, IA* with smoothing, per-node P, Dijkstra,
Theta* with and without clearance; record on and off; a 512-wide map so the arrays are
real sizes) adds none.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import json
import numpy as np
import planner
from planner import fast, kernel

def signatures():
    return {
        name: sorted(str(s) for s in obj.signatures)
        for name, obj in vars(kernel).items()
        if hasattr(obj, "signatures") and hasattr(obj, "py_func")
    }

fast.warm_up()
after_warm_up = signatures()
rng = np.random.default_rng(3)
occupancy = rng.random((40, 512)) < 0.2
occupancy[0, :] = False
occupancy[:, 0] = False
grid = planner.GridMap(occupancy)
start, goal = (0, 0), (511, 0)
runs = [
    ("astar", {"corner_cutting": False}),
    ("astar", {"smoothing": True}),
    ("dijkstra", {}),
    ("ia-star", {}),
    ("ia-star", {"per_node_p": True}),
    ("ia-star", {"smoothing": False, "child_rules": False}),
    ("theta-star", {}),
    ("theta-star", {"heuristic": "octile"}),
    ("theta-star", {"clearance": 0.8}),
]
for algorithm, options in runs:
    for record, log in ((True, True), (True, False), (False, False)):
        result = planner.plan(
            grid, start, goal, algorithm, engine="kernel", record=record, log=log, **options
        )
        assert result.success, (algorithm, options)
print(json.dumps({"warm": after_warm_up, "after": signatures()}))
"""


@pytest.mark.skipif(
    os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no dispatchers without the JIT"
)
def test_warm_up_compiles_every_kernel_plan_reaches() -> None:
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], cwd=REPO, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    warm, after = report["warm"], report["after"]
    # The entry points: every kernel planner.fast and planner.clearance (every plan's
    # min_clearance_m) call from Python. (Helpers called only from other kernels are
    # compiled into their callers and need no signature of their own.)
    called = {
        name
        for module in ("fast.py", "clearance.py")
        for name in re.findall(r"_k\.(\w+)\(", (REPO / "planner" / module).read_text())
    }
    entry_points = sorted(called & set(warm))
    assert {"best_first", "smooth", "line_of_sight", "polyline_clearance"} <= set(entry_points)
    missing = [name for name in entry_points if not warm[name]]
    assert not missing, f"warm_up() left these kernels uncompiled: {missing}"
    added = {name: sorted(set(after[name]) - set(warm[name])) for name in after}
    added = {name: sigs for name, sigs in added.items() if sigs}
    assert not added, f"plan() compiled new specialisations after warm_up(): {added}"
