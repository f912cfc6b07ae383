"""The sweep of :mod:`.decomposition` as two compiled loops (numba, cached on disk).

Both loops run once per slab, and a real reservoir's outline has one slab per vertex: in
Python they cost about 80 µs a slab, which the sweep-angle scan pays ~20 times over (15 s on
Lake Murray's outline). The arithmetic is the same as numpy's, operation for operation, so
the cells are the same to the bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["chain_trapezoids", "slab_trapezoids"]


@njit(cache=True)
def _y_at(e: np.ndarray, x: float) -> float:
    t = (x - e[0]) / (e[2] - e[0])
    return e[1] + t * (e[3] - e[1])


@njit(cache=True)
def slab_trapezoids(
    edges: np.ndarray, xs: np.ndarray, slab_ptr: np.ndarray, slab_edges: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Trapezoids of every slab, bottom up: rows (y_bl, y_tl, y_br, y_tr), and the offsets
    (n_slabs + 1) of each slab's rows.

    ``slab_edges[slab_ptr[k]:slab_ptr[k + 1]]`` are the edges spanning slab k; sorted by their
    height at the slab's middle they alternate bottom and top boundary (even-odd interior).
    """
    n_slabs = len(xs) - 1
    traps = np.empty((len(slab_edges) // 2, 4))
    trap_ptr = np.zeros(n_slabs + 1, dtype=np.int64)
    row = 0
    for k in range(n_slabs):
        ids = slab_edges[slab_ptr[k] : slab_ptr[k + 1]]
        xl, xr = xs[k], xs[k + 1]
        xm = 0.5 * (xl + xr)
        mid = np.empty(len(ids))
        for i in range(len(ids)):
            mid[i] = _y_at(edges[ids[i]], xm)
        order = np.argsort(mid, kind="mergesort")
        for p in range(len(ids) // 2):
            low, high = edges[ids[order[2 * p]]], edges[ids[order[2 * p + 1]]]
            traps[row, 0] = _y_at(low, xl)
            traps[row, 1] = _y_at(high, xl)
            traps[row, 2] = _y_at(low, xr)
            traps[row, 3] = _y_at(high, xr)
            row += 1
        trap_ptr[k + 1] = row
    return traps[:row], trap_ptr


@njit(cache=True)
def chain_trapezoids(traps: np.ndarray, trap_ptr: np.ndarray) -> np.ndarray:
    """The cell of every trapezoid: across each slab border, of the trapezoids that share a
    positive length of it, the pair sharing most continues a cell (each trapezoid at most
    once on either side); every trapezoid left over starts a new cell.

    Within a slab the trapezoids are disjoint and sorted, so the pairs that share a border are
    found by one merge of the two sorted lists, in the order (left, right) that a full pairwise
    search would list them (ties in the shared length keep that order).
    """
    cell = np.full(len(traps), -1, dtype=np.int64)
    n_cells = 0
    for k in range(len(trap_ptr) - 1):
        p0, p1 = (trap_ptr[k - 1], trap_ptr[k]) if k > 0 else (0, 0)
        c0, c1 = trap_ptr[k], trap_ptr[k + 1]
        pairs_i = np.empty(p1 - p0 + c1 - c0, dtype=np.int64)
        pairs_j = np.empty(p1 - p0 + c1 - c0, dtype=np.int64)
        shared = np.empty(p1 - p0 + c1 - c0)
        n = 0
        i, j = p0, c0
        while i < p1 and j < c1:
            lo = max(traps[i, 2], traps[j, 0])
            hi = min(traps[i, 3], traps[j, 1])
            if hi - lo > 1e-9 * (1.0 + abs(hi)):
                pairs_i[n], pairs_j[n], shared[n] = i, j, hi - lo
                n += 1
            if traps[i, 3] < traps[j, 1]:
                i += 1
            else:
                j += 1
        continued = np.zeros(p1 - p0, dtype=np.bool_)
        for m in np.argsort(-shared[:n], kind="mergesort"):
            i, j = pairs_i[m], pairs_j[m]
            if not continued[i - p0] and cell[j] < 0:
                continued[i - p0] = True
                cell[j] = cell[i]
        for j in range(c0, c1):
            if cell[j] < 0:
                cell[j] = n_cells
                n_cells += 1
    return cell
