"""OPEN as an indexed binary heap keyed ``(f, -g, seq)`` (docs/ALGORITHM.md §2), compiled.

The heap is four parallel arrays (``f``, ``g``, ``seq``, ``node``) and
``pos[cell]``, the place of the cell's one entry. Keys are unique (``seq``
counts every push), so any correct binary heap pops the same order as
Python's ``heapq`` in the generator. The sifts move a hole instead of
swapping entries. :func:`lower_key` says why one entry per cell pops in the
generator's order, although the generator pushes a second entry on an
improvement and skips the stale one later.

The functions take the five arrays, not the :data:`Heap` tuple: reading the
arrays out of a tuple at every push and pop slowed the search loop by 5–10 %.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

Heap = namedtuple("Heap", ["f", "g", "seq", "node", "pos"])
"""The entries' ``f``, ``g``, ``seq`` and cell (length H·W), and ``pos``: cell → entry index."""


@njit(cache=True, nogil=True, inline="always")
def new_heap(cells: int, pos: np.ndarray) -> Heap:
    """Room for one entry per cell (``np.empty``: pages are mapped only as they are written)."""
    return Heap(
        np.empty(cells), np.empty(cells), np.empty(cells, np.int64), np.empty(cells, np.int64), pos
    )


@njit(cache=True, nogil=True, inline="always")
def before(f1: float, g1: float, s1: int, f2: float, g2: float, s2: int) -> bool:
    """Whether key ``(f1, -g1, s1)`` sorts before ``(f2, -g2, s2)`` (docs/ALGORITHM.md §2)."""
    if f1 != f2:
        return f1 < f2
    if g1 != g2:
        return g1 > g2  # ties in f: the larger g first
    return s1 < s2  # then the earlier push


@njit(cache=True, nogil=True)
def sift_up(
    hf: np.ndarray, hg: np.ndarray, hs: np.ndarray, hn: np.ndarray, hpos: np.ndarray, pos: int
) -> None:
    """Move entry ``pos`` up to its place; ``hpos`` follows every entry that moves."""
    f = hf[pos]
    g = hg[pos]
    s = hs[pos]
    node = hn[pos]
    while pos > 0:
        up = (pos - 1) >> 1
        if not before(f, g, s, hf[up], hg[up], hs[up]):
            break
        hf[pos] = hf[up]
        hg[pos] = hg[up]
        hs[pos] = hs[up]
        hn[pos] = hn[up]
        hpos[hn[pos]] = pos
        pos = up
    hf[pos] = f
    hg[pos] = g
    hs[pos] = s
    hn[pos] = node
    hpos[node] = pos


@njit(cache=True, nogil=True)
def sift_down(
    hf: np.ndarray, hg: np.ndarray, hs: np.ndarray, hn: np.ndarray, hpos: np.ndarray, size: int
) -> None:
    """After a pop: move the last entry (index ``size``) into the root's place and down."""
    f = hf[size]
    g = hg[size]
    s = hs[size]
    node = hn[size]
    pos = 0
    while True:
        child = 2 * pos + 1
        if child >= size:
            break
        right = child + 1
        if right < size:
            f_right = hf[right]
            f_child = hf[child]
            if f_right != f_child:
                # Which child is smaller is a coin toss for the branch predictor:
                # pick it with arithmetic instead of a jump (same result).
                child += np.int64(f_right < f_child)
            elif before(f_right, hg[right], hs[right], f_child, hg[child], hs[child]):
                child = right
        if not before(hf[child], hg[child], hs[child], f, g, s):
            break
        hf[pos] = hf[child]
        hg[pos] = hg[child]
        hs[pos] = hs[child]
        hn[pos] = hn[child]
        hpos[hn[pos]] = pos
        pos = child
    hf[pos] = f
    hg[pos] = g
    hs[pos] = s
    hn[pos] = node
    hpos[node] = pos


@njit(cache=True, nogil=True, inline="always")
def push(
    hf: np.ndarray,
    hg: np.ndarray,
    hs: np.ndarray,
    hn: np.ndarray,
    hpos: np.ndarray,
    size: int,
    f: float,
    g: float,
    seq: int,
    node: int,
) -> None:
    """Add ``node`` with key ``(f, -g, seq)`` as entry ``size`` (the caller counts the size)."""
    hf[size] = f
    hg[size] = g
    hs[size] = seq
    hn[size] = node
    hpos[node] = size
    sift_up(hf, hg, hs, hn, hpos, size)


@njit(cache=True, nogil=True, inline="always")
def lower_key(
    hf: np.ndarray,
    hg: np.ndarray,
    hs: np.ndarray,
    hn: np.ndarray,
    hpos: np.ndarray,
    node: int,
    f: float,
    g: float,
    seq: int,
) -> None:
    """Give ``node``'s entry the key ``(f, -g, seq)`` if ``f`` is below the entry's ``f``.

    The generator pushes a second entry on an improvement and leaves the old
    one; the cell then pops at the smaller of the two keys and the other entry
    is skipped as stale. An improvement has ``g < old g``, so ``f <= old f``
    (for the same ``w·h``): if ``f`` is smaller the new key wins; if the two
    ``f`` are equal the old key wins (larger ``g`` first), so the entry keeps
    it. Either way the entry holds the cell's smallest key, hence the same
    pop order (and popped ``f``) as the generator's.
    """
    at = hpos[node]
    if f < hf[at]:
        hf[at] = f
        hg[at] = g
        hs[at] = seq
        sift_up(hf, hg, hs, hn, hpos, at)
