"""Make ``import maps`` find the package, not this test folder.

``.venv/bin/pytest`` puts ``tests/`` on ``sys.path`` (for ``tests/conftest.py``);
the editable install's finder runs after the path finder, so ``tests/maps/``
would be imported as a namespace package named ``maps``. Putting the repository
first and dropping such a namespace fixes that (``python -m pytest`` never
needed it). A ``pythonpath = ["."]`` in pytest's config would make this moot.
"""

from __future__ import annotations

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
for _name in [name for name in sys.modules if name == "maps" or name.startswith("maps.")]:
    if getattr(sys.modules[_name], "__file__", None) is None:
        del sys.modules[_name]
