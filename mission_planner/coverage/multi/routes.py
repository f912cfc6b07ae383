"""One vehicle's route over a subset of the passes: vertex ids, best directions, one GTSP solve.

Pass ids here are positions in the plan's list of passes, and vertex ids are those of the full
problem (:mod:`mission_planner.coverage.graph`: 0 = start, 1 + 2i = pass i up, 2 + 2i = down).
:func:`solve_group` is the unit of work the executors run; it is a module-level function of one
picklable argument so that it can run in another process.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mission_planner.coverage.graph import build_problem
from mission_planner.coverage.solvers import GtspProblem, solve
from mission_planner.coverage.types import Pass

__all__ = [
    "GroupJob",
    "GroupRoute",
    "best_directions",
    "pass_vertices",
    "solve_group",
    "sub_problem",
]


def pass_vertices(pass_ids: np.ndarray | list[int] | tuple[int, ...]) -> np.ndarray:
    """(m, 2) vertex ids of the passes: column 0 driven up, column 1 driven down."""
    ids = np.asarray(pass_ids, dtype=np.int64).reshape(-1)
    return np.column_stack([1 + 2 * ids, 2 + 2 * ids])


def best_directions(
    weights: np.ndarray, pass_ids: np.ndarray | list[int] | tuple[int, ...]
) -> tuple[np.ndarray, float]:
    """Directions (True = down) and transit length of the passes driven in this order.

    The vehicle leaves vertex 0 and comes back to it. For a fixed order the best direction of
    every pass is a shortest path through a layered graph of two vertices per pass (Viterbi),
    exact in O(m); solvers and tour cuts leave directions that this can only improve.
    """
    ids = np.asarray(pass_ids, dtype=np.int64).reshape(-1)
    m = len(ids)
    if m == 0:
        return np.zeros(0, dtype=bool), 0.0
    v = pass_vertices(ids)
    cost = weights[0, v[0]].astype(float)
    steps = weights[v[:-1, :, None], v[1:, None, :]]  # (m - 1, from direction, to direction)
    back = np.zeros((max(m - 1, 0), 2), dtype=np.int8)
    for k in range(m - 1):
        via = cost[:, None] + steps[k]
        back[k] = np.argmin(via, axis=0)
        cost = via[back[k], (0, 1)]
    cost = cost + weights[v[-1], 0]
    d = int(np.argmin(cost))
    total = float(cost[d])
    down = np.empty(m, dtype=bool)
    down[-1] = d == 1
    for k in range(m - 2, -1, -1):
        d = int(back[k, d])
        down[k] = d == 1
    return down, total


def sub_problem(weights: np.ndarray, pass_ids: tuple[int, ...]) -> np.ndarray:
    """The full problem's weights restricted to the start and these passes, renumbered locally.

    Local pass k (vertices 1 + 2k, 2 + 2k) is ``pass_ids[k]``: the same layout as
    :func:`~mission_planner.coverage.graph.build_problem` on those passes, without recomputing
    a single Dubins length.
    """
    idx = np.concatenate([[0], pass_vertices(pass_ids).reshape(-1)])
    return weights[np.ix_(idx, idx)]


def _clusters(m: int) -> tuple[np.ndarray, ...]:
    return (np.array([0]),) + tuple(np.array([1 + 2 * i, 2 + 2 * i]) for i in range(m))


@dataclass(frozen=True)
class GroupJob:
    """One vehicle's GTSP: its passes (global ids), where it starts, and how to solve it.

    Exactly one of ``passes`` (the Pass values, in ``pass_ids`` order: the worker builds the
    Dubins matrix itself, which parallelises that too) and ``weights`` (a slice of an existing
    full matrix, from :func:`sub_problem`) is given.
    """

    pass_ids: tuple[int, ...]
    start_xy: tuple[float, float]
    turn_radius_m: float
    solver: str
    time_limit_s: float
    seed: int
    passes: tuple[Pass, ...] | None = None
    weights: np.ndarray | None = None


@dataclass(frozen=True)
class GroupRoute:
    """A vehicle's passes in driving order with directions, and its transit length (metres)."""

    pass_ids: tuple[int, ...]
    reverse: tuple[bool, ...]
    transit_m: float
    status: Literal["optimal", "feasible"]
    graph_time_s: float = 0.0
    solve_time_s: float = 0.0


def solve_group(job: GroupJob) -> GroupRoute:
    """Solve one vehicle's GTSP from the start, then re-choose the directions exactly."""
    t0 = time.perf_counter()
    m = len(job.pass_ids)
    if (job.passes is None) == (job.weights is None):
        raise ValueError("GroupJob needs exactly one of passes and weights")
    if job.weights is not None:
        weights = job.weights
    else:
        assert job.passes is not None
        weights = build_problem(list(job.passes), job.start_xy, job.turn_radius_m).weights
    t1 = time.perf_counter()
    status: Literal["optimal", "feasible"] = "optimal"  # one pass: the direction DP is exact
    local = np.arange(m)
    if m > 1:
        problem = GtspProblem(weights=weights, clusters=_clusters(m))
        solution = solve(problem, job.solver, time_limit_s=job.time_limit_s, seed=job.seed)
        local = (np.asarray(solution.tour[1:], dtype=np.int64) - 1) // 2
        status = solution.status
    down, transit = best_directions(weights, local)
    return GroupRoute(
        pass_ids=tuple(job.pass_ids[int(k)] for k in local),
        reverse=tuple(bool(x) for x in down),
        transit_m=transit,
        status=status,
        graph_time_s=t1 - t0,
        solve_time_s=time.perf_counter() - t1,
    )
