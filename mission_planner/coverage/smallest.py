"""Each row's k smallest entries of a dense matrix, in one compiled pass (numba, cached).

Two hot loops need them over a whole weight matrix: the native solver's neighbour lists
(every solve; a lazy round solves 36 times on Lake Murray's boat, and argpartition then
argsort took 44 ms a solve on its 1,900-cluster parts) and pricing ahead's cheapest entries
of every exit (four times a part; ``np.argpartition`` over a 3,900 x 3,900 matrix took
0.10-0.14 s a call, 2.0 s of Murray's 5.8 s of pricing). One pass a row keeping the k best
so far takes 0.015-0.022 s on those, with the same answer (but ties).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["nearest_per_row"]


@njit(cache=True, nogil=True)
def nearest_per_row(d: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """Each row's ``k`` smallest entries, ascending (ties by column): (columns, values), each
    (n, k). The first k are kept as they come, whatever they are (inf included)."""
    n, m = d.shape
    idx = np.empty((n, k), dtype=np.int64)
    val = np.empty((n, k))
    for r in range(n):
        held = 0
        for c in range(m):
            x = d[r, c]
            if held < k:
                j = held
                held += 1
            elif x < val[r, k - 1]:
                j = k - 1
            else:
                continue
            while j > 0 and val[r, j - 1] > x:
                val[r, j] = val[r, j - 1]
                idx[r, j] = idx[r, j - 1]
                j -= 1
            val[r, j] = x
            idx[r, j] = c
    return idx, val
