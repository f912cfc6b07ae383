"""The covering segments of :mod:`.passes` for many cells at once (numba, cached on disk).

The sweep-angle scan needs every strip of every cell at ~20 angles: 33,500 cells on Lake
Hartwell's outline, 3.1 s as one numpy call per cell. The arithmetic follows the numpy
version operation for operation (``np.linspace`` included), so the spans are the same.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["strip_spans"]

_MIN_PASS_M = 0.01  # a strip short enough to be covered from one point still gets a direction


@njit(cache=True)
def _strip_count(width: float, swath_width_m: float) -> int:
    return max(1, math.ceil(width / swath_width_m - 1e-9))


@njit(cache=True)
def strip_spans(
    x: np.ndarray, bottom: np.ndarray, top: np.ndarray, ptr: np.ndarray, swath_width_m: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every strip of the cells whose breakpoints are ``x[ptr[c]:ptr[c + 1]]`` (with their
    bottom and top heights): bisector x, lowest and highest covering y, each cell's strip
    width, and the offsets (cells + 1) of each cell's strips (see ``passes.covering_spans``).
    """
    n = len(ptr) - 1
    half = swath_width_m / 2.0
    counts = np.empty(n, dtype=np.int64)
    for c in range(n):
        counts[c] = _strip_count(x[ptr[c + 1] - 1] - x[ptr[c]], swath_width_m)
    out_ptr = np.zeros(n + 1, dtype=np.int64)
    out_ptr[1:] = np.cumsum(counts)
    xc = np.empty(out_ptr[-1])
    lo = np.empty(out_ptr[-1])
    hi = np.empty(out_ptr[-1])
    widths = np.empty(n)
    for c in range(n):
        cx, cb, ct = x[ptr[c] : ptr[c + 1]], bottom[ptr[c] : ptr[c + 1]], top[ptr[c] : ptr[c + 1]]
        k, o = counts[c], out_ptr[c]
        start, stop = cx[0], cx[-1]
        step = (stop - start) / k
        edges = np.empty(k + 1)
        for i in range(k + 1):
            edges[i] = (i / k) * (stop - start) + start if step == 0 else i * step + start
        edges[k] = stop
        widths[c] = (stop - start) / k
        b_edge = np.interp(edges, cx, cb)
        t_edge = np.interp(edges, cx, ct)
        for s in range(k):
            mid = 0.5 * (edges[s] + edges[s + 1])
            at_edge = math.sqrt(max(half * half - (edges[s + 1] - mid) ** 2, 0.0))
            xc[o + s] = mid
            lo[o + s] = min(b_edge[s], b_edge[s + 1]) + at_edge
            hi[o + s] = max(t_edge[s], t_edge[s + 1]) - at_edge
        for i in range(len(cx)):
            s = min(max(np.searchsorted(edges, cx[i], side="right") - 1, 0), k - 1)
            reach = math.sqrt(max(half * half - (cx[i] - xc[o + s]) ** 2, 0.0))
            lo[o + s] = min(lo[o + s], cb[i] + reach)
            hi[o + s] = max(hi[o + s], ct[i] - reach)
        for s in range(o, o + k):
            if hi[s] - lo[s] < _MIN_PASS_M:
                mid = 0.5 * (lo[s] + hi[s])
                lo[s], hi[s] = mid - _MIN_PASS_M / 2, mid + _MIN_PASS_M / 2
    return xc, lo, hi, widths, out_ptr
