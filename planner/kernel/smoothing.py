"""Bidirectional smoothing (§3.4, docs/ALGORITHM.md §6), compiled.

:func:`planner.smoothing.smooth_path` is the reference: the same candidates,
the same safety rule (:func:`planner.kernel.segment.segment_safe`) and the
same fallback, so the same points.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.kernel.segment import segment_safe

CANDIDATE_EPS = 1e-9
"""The reference's tolerance: candidates stop at ``j·k < m − CANDIDATE_EPS``."""


@njit(cache=True, nogil=True)
def candidates(
    nx_: np.ndarray, ny_: np.ndarray, k: float, res: float
) -> tuple[np.ndarray, np.ndarray]:
    """The nodes' first point, then for each segment P → Q its points every ``k`` cells, then Q."""
    count = 1
    for s in range(nx_.shape[0] - 1):
        m = max(abs(nx_[s + 1] - nx_[s]), abs(ny_[s + 1] - ny_[s])) / res
        j = 1
        while j * k < m - CANDIDATE_EPS:
            count += 1
            j += 1
        count += 1
    cx = np.empty(count)
    cy = np.empty(count)
    cx[0] = nx_[0]
    cy[0] = ny_[0]
    c = 1
    for s in range(nx_.shape[0] - 1):
        px = nx_[s]
        py = ny_[s]
        qx = nx_[s + 1]
        qy = ny_[s + 1]
        m = max(abs(qx - px), abs(qy - py)) / res
        j = 1
        while j * k < m - CANDIDATE_EPS:
            cx[c] = px + (qx - px) * (j * k) / m
            cy[c] = py + (qy - py) * (j * k) / m
            c += 1
            j += 1
        cx[c] = qx
        cy[c] = qy
        c += 1
    return cx, cy


@njit(cache=True, nogil=True)
def smoothing_pass(
    blocked: np.ndarray, res: float, nx_: np.ndarray, ny_: np.ndarray, k: float, D: float
) -> tuple[np.ndarray, np.ndarray]:
    """One pass of §3.4 (step 2, or step 3 on reversed nodes): the kept nodes."""
    cx, cy = candidates(nx_, ny_, k, res)
    last = cx.shape[0] - 1
    kept = np.empty(cx.shape[0], dtype=np.int64)
    kept[0] = 0
    nk = 1
    anchor = 0
    while anchor < last:
        last_safe = anchor
        for i in range(anchor + 1, last + 1):
            if not segment_safe(blocked, res, cx[anchor], cy[anchor], cx[i], cy[i], D):
                break
            last_safe = i
        # Fallback: no candidate past the anchor is safe, keep the next one.
        anchor = anchor + 1 if last_safe == anchor else last_safe
        kept[nk] = anchor
        nk += 1
    return cx[kept[:nk]], cy[kept[:nk]]


@njit(cache=True, nogil=True)
def smooth(
    blocked: np.ndarray, res: float, xs: np.ndarray, ys: np.ndarray, k: float, D: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bidirectional smoothing (§3.4 steps 1–3) of the grid path ``(xs[i], ys[i])``.

    Returns the smoothed path's x and y in metres, S..G; the same points as
    ``planner.smoothing.smooth_path``.
    """
    n = xs.shape[0]
    # Step 1: S, every cell where the heading changes, G.
    keep = np.zeros(n, dtype=np.bool_)
    keep[0] = True
    keep[n - 1] = True
    for i in range(1, n - 1):
        if (xs[i] - xs[i - 1] != xs[i + 1] - xs[i]) or (ys[i] - ys[i - 1] != ys[i + 1] - ys[i]):
            keep[i] = True
    corners = np.flatnonzero(keep)
    px = np.empty(corners.shape[0])
    py = np.empty(corners.shape[0])
    for i in range(corners.shape[0]):
        px[i] = (xs[corners[i]] + 0.5) * res
        py[i] = (ys[corners[i]] + 0.5) * res
    fx, fy = smoothing_pass(blocked, res, px, py, k, D)  # step 2
    bx, by = smoothing_pass(blocked, res, fx[::-1].copy(), fy[::-1].copy(), k, D)  # step 3
    return bx[::-1].copy(), by[::-1].copy()
