"""GTSP through OR-Tools routing, one mandatory disjunction per cluster (sole OR-Tools import)."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from ortools.constraint_solver import pywrapcp, routing_enums_pb2

from mission_planner.coverage.solvers.problem import (
    GtspProblem,
    GtspSolution,
    ProgressCallback,
    tour_cost,
)
from mission_planner.errors import SolverGaveUp

__all__ = ["solve"]

_SCALE = 1000.0  # integer arc costs in millimetres (for metre weights)
_PENALTY_FREE = -1  # OR-Tools: a disjunction with no penalty is mandatory


def solve(
    problem: GtspProblem,
    *,
    time_limit_s: float = 10.0,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    solution_limit: int | None = None,
) -> GtspSolution:
    """Best tour found by guided local search within ``time_limit_s``.

    ``seed`` is accepted for the common signature; routing search is deterministic for a given
    model, but a time limit makes the result depend on machine speed: ``solution_limit`` stops
    each search after that many solutions instead (the time limit still caps it).

    Routing needs one depot node, so the tour is anchored at a vertex of the smallest cluster;
    when that cluster has several vertices, each is tried as the anchor with a share of the time.
    """
    del seed
    t0 = time.perf_counter()
    anchor_cluster = min(range(problem.n_clusters), key=lambda k: len(problem.clusters[k]))
    anchors = [int(v) for v in problem.clusters[anchor_cluster]]
    best: np.ndarray | None = None
    best_cost = np.inf
    for i, anchor in enumerate(anchors):
        share = (time_limit_s - (time.perf_counter() - t0)) / (len(anchors) - i)
        report = None
        if progress is not None:
            done = i / len(anchors)

            def report(t0: float = time.perf_counter(), share: float = share, done: float = done):
                elapsed = time.perf_counter() - t0
                progress(done + min(elapsed / share, 1.0) / len(anchors), None)

        tour = _solve_anchored(
            problem, anchor, anchor_cluster, max(share, 0.05), report, solution_limit
        )
        if tour is None:
            continue
        cost = tour_cost(problem.weights, tour)
        if cost < best_cost:
            best, best_cost = tour, cost
        if progress is not None:
            progress((i + 1) / len(anchors), best_cost)
    if best is None:
        raise SolverGaveUp(
            f"OR-Tools found no tour over {problem.n_clusters} clusters in {time_limit_s:g} s; "
            "allow more time (--time-limit) or use a less restrictive --graph"
        )
    return GtspSolution(
        tour=_rotate_to_cluster0(problem, best),
        cost=float(best_cost),
        status="feasible",
        lower_bound=None,
        solve_time_s=time.perf_counter() - t0,
        solver="ortools",
    )


def _solve_anchored(
    problem: GtspProblem,
    anchor: int,
    anchor_cluster: int,
    time_limit_s: float,
    on_solution: Callable[[], None] | None,
    solution_limit: int | None = None,
) -> np.ndarray | None:
    w = problem.weights
    n = problem.n_vertices
    finite = np.isfinite(w)
    cost = np.where(finite, np.rint(np.where(finite, w, 0.0) * _SCALE), 0).astype(np.int64)
    manager = pywrapcp.RoutingIndexManager(n, 1, anchor)
    routing = pywrapcp.RoutingModel(manager)

    # a matrix registered natively: a Python callback would be called per arc evaluation
    callback = routing.RegisterTransitMatrix(cost.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(callback)
    for k, members in enumerate(problem.clusters):
        nodes = [int(v) for v in members]
        if k == anchor_cluster:
            for v in nodes:  # the other vertices of the anchor's cluster are never visited:
                if v != anchor:  # optional (a free disjunction), then forced off
                    index = manager.NodeToIndex(v)
                    routing.AddDisjunction([index], 0)
                    routing.solver().Add(routing.ActiveVar(index) == 0)
            continue
        routing.AddDisjunction([manager.NodeToIndex(v) for v in nodes], _PENALTY_FREE, 1)
    for u in range(n):
        missing = np.flatnonzero(~finite[u])
        if len(missing) == 0 or (u != anchor and _inactive(problem, u, anchor, anchor_cluster)):
            continue
        next_var = routing.NextVar(manager.NodeToIndex(u))
        for v in missing:
            if v != u:
                target = routing.End(0) if v == anchor else manager.NodeToIndex(int(v))
                next_var.RemoveValue(target)

    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(max(50, int(time_limit_s * 1000)))
    params.log_search = False
    if solution_limit is not None:
        params.solution_limit = max(1, solution_limit)
    if on_solution is not None:
        routing.AddAtSolutionCallback(on_solution)
    solution = routing.SolveWithParameters(params)
    if solution is None:
        return None
    tour = []
    index = routing.Start(0)
    while not routing.IsEnd(index):
        tour.append(manager.IndexToNode(index))
        index = solution.Value(routing.NextVar(index))
    return np.array(tour, dtype=np.int64)


def _inactive(problem: GtspProblem, u: int, anchor: int, anchor_cluster: int) -> bool:
    return u in set(int(v) for v in problem.clusters[anchor_cluster]) and u != anchor


def _rotate_to_cluster0(problem: GtspProblem, tour: np.ndarray) -> np.ndarray:
    cluster = problem.cluster_of()[tour]
    first = int(np.flatnonzero(cluster == 0)[0])
    return np.roll(tour, -first)
