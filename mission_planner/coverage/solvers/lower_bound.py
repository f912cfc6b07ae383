"""Cheap valid lower bounds on the optimal GTSP tour cost.

A GTSP tour enters and leaves every cluster once, so its cluster sequence is a cyclic
permutation with no fixed point, and each of its arcs costs at least the cheapest arc between
the two clusters. The assignment problem on that cluster-contracted matrix (diagonal forbidden)
is therefore a relaxation: its optimum never exceeds the tour optimum. It is solved exactly by
a shortest-augmenting-path (Hungarian) kernel; above ``_ASSIGNMENT_MAX`` clusters, where that
kernel's cubic worst case could take seconds, the bound falls back to the row-then-column
reduction, which is a feasible dual of the same relaxation and so also valid.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mission_planner.coverage.solvers.problem import GtspProblem

__all__ = ["assignment_bound", "bound_method", "cluster_distance_matrix", "lower_bound"]

_ASSIGNMENT_MAX = 2500  # clusters; the Hungarian kernel is O(m^3) in the worst case
# Relative slack taken off a bound computed from non-integer weights: a float Hungarian can end
# a few ulps above the true assignment optimum, and a bound must never exceed the optimum.
_FLOAT_SLACK = 1e-9


def cluster_distance_matrix(problem: GtspProblem) -> np.ndarray:
    """``D[a, b]`` = the cheapest arc from a vertex of cluster a to a vertex of cluster b.

    The diagonal and cluster pairs without any finite arc are ``np.inf``; shape (m, m).
    """
    w = np.ascontiguousarray(problem.weights, dtype=np.float64)
    cluster = problem.cluster_of()
    d = _contract(w, cluster, problem.n_clusters)
    np.fill_diagonal(d, np.inf)
    return d


def assignment_bound(dist: np.ndarray) -> float:
    """Assignment-relaxation lower bound for the cluster-contracted matrix ``dist``.

    ``dist`` is (m, m) with m >= 2 and an infinite diagonal. Returns ``np.inf`` when no
    assignment avoids the infinite entries (then no finite tour exists).
    """
    d = np.asarray(dist, dtype=np.float64)
    m = d.shape[0]
    if m == 0:
        return 0.0
    finite = np.isfinite(d)
    if not finite.any():
        return np.inf
    integral = bool(np.all(d[finite] == np.round(d[finite])))
    # An arc this expensive is worse than any all-finite assignment, so "no edge" can be
    # modelled by a large finite cost and detected afterwards.
    big = (float(np.abs(d[finite]).max()) + 1.0) * (m + 1) * 4.0
    cost = np.where(finite, d, big)
    if not (finite.any(axis=0).all() and finite.any(axis=1).all()):
        return np.inf  # a cluster with no way in or no way out
    if m > _ASSIGNMENT_MAX:
        # Row then column reduction: u_i + v_j <= cost_ij <= d_ij, a feasible dual.
        u = cost.min(axis=1)
        value = float(u.sum() + (cost - u[:, None]).min(axis=0).sum())
    else:
        col_of_row = _hungarian(cost)
        if not finite[np.arange(m), col_of_row].all():
            return np.inf
        value = float(d[np.arange(m), col_of_row].sum())
    if not integral:
        value -= _FLOAT_SLACK * (abs(value) + 1.0)
    return value


def bound_method(n_clusters: int) -> str:
    """Which relaxation :func:`lower_bound` solves at this size, in words for the summary."""
    if n_clusters > _ASSIGNMENT_MAX:
        return (
            f"row/column reduction of the assignment relaxation (over {_ASSIGNMENT_MAX} "
            "clusters: weaker than the exact assignment)"
        )
    return "assignment relaxation"


def lower_bound(problem: GtspProblem) -> float:
    """A valid lower bound on the optimal tour cost of ``problem`` (``np.inf``: no tour exists).

    One cluster: the tour is the self-loop of its cheapest vertex, so the bound is exact.
    """
    if problem.n_clusters == 1:
        members = np.asarray(problem.clusters[0])
        return float(np.min(problem.weights[members, members]))
    return assignment_bound(cluster_distance_matrix(problem))


@njit(cache=True)
def _contract(w: np.ndarray, cluster: np.ndarray, m: int) -> np.ndarray:  # pragma: no cover
    n = w.shape[0]
    d = np.full((m, m), np.inf)
    for u in range(n):
        row = d[cluster[u]]
        for v in range(n):
            x = w[u, v]
            if x < row[cluster[v]]:
                row[cluster[v]] = x
    return d


@njit(cache=True)
def _hungarian(a: np.ndarray) -> np.ndarray:  # pragma: no cover
    # Shortest augmenting paths with row/column potentials (Kuhn-Munkres, O(m^3) worst case).
    n = a.shape[0]
    inf = np.inf
    u = np.zeros(n + 1)
    v = np.zeros(n + 1)
    row_of_col = np.zeros(n + 1, dtype=np.int64)  # 1-based rows, 0 = free; column 0 is a sentinel
    way = np.zeros(n + 1, dtype=np.int64)
    minv = np.empty(n + 1)
    used = np.zeros(n + 1, dtype=np.bool_)
    for i in range(1, n + 1):
        row_of_col[0] = i
        j0 = 0
        for j in range(n + 1):  # (explicit loops: numba compiles slice fills slowly)
            minv[j] = inf
            used[j] = False
        while True:
            used[j0] = True
            i0 = row_of_col[j0]
            delta = inf
            j1 = 0
            for j in range(1, n + 1):
                if not used[j]:
                    cur = a[i0 - 1, j - 1] - u[i0] - v[j]
                    if cur < minv[j]:
                        minv[j] = cur
                        way[j] = j0
                    if minv[j] < delta:
                        delta = minv[j]
                        j1 = j
            for j in range(n + 1):
                if used[j]:
                    u[row_of_col[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if row_of_col[j0] == 0:
                break
        while j0 != 0:
            j1 = way[j0]
            row_of_col[j0] = row_of_col[j1]
            j0 = j1
    col_of_row = np.empty(n, dtype=np.int64)
    for j in range(1, n + 1):
        col_of_row[row_of_col[j] - 1] = j - 1
    return col_of_row
