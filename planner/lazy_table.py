"""A mapping that a loader completes once, on its first use: ``planner.ALGORITHMS``.

``import planner`` does not scan the ``iastar.algorithms`` entry points (reading
every installed distribution's metadata costs tens of milliseconds); the
registry does it when it is first looked at (:mod:`planner.registry` hands it
the scan with :meth:`LazyTable.load_on_first_use`). Every access — a lookup,
``in``, iteration, ``len``, a write — runs the pending loader first, so the table
is never seen without the entry points' algorithms.

The loader runs once, under a lock: a second thread that looks meanwhile waits
for it, and the loader itself (an entry point's module calling
``planner.register``) reads and writes the table without waiting for itself.
After it has run, an access costs one attribute test more than a dict's.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator, Mapping, MutableMapping
from typing import TypeVar

K = TypeVar("K")
V = TypeVar("V")


class LazyTable(MutableMapping[K, V]):
    """A dict-like table (insertion order kept) with an optional loader run on first use.

    Examples
    --------
    >>> table = LazyTable({"a": 1})
    >>> table.load_on_first_use(lambda: table.update(b=2))
    >>> list(table), table["b"]
    (['a', 'b'], 2)
    """

    def __init__(self, entries: Mapping[K, V] | None = None) -> None:
        self._entries: dict[K, V] = dict(entries or {})
        self._pending: Callable[[], object] | None = None
        self._lock = threading.RLock()
        self._loading = False

    def load_on_first_use(self, loader: Callable[[], object]) -> None:
        """Run ``loader()`` once, before the next access answers (replaces a pending one)."""
        with self._lock:
            self._pending = loader

    @property
    def loaded(self) -> bool:
        """Whether no loader is pending (it ran, or none was given)."""
        return self._pending is None

    def _ready(self) -> dict[K, V]:
        if self._pending is not None:
            self._run_pending()
        return self._entries

    def _run_pending(self) -> None:
        # Another thread's loader finishes first; the loader's own thread re-enters.
        with self._lock:
            loader = self._pending
            if loader is None or self._loading:
                return
            self._loading = True
            try:
                loader()
            finally:
                # Once, even if it failed: a broken loader is not retried on every lookup.
                self._pending = None
                self._loading = False

    def __getitem__(self, key: K) -> V:
        return self._ready()[key]

    def __setitem__(self, key: K, value: V) -> None:
        self._ready()[key] = value

    def __delitem__(self, key: K) -> None:
        del self._ready()[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._ready())

    def __len__(self) -> int:
        return len(self._ready())

    def __contains__(self, key: object) -> bool:
        return key in self._ready()

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._ready()!r})"
