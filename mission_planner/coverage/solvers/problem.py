"""The generalized TSP every solver takes, and the answer every solver gives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["GtspProblem", "GtspSolution", "ProgressCallback", "tour_cost"]

# progress(fraction_done in [0, 1], best cost so far or None)
ProgressCallback = Callable[[float, float | None], None]


@dataclass(frozen=True)
class GtspProblem:
    """Visit exactly one vertex of every cluster on a closed tour of least total weight.

    ``weights[u, v]`` is the directed cost of going from vertex u to vertex v; ``np.inf`` means
    there is no such edge (a reduction removed it). ``clusters[k]`` holds the vertex ids of
    cluster k; the clusters partition ``range(len(weights))``. Cluster 0 is where tours are
    reported to start (for coverage it is the single start/end vertex).
    """

    weights: np.ndarray
    clusters: tuple[np.ndarray, ...]
    #: A lower bound on the optimal cost already proved, for these weights or for lower ones
    #: (lazy rounds only raise weights): a solver may take it instead of proving its own.
    known_lower_bound: float | None = None

    def __post_init__(self) -> None:
        w = self.weights
        if w.ndim != 2 or w.shape[0] != w.shape[1]:
            raise ValueError(f"weights must be a square matrix, got shape {w.shape}")
        seen = np.zeros(w.shape[0], dtype=int)
        for c in self.clusters:
            if len(c) == 0:
                raise ValueError("every cluster needs at least one vertex")
            seen[np.asarray(c)] += 1
        if not np.all(seen == 1):
            raise ValueError("clusters must partition the vertices (each vertex in exactly one)")

    @property
    def n_vertices(self) -> int:
        return int(self.weights.shape[0])

    @property
    def n_clusters(self) -> int:
        return len(self.clusters)

    def cluster_of(self) -> np.ndarray:
        """Cluster index of every vertex, as an int array."""
        out = np.empty(self.n_vertices, dtype=np.int64)
        for k, c in enumerate(self.clusters):
            out[np.asarray(c)] = k
        return out


@dataclass(frozen=True)
class GtspSolution:
    """A tour as vertex ids (one per cluster, starting in cluster 0), its cost and its status.

    ``status`` is "optimal" only when the solver proved it; ``lower_bound`` is a valid lower
    bound on the optimal cost when the solver has one.
    """

    tour: np.ndarray
    cost: float
    status: Literal["optimal", "feasible"]
    lower_bound: float | None
    solve_time_s: float
    solver: str


def tour_cost(weights: np.ndarray, tour: np.ndarray) -> float:
    """Cost of the closed tour ``tour`` (vertex ids) under ``weights``."""
    t = np.asarray(tour)
    return float(weights[t, np.roll(t, -1)].sum())
