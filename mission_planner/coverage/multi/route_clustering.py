"""Route clustering (DCRC): one tour over every pass, cut into K vehicle routes, each re-solved.

Solving one GTSP over all passes and then sharing the tour gives every vehicle a piece of a
good global order, so the pieces fit together with little wasted transit. The cut is the exact
min-max k-split of :mod:`.split`. Each piece is then solved again as its own small GTSP from
the start: the cut only chose where pieces end, and a piece's best order can differ once it
starts and ends at the launch point. A re-solved piece is kept only when it is shorter.

Memory stays linear in passes above ``dense_max_passes``: the single tour and every re-solve go
through :func:`~mission_planner.coverage.solve_tour.solve_tour` (spatial parts for big ones),
and the cut reads only the 8n transits along the tour (:func:`.routes.dubins_legs`).
"""

from __future__ import annotations

import time

import numpy as np

from mission_planner.coverage.multi.common import check_inputs, map_largest_first, time_share
from mission_planner.coverage.multi.executor import Executor, default_executor
from mission_planner.coverage.multi.result import MultiPlan, vehicle_plan
from mission_planner.coverage.multi.routes import (
    GroupJob,
    GroupRoute,
    TourLegs,
    directions_along,
    dubins_legs,
    legs_from_weights,
    solve_group,
)
from mission_planner.coverage.multi.split import split_legs
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.solve_tour import solve_tour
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
    dense_max_passes: int = DENSE_MAX_PASSES,
    iterations: int | None = None,
) -> MultiPlan:
    """Plan ``vehicles`` routes from ``start_xy`` by cutting one tour over all ``passes``.

    ``problem`` and ``tour`` let a caller that already solved the single-vehicle plan reuse it
    (``problem`` must be the complete or a reduced graph of exactly these passes and start;
    its weights then price the cut). Otherwise the tour comes from ``solve_tour`` with
    ``time_limit_s`` (in parts above ``dense_max_passes``). The re-solves of the pieces share
    ``REOPTIMISE_SHARE * time_limit_s`` and run on ``executor`` (default: processes).
    ``planning_time_s`` covers only the work done in this call.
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
    if problem is not None and problem.n_vertices != 2 * n + 1:
        raise InvalidOption(
            f"the given problem has {problem.n_vertices} vertices, but {n} passes need {2 * n + 1}"
        )
    order, base_mode = _base_order(
        passes,
        start_xy,
        turn_radius_m,
        problem,
        tour,
        solver,
        time_limit_s,
        seed,
        dense_max_passes,
        iterations,
    )
    lap("solve")
    if sorted(order.tolist()) != list(range(n)):
        raise InvalidOption("the tour to split must visit every pass exactly once")
    coverage = np.array([p.length_m for p in passes])
    legs: TourLegs = (
        legs_from_weights(problem.weights, order)
        if problem is not None
        else dubins_legs(passes, order, start_xy, turn_radius_m)
    )
    _, base_transit = directions_along(legs)
    split = split_legs(legs, order, coverage, vehicles)
    lap("split")

    routes = [
        GroupRoute(piece, rev, transit, "feasible")
        for piece, rev, transit in zip(split.pieces, split.reverse, split.transit_m, strict=True)
    ]
    modes: tuple[str, ...] = ()
    if reoptimise and len(routes) > 1:
        routes, modes = _reoptimise(
            routes,
            passes,
            start_xy,
            turn_radius_m,
            solver,
            time_limit_s,
            seed,
            executor,
            dense_max_passes,
            iterations,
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
        solve_modes=(base_mode, *modes),
    )


def _base_order(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    problem: GtspProblem | None,
    tour: Tour | None,
    solver: str,
    time_limit_s: float,
    seed: int,
    dense_max_passes: int,
    iterations: int | None,
) -> tuple[np.ndarray, str]:
    """The single tour's pass order, and how it was found ("given", "dense" or "parts")."""
    if tour is not None:
        return np.array([s.pass_index for s in tour.steps], dtype=np.int64), "given"
    if problem is not None:
        solution = solve(
            problem, solver, time_limit_s=time_limit_s, seed=seed, iterations=iterations
        )
        return (np.asarray(solution.tour[1:], dtype=np.int64) - 1) // 2, "dense"
    solved = solve_tour(
        passes,
        start_xy,
        turn_radius_m,
        solver=solver,
        time_limit_s=time_limit_s,
        seed=seed,
        dense_max_passes=dense_max_passes,
        iterations=iterations,
    )
    return np.array([s.pass_index for s in solved.tour.steps], dtype=np.int64), solved.mode


def _reoptimise(
    routes: list[GroupRoute],
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    solver: str,
    time_limit_s: float,
    seed: int,
    executor: Executor | None,
    dense_max_passes: int,
    iterations: int | None = None,
) -> tuple[list[GroupRoute], tuple[str, ...]]:
    """Each piece with two or more passes solved again on its own; the shorter route wins.

    Also returns how the re-solves ran ("dense" or "parts"), one word each, sorted.
    """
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
            passes=tuple(passes[i] for i in routes[k].pass_ids),
            dense_max_passes=dense_max_passes,
            iterations=iterations,
        )
        for k in todo
    ]
    try:
        found = map_largest_first(
            executor or default_executor(), solve_group, jobs, lambda j: len(j.pass_ids)
        )
    except SolverGaveUp:  # a piece with no tour of its own keeps the cut's order
        return routes, ()
    out = list(routes)
    for k, again in zip(todo, found, strict=True):
        if again.transit_m < routes[k].transit_m:
            out[k] = again
    return out, tuple(sorted({r.mode for r in found}))
