"""The exact split's dynamic programme, compiled (``split.exact_split`` is its only caller).

In NumPy it was one vectorised step per cut point, ~100 µs each: Lake Saimaa's 27,447 steps
by 80 sites, 12 rotations of the tour a split, were minutes a split, and a campaign splits
again every optimiser round and re-cut. The loop is the same arithmetic in the same order,
so its choices (the first least cost, sites before cut points) are the NumPy loop's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["split_programme"]


@njit(cache=True, nogil=True)
def split_programme(  # pragma: no cover - compiled
    run, run_items, link_m, link_items, out_m, back_m, out_items, back_items, budget_m,
    item_cap, fixed_items,
):  # fmt: skip
    """``best[j]``, the shortest campaign over steps 0..j-1, and ``choice[j]`` (first step,
    site, items) of its last sortie; and the first step no sortie reaches (-1: none).

    ``run`` / ``run_items`` (n + 1): the steps' cumulative lengths and items, links in;
    ``link_m`` / ``link_items`` (n): the way into each step from the one before; ``out_*`` /
    ``back_*`` (sites, n): from each site to each step's entry and back from its exit.
    """
    n = len(link_m)
    sites = out_m.shape[0]
    longest = link_m.max()
    best = np.full(n + 1, np.inf)
    best[0] = 0.0
    choice = np.zeros((n + 1, 3), dtype=np.int64)
    for j in range(1, n + 1):
        lo = max(np.searchsorted(run, run[j] - budget_m - longest) - 1, 0)
        top, top_site, top_i, top_items = np.inf, -1, -1, 0
        for s in range(sites):
            back, back_n = back_m[s, j - 1], back_items[s, j - 1]
            for i in range(lo, j):
                inner = run[j] - run[i] - link_m[i]
                cost = out_m[s, i] + inner + back
                items = (
                    fixed_items
                    + out_items[s, i]
                    + (run_items[j] - run_items[i] - link_items[i])
                    + back_n
                )
                if not (cost <= budget_m and items <= item_cap):
                    continue
                total = best[i] + cost
                if total < top:
                    top, top_site, top_i, top_items = total, s, i, items
        if top_site < 0:
            return best, choice, j - 1
        best[j] = top
        choice[j, 0], choice[j, 1], choice[j, 2] = top_i, top_site, top_items
    return best, choice, -1
