"""The lazy rounds' hot loop over the whole weight matrix (numba, cached on disk).

Pricing ahead (:meth:`.lazy._Pricer.ahead`) asks four times a part for every exit's few
cheapest entries: ``np.argpartition`` over a 3,900 x 3,900 matrix takes 0.10-0.14 s a call
(Lake Murray's boat: 2.0 s of its 5.8 s of pricing); one pass per row keeping the k best
so far, 0.015-0.022 s, with the same answer (but ties).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["cheapest_per_row"]


@njit(cache=True)
def cheapest_per_row(weights: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Of each row's ``k`` lowest weights, those finite and to another pass (a pass's two
    vertices are columns 2i and 2i + 1), as (rows, cols) index arrays, row by row."""
    n, m = weights.shape
    rows = np.empty(n * k, dtype=np.int64)
    cols = np.empty(n * k, dtype=np.int64)
    best = np.empty(k)
    where = np.empty(k, dtype=np.int64)
    out = 0
    for r in range(n):
        held = 0
        for c in range(m):
            x = weights[r, c]
            if held < k:
                j = held
                held += 1
            elif x < best[k - 1]:
                j = k - 1
            else:
                continue
            while j > 0 and best[j - 1] > x:  # insertion into the sorted k best
                best[j] = best[j - 1]
                where[j] = where[j - 1]
                j -= 1
            best[j] = x
            where[j] = c
        for j in range(held):
            if np.isfinite(best[j]) and r // 2 != where[j] // 2:
                rows[out] = r
                cols[out] = where[j]
                out += 1
    return rows[:out], cols[:out]
