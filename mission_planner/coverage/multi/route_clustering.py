"""Route clustering (DCRC): one tour over every pass, cut into K vehicle routes, each re-solved.

Solving one GTSP over all passes and then sharing the tour gives every vehicle a piece of a
good global order, so the pieces fit together with little wasted transit. The cut is the exact
min-max k-split of :mod:`.split`. Each piece is then solved again as its own small GTSP from
the start: the cut only chose where pieces end, and a piece's best order can differ once it
starts and ends at the launch point. A re-solved piece is kept only when it is shorter.
"""

from __future__ import annotations

import time

import numpy as np

from mission_planner.coverage.graph import build_problem
from mission_planner.coverage.multi.common import check_inputs, map_largest_first, time_share
from mission_planner.coverage.multi.executor import Executor, default_executor
from mission_planner.coverage.multi.result import MultiPlan, vehicle_plan
from mission_planner.coverage.multi.routes import (
    GroupJob,
    GroupRoute,
    best_directions,
    solve_group,
    sub_problem,
)
from mission_planner.coverage.multi.split import split_tour
from mission_planner.coverage.solvers import GtspProblem, solve
from mission_planner.coverage.types import Pass, Tour
from mission_planner.errors import InvalidOption, SolverGaveUp

__all__ = ["REOPTIMISE_SHARE", "route_clustering"]

#: Fraction of the time limit that the re-solves of all pieces share, by their pass counts.
REOPTIMISE_SHARE = 0.5


def route_clustering(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    vehicles: int,
    *,
    solver: str = "ortools",
    time_limit_s: float = 10.0,
    seed: int = 0,
    executor: Executor | None = None,
    problem: GtspProblem | None = None,
    tour: Tour | None = None,
    reoptimise: bool = True,
) -> MultiPlan:
    """Plan ``vehicles`` routes from ``start_xy`` by cutting one tour over all ``passes``.

    ``problem`` and ``tour`` let a caller that already solved the single-vehicle plan reuse it
    (``problem`` must be the complete or a reduced graph of exactly these passes and start);
    otherwise both are computed here, the tour with ``time_limit_s``. The re-solves of the
    pieces share ``REOPTIMISE_SHARE * time_limit_s`` and run on ``executor`` (default:
    processes). ``planning_time_s`` covers only the work done in this call.
    """
    check_inputs(passes, vehicles, time_limit_s)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    clock = t0

    def lap(stage: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[stage] = timings.get(stage, 0.0) + now - clock
        clock = now

    n = len(passes)
    if problem is None:
        problem = build_problem(passes, start_xy, turn_radius_m)
        lap("graph")
    if problem.n_vertices != 2 * n + 1:
        raise InvalidOption(
            f"the given problem has {problem.n_vertices} vertices, but {n} passes need {2 * n + 1}"
        )
    weights = problem.weights
    if tour is None:
        solution = solve(problem, solver, time_limit_s=time_limit_s, seed=seed)
        order = (np.asarray(solution.tour[1:], dtype=np.int64) - 1) // 2
        lap("solve")
    else:
        order = np.array([s.pass_index for s in tour.steps], dtype=np.int64)
    if sorted(order.tolist()) != list(range(n)):
        raise InvalidOption("the tour to split must visit every pass exactly once")
    coverage = np.array([p.length_m for p in passes])
    _, base_transit = best_directions(weights, order)
    split = split_tour(weights, order, coverage, vehicles)
    lap("split")

    routes = [
        GroupRoute(piece, rev, transit, "feasible")
        for piece, rev, transit in zip(split.pieces, split.reverse, split.transit_m, strict=True)
    ]
    if reoptimise and len(routes) > 1:
        routes = _reoptimise(
            routes, weights, start_xy, turn_radius_m, solver, time_limit_s, seed, executor
        )
        lap("reoptimise")
    plans = tuple(
        vehicle_plan(k, start_xy, route, passes, turn_radius_m) for k, route in enumerate(routes)
    )
    lap("path")
    return MultiPlan(
        method="route",
        vehicles_requested=vehicles,
        vehicles=plans,
        planning_time_s=time.perf_counter() - t0,
        timings_s=timings,
        base_tour_length_m=base_transit + float(coverage.sum()),
    )


def _reoptimise(
    routes: list[GroupRoute],
    weights: np.ndarray,
    start_xy: tuple[float, float],
    turn_radius_m: float,
    solver: str,
    time_limit_s: float,
    seed: int,
    executor: Executor | None,
) -> list[GroupRoute]:
    """Each piece with two or more passes solved again on its own; the shorter route wins."""
    n = sum(len(r.pass_ids) for r in routes)
    budget = REOPTIMISE_SHARE * time_limit_s
    todo = [k for k, r in enumerate(routes) if len(r.pass_ids) > 1]
    jobs = [
        GroupJob(
            pass_ids=routes[k].pass_ids,
            start_xy=start_xy,
            turn_radius_m=turn_radius_m,
            solver=solver,
            time_limit_s=time_share(budget, len(routes[k].pass_ids), n),
            seed=seed + 1 + k,
            weights=sub_problem(weights, routes[k].pass_ids),
        )
        for k in todo
    ]
    try:
        found = map_largest_first(
            executor or default_executor(), solve_group, jobs, lambda j: len(j.pass_ids)
        )
    except SolverGaveUp:  # a reduced graph can leave a piece with no tour of its own
        return routes
    out = list(routes)
    for k, again in zip(todo, found, strict=True):
        if again.transit_m < routes[k].transit_m:
            out[k] = again
    return out
