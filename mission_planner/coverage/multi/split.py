"""Exact min-max cuts of a sequence into at most K consecutive runs (the tour k-split).

Frederickson, Hecht and Kim cut one tour into k pieces, each closed through the depot, and
bound the longest piece by L/k plus the longest depot round trip. They choose the cut points
greedily. Here the cut points are chosen exactly, for any run cost: a dynamic programme over
(run count, prefix end) finds the least possible longest run M*. A second one then finds,
among the cuts whose runs all stay within M*, the one with the least sum of f(run cost),
where f is the total length (fewest wasted round trips) or its square (even loads). Neither
needs run costs that grow with the run, which Dubins round trips do not promise: the fixed
arrival heading at the start can make a longer run come back more cheaply.

Run costs arrive column by column: ``columns()`` yields, for j = 0..n-1, the array of costs
of runs i..j for i = 0..j. For the tour split a column is the route start -> passes i..j ->
start with every pass's direction chosen best (a Viterbi sweep run for all i at once), so the
whole split takes O(n^2) numpy work and O(K n) memory. It reads only the tour's
:class:`~.routes.TourLegs` (8n transit lengths), never a weight matrix.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mission_planner.coverage.multi.routes import TourLegs, directions_along, legs_from_weights
from mission_planner.errors import InfeasiblePlan

__all__ = [
    "TourSplit",
    "legs_run_columns",
    "min_max_partition",
    "split_legs",
    "split_tour",
    "tour_run_columns",
]

Spread = Literal["total", "squares"]

# Runs within this relative margin of the optimal longest run count as equally long.
_REL_TOL = 1e-12
_ABS_TOL_M = 1e-9


def min_max_partition(
    columns: Callable[[], Iterator[np.ndarray]],
    n: int,
    parts: int,
    *,
    spread: Spread = "total",
) -> tuple[list[tuple[int, int]], float]:
    """Cut 0..n-1 into at most ``parts`` runs ``[start, stop)``: least longest run, then spread.

    ``columns`` is called twice (once per pass of the DP), so it must restart each time.
    Returns the runs in order and the longest run's cost.
    """
    if n == 0:
        return [], 0.0
    k_max = min(parts, n)
    longest = _least_longest(columns, n, k_max)
    limit = longest * (1.0 + _REL_TOL) + _ABS_TOL_M
    best = np.full((k_max, n), np.inf)
    back = np.full((k_max, n), -1, dtype=np.int64)  # -1: "this prefix uses one run fewer"
    rows = np.arange(k_max - 1)
    for j, col in enumerate(columns()):
        value = col if spread == "total" else col * col
        value = np.where(col <= limit, value, np.inf)
        best[0, j] = value[0]
        if k_max == 1:
            continue
        if j > 0:
            # row r: run r + 2 is [i, j], the first r + 1 runs cover 0..i-1, for i = 1..j
            cand = best[: k_max - 1, :j] + value[None, 1 : j + 1]
            arg = np.argmin(cand, axis=1)
            via = cand[rows, arg]
        else:
            arg = np.zeros(k_max - 1, dtype=np.int64)
            via = np.full(k_max - 1, np.inf)
        for k in range(1, k_max):
            if via[k - 1] < best[k - 1, j]:
                best[k, j] = via[k - 1]
                back[k, j] = arg[k - 1] + 1
            else:
                best[k, j] = best[k - 1, j]
    if not np.isfinite(best[k_max - 1, n - 1]):
        raise InfeasiblePlan(
            "no way to share the passes out: every cut leaves a vehicle a route with a missing "
            "arc; plan with the complete graph (--graph complete)"
        )
    runs: list[tuple[int, int]] = []
    k, j = k_max - 1, n - 1
    while j >= 0:
        if k > 0 and back[k, j] < 0:
            k -= 1
            continue
        i = int(back[k, j]) if k > 0 else 0
        runs.append((i, j + 1))
        j, k = i - 1, k - 1
    runs.reverse()
    return runs, longest


def _least_longest(columns: Callable[[], Iterator[np.ndarray]], n: int, k_max: int) -> float:
    """M*: the least possible longest run over cuts into at most ``k_max`` runs."""
    f = np.full((k_max, n), np.inf)  # f[k, j]: least longest run, prefix 0..j, <= k + 1 runs
    c = np.empty(k_max)
    for j, col in enumerate(columns()):
        c[0] = col[0]
        if k_max > 1:
            if j > 0:
                c[1:] = np.maximum(f[: k_max - 1, :j], col[None, 1 : j + 1]).min(axis=1)
            else:
                c[1:] = np.inf
        f[:, j] = np.minimum.accumulate(c)
    return float(f[k_max - 1, n - 1])


def tour_run_columns(
    weights: np.ndarray, order: np.ndarray, coverage_m: np.ndarray
) -> Callable[[], Iterator[np.ndarray]]:
    """:func:`legs_run_columns` of a tour whose legs are read from a full weight matrix."""
    order = np.asarray(order, dtype=np.int64)
    cov = np.asarray(coverage_m, dtype=float)[order]
    return legs_run_columns(legs_from_weights(weights, order), cov)


def legs_run_columns(
    legs: TourLegs, coverage_in_order_m: np.ndarray
) -> Callable[[], Iterator[np.ndarray]]:
    """Run costs of a tour's pieces: start -> passes i..j -> start, best directions.

    ``coverage_in_order_m[k]`` is the k-th pass's length; a run's cost is its transit plus its
    coverage. For each column j a Viterbi state per (piece start i, direction of pass j) is
    advanced by one pass for every i at once.
    """
    n = len(legs)
    leave, back, step = legs.leave, legs.back, legs.step
    cum = np.concatenate([[0.0], np.cumsum(np.asarray(coverage_in_order_m, dtype=float))])

    def columns() -> Iterator[np.ndarray]:
        state = np.empty((n, 2))
        for j in range(n):
            if j:
                t = step[j - 1]
                up = np.minimum(state[:j, 0] + t[0, 0], state[:j, 1] + t[1, 0])
                down = np.minimum(state[:j, 0] + t[0, 1], state[:j, 1] + t[1, 1])
                state[:j, 0], state[:j, 1] = up, down
            state[j] = leave[j]
            ends = np.minimum(state[: j + 1, 0] + back[j, 0], state[: j + 1, 1] + back[j, 1])
            yield ends + (cum[j + 1] - cum[: j + 1])

    return columns


@dataclass(frozen=True)
class TourSplit:
    """A tour cut into consecutive pieces, each driven from and back to the start.

    ``pieces[k]`` holds the pass ids of vehicle k in tour order and ``reverse[k]`` their best
    directions; ``lengths_m[k]`` is that route's length, transit plus coverage.
    """

    pieces: tuple[tuple[int, ...], ...]
    reverse: tuple[tuple[bool, ...], ...]
    transit_m: tuple[float, ...]
    lengths_m: tuple[float, ...]

    @property
    def makespan_m(self) -> float:
        return max(self.lengths_m, default=0.0)


def split_tour(
    weights: np.ndarray, order: np.ndarray | list[int], coverage_m: np.ndarray, vehicles: int
) -> TourSplit:
    """:func:`split_legs` of a tour whose legs are read from a full weight matrix."""
    order = np.asarray(order, dtype=np.int64)
    return split_legs(legs_from_weights(weights, order), order, coverage_m, vehicles)


def split_legs(
    legs: TourLegs, order: np.ndarray | list[int], coverage_m: np.ndarray, vehicles: int
) -> TourSplit:
    """The k-split of one tour with the least longest piece (exact over all cut points).

    ``order`` is the tour's passes in driving order and ``legs`` its transits; directions are
    re-chosen per piece. ``coverage_m[p]`` is pass p's length. Among the cuts with the least
    longest piece, the one with the least total length is returned, which may use fewer than
    ``vehicles`` pieces when more would not shorten the longest.
    """
    order = np.asarray(order, dtype=np.int64)
    cov = np.asarray(coverage_m, dtype=float)
    runs, _ = min_max_partition(
        legs_run_columns(legs, cov[order]), len(order), vehicles, spread="total"
    )
    pieces, reverse, transit, lengths = [], [], [], []
    for start, stop in runs:
        ids = order[start:stop]
        down, t = directions_along(legs.piece(start, stop))
        pieces.append(tuple(int(p) for p in ids))
        reverse.append(tuple(bool(x) for x in down))
        transit.append(t)
        lengths.append(t + float(cov[ids].sum()))
    return TourSplit(tuple(pieces), tuple(reverse), tuple(transit), tuple(lengths))
