"""Cooperative cancellation of a plan: a flag that compiled kernels can read, and its outcome.

``plan(..., cancel=flag)`` checks ``flag`` between the stages of a plan (and,
on the reference engine, between events); the long compiled loops (the search,
every ``planner.kernel.CANCEL_EVERY`` expansions, and the taut smoothing's chain
search and string pulling) read ``flag.array[0]`` themselves. Setting the flag
from any thread makes the plan raise :class:`PlanCancelled` soon after, instead
of returning a result.

Examples
--------
>>> flag = CancelFlag()
>>> flag.is_set()
False
>>> flag.set()
>>> flag.is_set(), flag()
(True, True)
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["CANCELLED", "CancelFlag", "PlanCancelled", "check_cancel"]

CANCELLED = "the plan was cancelled (its CancelFlag was set)"
"""The message of every :class:`PlanCancelled`."""


class PlanCancelled(Exception):
    """The plan stopped because its :class:`CancelFlag` was set; it has no result.

    Not a :class:`~planner.errors.PlannerError`: nothing was wrong with the query.
    """


class CancelFlag:
    """A stop request that any thread may set and a numba kernel may read.

    ``array`` is a one-element ``uint8`` array, 1 once :meth:`set` was called.
    Calling the flag answers "was it set?", so it also serves where a
    ``should_stop`` callable is expected.
    """

    def __init__(self) -> None:
        self.array: npt.NDArray[np.uint8] = np.zeros(1, dtype=np.uint8)

    def set(self) -> None:
        """Ask the plan holding this flag to stop."""
        self.array[0] = 1

    def is_set(self) -> bool:
        """Whether :meth:`set` was called."""
        return bool(self.array[0])

    def __call__(self) -> bool:
        return self.is_set()

    def __repr__(self) -> str:
        return f"CancelFlag(set={self.is_set()})"


def check_cancel(flag: CancelFlag | None) -> None:
    """Raise :class:`PlanCancelled` if ``flag`` is set (nothing if it is None)."""
    if flag is not None and flag.array[0]:
        raise PlanCancelled(CANCELLED)
