"""Two tabs changing one control at once both end up showing the server's value.

viser sends a new value to every tab but its sender. When two tabs change one
control within a moment, each one's value is on its way to the other while the
other sends its own: the server keeps the value it handled last, but the tab
that sent it, already showing its own value, then receives the value it
overrode and shows that. So when a value from one tab follows another tab's
value for the same control within :data:`CROSSING_S`, the server sends the
value it kept to every tab, the sender included (:class:`CrossedValues`
decides; the gate sends).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

CROSSING_S = 2.0
"""How close two tabs' values for one control must be for them to have crossed on the way
(generous: a value crosses only while it is in flight, well under a second even remotely)."""

_MAX_REMEMBERED = 1024
"""Controls remembered before the ones not changed for CROSSING_S are forgotten."""


class CrossedValues:
    """Remembers which tab last changed each control, and when.

    Parameters
    ----------
    clock : callable, optional
        Seconds, monotonic (tests pass their own).
    """

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._last: dict[str, tuple[int, float]] = {}

    def crossed(self, client_id: int, uuid: str) -> bool:
        """Record that ``client_id`` changed control ``uuid``; True if another tab just had.

        True means the sender may be showing the other tab's value, which reached it
        after it sent its own: send every tab the server's value.
        """
        now = self._clock()
        with self._lock:
            previous = self._last.get(uuid)
            self._last[uuid] = (client_id, now)
            if len(self._last) > _MAX_REMEMBERED:
                self._last = {
                    key: seen for key, seen in self._last.items() if now - seen[1] < CROSSING_S
                }
        return previous is not None and previous[0] != client_id and now - previous[1] < CROSSING_S
