"""Exact GTSP by OR-Tools CP-SAT: one circuit over all vertices, unvisited ones on self-loops.

This is the only CP-SAT import. Each vertex gets a self-loop literal; when it is true the vertex
is off the tour. Every cluster has exactly one vertex on it. ``AddCircuit`` then makes the
chosen arcs a single cycle through the visited vertices. Arcs inside a cluster and missing arcs
(``np.inf``) are left out of the model.

CP-SAT needs integer costs. If every finite weight is an integer (GTSPLIB, the dubins/
instances) it uses them as they are, so "optimal" and the bound are exact. Otherwise the
weights are scaled (x1000 by default: millimetres for metre weights) and rounded. "optimal"
then means optimal for the rounded costs, which is within half a scaled unit per arc of the
true optimum. The reported ``lower_bound`` stays a valid bound for the float costs: the rounding
can lower the cost of any tour by at most 0.5 per arc, m arcs in all, and that much is taken off
CP-SAT's bound. The search starts from the native solver's tour as a hint. It is meant for small
instances (proofs, tests, reference values). Above ``MAX_VERTICES`` it refuses and points to
the native solver.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from ortools.sat.python import cp_model

from mission_planner.coverage.solvers import native
from mission_planner.coverage.solvers.lower_bound import lower_bound
from mission_planner.coverage.solvers.problem import (
    GtspProblem,
    GtspSolution,
    ProgressCallback,
    tour_cost,
)
from mission_planner.errors import InfeasiblePlan, InvalidOption, SolverGaveUp

__all__ = ["MAX_VERTICES", "solve"]

MAX_VERTICES = 400
"""Largest instance (vertices) the exact model accepts; its size grows as vertices squared."""

_SCALE = 1000.0  # integer cost units per weight unit when the weights are not all integers
_MAX_COST = 2.0**40  # largest scaled arc cost; keeps m * cost far inside CP-SAT's int64
_NATIVE_SHARE = 0.2  # share of the time limit spent on the native warm start ...
_NATIVE_MAX_S = 2.0  # ... but at most this long


def solve(
    problem: GtspProblem,
    *,
    time_limit_s: float = 10.0,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    num_workers: int = 2,
    max_iterations: int | None = None,
) -> GtspSolution:
    """The optimal tour if CP-SAT proves it within ``time_limit_s``, else the best one found.

    ``max_iterations`` bounds the native warm start by work (CP-SAT itself stops at its proof
    or the time limit).

    ``lower_bound`` is the larger of CP-SAT's proved bound and the assignment bound. Raises
    :class:`InvalidOption` above ``MAX_VERTICES`` vertices, :class:`InfeasiblePlan` when no
    tour exists, :class:`SolverGaveUp` when none was found in time.
    """
    t0 = time.perf_counter()
    n, m = problem.n_vertices, problem.n_clusters
    if n > MAX_VERTICES:
        raise InvalidOption(
            f"the exact solver takes at most {MAX_VERTICES} vertices, this graph has {n}; "
            "use --solver native for large instances"
        )
    if time_limit_s <= 0:
        raise InvalidOption(f"time limit must be > 0 s, got {time_limit_s}")
    if num_workers < 1:
        raise InvalidOption(f"num_workers must be >= 1, got {num_workers}")
    bound = lower_bound(problem)
    if not np.isfinite(bound):
        raise InfeasiblePlan(
            f"no tour exists over these {m} clusters: the missing arcs leave some cluster "
            "without a way in or out; relax the graph reduction"
        )
    warm = _warm_start(problem, time_limit_s, seed, max_iterations)
    if warm is not None and warm.status == "optimal":
        return dataclasses.replace(warm, solve_time_s=time.perf_counter() - t0, solver="exact")

    w = problem.weights
    cluster = problem.cluster_of()
    costs, scale, exact = _integer_costs(w)
    model = cp_model.CpModel()
    arcs: list[tuple[int, int, cp_model.IntVar]] = []
    arc_lit: dict[tuple[int, int], cp_model.IntVar] = {}
    lits: list[cp_model.IntVar] = []
    coeffs: list[int] = []
    usable = np.isfinite(w) & (cluster[:, None] != cluster[None, :])
    for u, v in zip(*np.nonzero(usable), strict=True):
        lit = model.new_bool_var(f"x{u}_{v}")
        arcs.append((int(u), int(v), lit))
        arc_lit[int(u), int(v)] = lit
        lits.append(lit)
        coeffs.append(int(costs[u, v]))
    skip = [model.new_bool_var(f"skip{v}") for v in range(n)]
    arcs.extend((v, v, skip[v]) for v in range(n))
    model.add_circuit(arcs)
    for members in problem.clusters:
        model.add_exactly_one([skip[int(v)].Not() for v in members])
    model.minimize(cp_model.LinearExpr.weighted_sum(lits, coeffs))
    if warm is not None:
        _hint(model, warm.tour, arc_lit, skip)

    solver = cp_model.CpSolver()
    remaining = time_limit_s - (time.perf_counter() - t0)
    solver.parameters.max_time_in_seconds = max(0.1, remaining)
    solver.parameters.num_workers = num_workers
    solver.parameters.random_seed = int(seed) % (2**31)
    solver.parameters.linearization_level = 2
    callback = _Progress(progress, t0, time_limit_s, scale)
    status = solver.solve(model, callback)
    if status == cp_model.INFEASIBLE:
        raise InfeasiblePlan(f"CP-SAT proved that no tour exists over these {m} clusters")
    cp_bound = solver.best_objective_bound
    if np.isfinite(cp_bound):
        slack = 0.0 if exact else 0.5 * m
        bound = max(bound, (cp_bound - slack) / scale)
    best: np.ndarray | None = None
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        best = _read_tour(solver, arc_lit, skip, cluster, n)
    if warm is not None and (best is None or warm.cost < tour_cost(w, best)):
        best = warm.tour
    if best is None:
        raise SolverGaveUp(
            f"CP-SAT found no tour over {m} clusters in {time_limit_s:g} s; allow more time "
            "(--time-limit) or use --solver native"
        )
    cost = tour_cost(w, best)
    proved = status == cp_model.OPTIMAL and abs(cost - solver.objective_value / scale) <= (
        0.0 if exact else 0.5 * m / scale
    )
    return GtspSolution(
        tour=best,
        cost=cost,
        status="optimal" if proved else "feasible",
        lower_bound=min(bound, cost) if proved else bound,
        solve_time_s=time.perf_counter() - t0,
        solver="exact",
    )


def _warm_start(
    problem: GtspProblem, time_limit_s: float, seed: int, max_iterations: int | None
) -> GtspSolution | None:
    budget = min(_NATIVE_SHARE * time_limit_s, _NATIVE_MAX_S)
    try:
        return native.solve(problem, time_limit_s=budget, seed=seed, max_iterations=max_iterations)
    except SolverGaveUp:
        return None


def _integer_costs(w: np.ndarray) -> tuple[np.ndarray, float, bool]:
    """Integer arc costs, the scale used, and whether they equal scale * weight exactly."""
    finite = np.isfinite(w)
    vals = w[finite]
    top = float(np.abs(vals).max()) if vals.size else 1.0
    if np.all(vals == np.round(vals)) and top <= _MAX_COST:
        scale = 1.0
    else:
        scale = min(_SCALE, _MAX_COST / max(top, 1e-300))
    scaled = np.where(finite, w, 0.0) * scale
    costs = np.rint(scaled).astype(np.int64)
    exact = bool(np.all(costs[finite] == scaled[finite]))
    return costs, scale, exact


def _hint(
    model: cp_model.CpModel,
    tour: np.ndarray,
    arc_lit: dict[tuple[int, int], cp_model.IntVar],
    skip: list[cp_model.IntVar],
) -> None:
    on = {(int(a), int(b)) for a, b in zip(tour, np.roll(tour, -1), strict=True)}
    visited = {int(v) for v in tour}
    for key, lit in arc_lit.items():
        model.add_hint(lit, key in on)
    for v, lit in enumerate(skip):
        model.add_hint(lit, v not in visited)


def _read_tour(
    solver: cp_model.CpSolver,
    arc_lit: dict[tuple[int, int], cp_model.IntVar],
    skip: list[cp_model.IntVar],
    cluster: np.ndarray,
    n: int,
) -> np.ndarray:
    succ = np.full(n, -1, dtype=np.int64)
    for (u, v), lit in arc_lit.items():
        if solver.boolean_value(lit):
            succ[u] = v
    start = next(v for v in range(n) if cluster[v] == 0 and not solver.boolean_value(skip[v]))
    tour = [start]
    while succ[tour[-1]] != start:
        tour.append(int(succ[tour[-1]]))
    return np.asarray(tour, dtype=np.int64)


class _Progress(cp_model.CpSolverSolutionCallback):
    """Reports each improving CP-SAT solution through the caller's progress callback."""

    def __init__(
        self, progress: ProgressCallback | None, t0: float, time_limit_s: float, scale: float
    ) -> None:
        super().__init__()
        self._progress = progress
        self._t0 = t0
        self._limit = time_limit_s
        self._scale = scale

    def on_solution_callback(self) -> None:
        if self._progress is not None:
            frac = min(1.0, (time.perf_counter() - self._t0) / self._limit)
            self._progress(frac, self.objective_value / self._scale)
