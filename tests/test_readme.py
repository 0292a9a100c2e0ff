"""The README's Python example runs as written and does what its comments say."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_example_runs_and_plans() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md lost its Python example"
    namespace: dict[str, object] = {}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        for block in blocks:
            exec(compile(block, str(README), "exec"), namespace)
    result = namespace["result"]
    assert result.success  # type: ignore[attr-defined]
    path = result.path  # type: ignore[attr-defined]
    assert isinstance(path, np.ndarray) and path.shape[1] == 2
    lines = printed.getvalue().splitlines()
    assert lines[0].startswith("SearchStarted(") and lines[-1].startswith("PlanFinished(")
