"""Passes in, solved tour out: the dense GTSP for most lakes, spatial parts for the largest.

One function so every caller (the planner, several vehicles, benchmarks) gets the same choice
of graph, reduction, solver and lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mission_planner.coverage.graph import (
    WeightCache,
    build_problem,
    steps_from_tour,
    vertices_from_steps,
)
from mission_planner.coverage.lazy import LazyRounds, TransitModel, solve_lazily
from mission_planner.coverage.partition import (
    DENSE_MAX_PASSES,
    PART_MAX_PASSES,
    solve_in_parts,
    transit_lower_bound,
)
from mission_planner.coverage.reductions import reduce
from mission_planner.coverage.solvers import (
    WARM_STARTS,
    GtspProblem,
    GtspSolution,
    ProgressCallback,
    solve,
)
from mission_planner.coverage.solvers.lower_bound import bound_method
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.types import Pass, Path, Pose, Tour, TourStep
from mission_planner.errors import InfeasiblePlan, SolverGaveUp

__all__ = ["GEOMETRIC_BOUND", "SolvedTour", "solve_tour"]

#: The bound every tour has: each pass entered once, by at least its cheapest way in.
GEOMETRIC_BOUND = "geometric: the cheapest Dubins way into every pass"


@dataclass(frozen=True)
class SolvedTour:
    """A tour with how it was found: solver, mode (``dense`` or ``parts``) and solve time,
    and its path where the solve had to build it for the transit length (in parts, or with
    a transit model): callers take it rather than build it again (1 s on Hartwell's boat)."""

    tour: Tour
    solver: str
    mode: str
    solve_time_s: float
    lazy: LazyRounds | None = None
    bound_method: str = GEOMETRIC_BOUND
    path: Path | None = None


def solve_tour(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    *,
    solver: str,
    graph: str = "complete",
    time_limit_s: float = 10.0,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    dense_max_passes: int = DENSE_MAX_PASSES,
    transits: TransitModel | None = None,
    closed: bool = True,
    initial: tuple[TourStep, ...] | None = None,
    weights: WeightCache | None = None,
    iterations: int | None = None,
) -> SolvedTour:
    """The shortest tour the solver finds from ``start_xy`` over every pass and back (or, not
    ``closed``, ending wherever its last pass ends).

    With ``transits`` the edges the tour uses are priced by that model (lazy evaluation, see
    :mod:`.lazy`) until the tour uses only real transit lengths. ``initial`` (steps over
    these passes) is a tour a warm-starting solver begins from, on the whole lake (not in
    parts). ``weights`` carries the dense Dubins matrix from one call to the next.
    ``iterations`` bounds every solve by work (see :func:`.solvers.solve`).

    ``tour.lower_bound_m`` is the larger of the solver's own bound (when it has one) and the
    geometric bound of ``transit_lower_bound``: both are valid for the complete graph, so also
    for any reduction of it.
    """
    bound = transit_lower_bound(passes, start_xy, turn_radius_m, closed=closed)
    start = Pose(start_xy[0], start_xy[1], 0.0)
    if len(passes) > dense_max_passes:
        parts = solve_in_parts(
            passes,
            start_xy,
            turn_radius_m,
            solver=solver,
            graph=graph,
            time_limit_s=time_limit_s,
            seed=seed,
            progress=progress,
            transits=transits,
            max_part=min(PART_MAX_PASSES, dense_max_passes),  # no part above the dense limit
            closed=closed,
            iterations=iterations,
        )
        drive = None if transits is None else transits.path
        steps = parts.steps
        path = tour_to_path(Tour(start, steps, 0.0, closed=closed), passes, turn_radius_m, drive)
        tour = Tour(start, steps, path.transit_length_m, "feasible", bound, closed)
        return SolvedTour(
            tour, solver, "parts", parts.solver_time_s, parts.lazy, GEOMETRIC_BOUND, path
        )
    problem = build_problem(passes, start_xy, turn_radius_m, closed=closed, cache=weights)
    if graph != "complete":
        problem = reduce(problem, graph)

    spent = [0.0]  # solver seconds of the rounds before this one

    def solve_once(p: GtspProblem, seconds: float, warm: np.ndarray | None) -> GtspSolution:
        def report(fraction: float, best: float | None) -> None:  # of the whole limit
            assert progress is not None
            progress(min((spent[0] + fraction * seconds) / time_limit_s, 0.999), best)

        solution = solve(
            p,
            solver,
            time_limit_s=seconds,
            seed=seed,
            progress=None if progress is None else report,
            initial=warm,
            iterations=iterations,
        )
        spent[0] += solution.solve_time_s
        return solution

    warm = None if initial is None else vertices_from_steps(initial)
    lazy = None
    try:
        if transits is None:
            solution = solve_once(problem, time_limit_s, warm)
        else:
            solution, lazy = solve_lazily(
                problem,
                passes,
                start_xy,
                None,
                transits,
                solve_once,
                time_limit_s,
                price_returns=closed,
                initial=warm,
                warm=solver in WARM_STARTS,
            )
    except SolverGaveUp as exc:
        if graph == "complete":
            raise
        raise InfeasiblePlan(
            f"--graph {graph}: no tour found in the reduced graph ({exc}); "
            "use a larger Z or a less restrictive --graph"
        ) from None
    method = GEOMETRIC_BOUND
    if solution.lower_bound is not None and graph == "complete" and solution.lower_bound > bound:
        bound = solution.lower_bound
        method = _solver_bound_method(solution, problem.n_clusters)
    exact = lazy is None or (lazy.converged and not lazy.closing_round)
    status = solution.status if graph == "complete" and exact else "feasible"
    steps = steps_from_tour(solution.tour)
    transit, path = solution.cost, None
    if transits is not None:  # the last round's weights may still hold unpriced Dubins lengths
        drive = transits.path
        path = tour_to_path(Tour(start, steps, 0.0, closed=closed), passes, turn_radius_m, drive)
        transit = path.transit_length_m
    tour = Tour(start, steps, transit, status, bound, closed)
    seconds = solution.solve_time_s if lazy is None else lazy.solver_time_s
    return SolvedTour(tour, solution.solver, "dense", seconds, lazy, method, path)


def _solver_bound_method(solution: GtspSolution, n_clusters: int) -> str:
    if solution.status == "optimal":
        return f"the {solution.solver} solver's proof of optimality"
    if solution.solver == "native":
        return bound_method(n_clusters)
    return f"the {solution.solver} solver's bound"
