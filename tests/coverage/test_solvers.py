"""One contract suite for every GTSP solver in SOLVERS, on GTSPLIB and dubins/ instances.

Reference instances and their optimal values live in ``../shared/gtsplib`` (see its README);
tests that need them skip when that folder is absent. The native solver runs with an
iteration limit wherever a result is asserted, so those tests do not depend on machine speed.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from mission_planner.coverage.solvers import SOLVERS, GtspProblem, GtspSolution, solve, tour_cost
from mission_planner.coverage.solvers import exact as exact_solver
from mission_planner.coverage.solvers import native as native_solver
from mission_planner.coverage.solvers.lower_bound import (
    assignment_bound,
    cluster_distance_matrix,
    lower_bound,
)
from mission_planner.errors import InfeasiblePlan, InvalidOption, SolverGaveUp
from mission_planner.testing.gtsplib import read_gtsp, read_values

GTSPLIB = Path(__file__).resolve().parents[2].parent / "shared" / "gtsplib"
needs_gtsplib = pytest.mark.skipif(
    not (GTSPLIB / "values.csv").is_file(),
    reason=f"GTSPLIB reference instances not found at {GTSPLIB} (../shared/gtsplib)",
)
ALL_SOLVERS = sorted(SOLVERS)
# Iterations for every native run: 8x what the optima below need (seed 0), far inside the limit.
NATIVE_ITERATIONS = 2_000


def _path(name: str) -> Path:
    folder = GTSPLIB / "dubins" if name.startswith("dubins") else GTSPLIB
    return folder / f"{name}.gtsp"


@cache
def _instance(name: str) -> GtspProblem:
    return read_gtsp(_path(name))


@cache
def _values() -> dict[str, tuple[float, str]]:
    values = read_values(GTSPLIB / "values.csv")
    values.update(read_values(GTSPLIB / "dubins" / "values.csv"))
    return values


def _run(method: str, problem: GtspProblem, time_limit_s: float, seed: int = 0) -> GtspSolution:
    if method == "native":  # reproducible: stops on iterations, not on the clock
        return native_solver.solve(
            problem, time_limit_s=10 * time_limit_s, seed=seed, max_iterations=NATIVE_ITERATIONS
        )
    iterations = NATIVE_ITERATIONS if method == "exact" else None  # its native warm start
    return solve(problem, method, time_limit_s=time_limit_s, seed=seed, iterations=iterations)


def check_solution(problem: GtspProblem, sol: GtspSolution) -> None:
    """The contract every solver's answer keeps (numbered so a failure says which part)."""
    tour = np.asarray(sol.tour)
    cluster = problem.cluster_of()
    assert tour.ndim == 1 and len(tour) == problem.n_clusters, "1: one vertex per cluster"
    assert np.array_equal(np.sort(cluster[tour]), np.arange(problem.n_clusters)), (
        "2: every cluster exactly once"
    )
    assert cluster[tour[0]] == 0, "3: the tour starts in cluster 0"
    arcs = problem.weights[tour, np.roll(tour, -1)]
    assert np.all(np.isfinite(arcs)), "4: no missing (inf) arc on the tour"
    assert sol.cost == pytest.approx(tour_cost(problem.weights, tour), rel=1e-12), (
        "5: cost is the tour's cost"
    )
    assert sol.status in ("optimal", "feasible"), "6: status"
    if sol.lower_bound is not None:
        assert sol.lower_bound <= sol.cost + 1e-9 * abs(sol.cost), "7: lower bound <= cost"
    if sol.status == "optimal":
        assert sol.lower_bound is not None and sol.lower_bound == pytest.approx(sol.cost), (
            "8: a proof comes with its bound"
        )


def _random_problem(n_clusters: int, size: int, seed: int) -> GtspProblem:
    """Random integer weights; cluster 0 is one vertex (a coverage start), the rest ``size``."""
    rng = np.random.default_rng(seed)
    n = 1 + (n_clusters - 1) * size
    clusters = (np.array([0]), *np.arange(1, n).reshape(n_clusters - 1, size))
    return GtspProblem(
        weights=rng.integers(1, 100, size=(n, n)).astype(float), clusters=tuple(clusters)
    )


def _sparse_problem(seed: int) -> tuple[GtspProblem, float]:
    """A start vertex and 14 clusters of 2 where most arcs are missing; a hidden tour (cost 15)
    stays possible."""
    base = _random_problem(15, 2, seed)
    rng = np.random.default_rng(seed)
    w = base.weights + 1.0
    w[rng.random(w.shape) < 0.7] = np.inf
    order = np.concatenate([[0], 1 + rng.permutation(14)])
    hidden = np.array([base.clusters[k][rng.integers(len(base.clusters[k]))] for k in order])
    w[hidden, np.roll(hidden, -1)] = 1.0
    return GtspProblem(weights=w, clusters=base.clusters), 15.0


# ---------------------------------------------------------------------------------------------
# The contract, for every registered solver


@needs_gtsplib
@pytest.mark.parametrize("method", ALL_SOLVERS)
@pytest.mark.parametrize("name", ["11eil51", "35ftv170", "dubins_m12_0"])
def test_valid_tour_on_reference_instances(method: str, name: str) -> None:
    problem = _instance(name)
    sol = _run(method, problem, time_limit_s=1.0)
    check_solution(problem, sol)
    assert sol.cost >= _values()[name][0] - 1e-9 or _values()[name][1] != "optimal"
    assert sol.solver == method


@needs_gtsplib
@pytest.mark.parametrize("method", ALL_SOLVERS)
def test_same_seed_same_answer(method: str) -> None:
    problem = _instance("dubins_m8_0")
    a = _run(method, problem, time_limit_s=1.0, seed=3)
    b = _run(method, problem, time_limit_s=1.0, seed=3)
    check_solution(problem, a)
    assert a.cost == b.cost
    if method == "native":
        assert np.array_equal(a.tour, b.tour)


@pytest.mark.parametrize("method", ALL_SOLVERS)
def test_missing_arcs_are_never_used(method: str) -> None:
    problem, hidden_cost = _sparse_problem(seed=1)
    sol = _run(method, problem, time_limit_s=1.0)
    check_solution(problem, sol)
    assert sol.cost >= hidden_cost


@pytest.mark.parametrize("method", ALL_SOLVERS)
def test_no_tour_raises(method: str) -> None:
    problem = _random_problem(9, 2, seed=2)
    w = problem.weights.copy()
    w[:, problem.clusters[4]] = np.inf  # nothing can enter cluster 4
    with pytest.raises((SolverGaveUp, InfeasiblePlan)):
        _run(method, GtspProblem(weights=w, clusters=problem.clusters), time_limit_s=1.0)


@pytest.mark.parametrize("method", ALL_SOLVERS)
@pytest.mark.parametrize("m", [2, 3, 9])
def test_tiny_and_random_instances(method: str, m: int) -> None:
    problem = _random_problem(m, 3, seed=m)
    sol = _run(method, problem, time_limit_s=1.0)
    check_solution(problem, sol)


@pytest.mark.parametrize("method", ALL_SOLVERS)
def test_progress_is_reported_in_range(method: str) -> None:
    problem = _random_problem(12, 2, seed=5)
    seen: list[tuple[float, float | None]] = []
    solve(problem, method, time_limit_s=0.5, progress=lambda f, c: seen.append((f, c)))
    assert seen, "the solver never reported progress"
    assert all(0.0 <= f <= 1.0 for f, _ in seen)
    assert all(c is None or np.isfinite(c) for _, c in seen)


# ---------------------------------------------------------------------------------------------
# Known optima


@needs_gtsplib
@pytest.mark.parametrize(
    "name", ["11eil51", "14st70", "16pr76", "dubins_m8_0", "dubins_m15_0", "dubins_m20_0"]
)
def test_native_reaches_the_known_optimum(name: str) -> None:
    value, kind = _values()[name]
    assert kind == "optimal"
    problem = _instance(name)
    sol = _run("native", problem, time_limit_s=2.0)
    check_solution(problem, sol)
    assert sol.cost == value


@needs_gtsplib
@pytest.mark.parametrize("name", ["dubins_m8_0", "dubins_m10_0"])
def test_exact_proves_the_known_optimum(name: str) -> None:
    value, _ = _values()[name]
    problem = _instance(name)
    sol = exact_solver.solve(problem, time_limit_s=20.0, seed=0, max_iterations=NATIVE_ITERATIONS)
    check_solution(problem, sol)
    assert sol.status == "optimal"
    assert sol.cost == value
    assert sol.lower_bound == value


def test_native_proves_small_instances_by_enumeration() -> None:
    problem = _random_problem(7, 3, seed=7)
    sol = native_solver.solve(problem, time_limit_s=1.0)
    check_solution(problem, sol)
    assert sol.status == "optimal"
    exact = exact_solver.solve(problem, time_limit_s=5.0, max_iterations=NATIVE_ITERATIONS)
    assert sol.cost == exact.cost


def test_single_cluster() -> None:
    w = np.array([[3.0, 1.0], [1.0, 2.0]])
    problem = GtspProblem(weights=w, clusters=(np.array([0, 1]),))
    for method in ("native", "exact"):
        sol = solve(problem, method, time_limit_s=1.0)
        assert sol.tour.tolist() == [1] and sol.cost == 2.0 and sol.status == "optimal"


def test_exact_refuses_large_instances() -> None:
    n = exact_solver.MAX_VERTICES + 2
    problem = GtspProblem(weights=np.ones((n, n)), clusters=tuple(np.arange(n).reshape(-1, 2)))
    with pytest.raises(InvalidOption, match="native"):
        exact_solver.solve(problem, time_limit_s=1.0)


def test_native_handles_non_integer_weights() -> None:
    problem = _random_problem(20, 2, seed=9)
    w = problem.weights / 7.0
    sol = native_solver.solve(
        GtspProblem(weights=w, clusters=problem.clusters), time_limit_s=5.0, max_iterations=500
    )
    check_solution(GtspProblem(weights=w, clusters=problem.clusters), sol)


# ---------------------------------------------------------------------------------------------
# Lower bounds


@needs_gtsplib
def test_lower_bound_below_every_reference_value() -> None:
    names = [p.stem for p in sorted(GTSPLIB.glob("*.gtsp"))]
    names += [p.stem for p in sorted((GTSPLIB / "dubins").glob("*.gtsp"))]
    assert len(names) >= 50
    for name in names:
        bound = lower_bound(_instance(name))
        assert 0 < bound <= _values()[name][0], name


def test_lower_bound_is_exact_on_a_two_cycle() -> None:
    w = np.array([[0.0, 2.0, 9.0], [5.0, 0.0, 9.0], [9.0, 9.0, 0.0]])
    problem = GtspProblem(weights=w, clusters=(np.array([0]), np.array([1, 2])))
    assert lower_bound(problem) == 7.0


def test_assignment_bound_detects_a_cluster_without_exit() -> None:
    problem = _random_problem(5, 2, seed=4)
    w = problem.weights.copy()
    w[problem.clusters[2], :] = np.inf
    d = cluster_distance_matrix(GtspProblem(weights=w, clusters=problem.clusters))
    assert assignment_bound(d) == np.inf


def test_native_warm_start_is_never_worse_and_checked() -> None:
    problem = _random_problem(40, 2, seed=5)
    rng = np.random.default_rng(5)
    order = rng.permutation(40)
    start = np.array([problem.clusters[c][rng.integers(len(problem.clusters[c]))] for c in order])
    given = tour_cost(problem.weights, start)
    warm = native_solver.solve(problem, time_limit_s=5, max_iterations=0, initial=start)
    assert warm.cost <= given + 1e-9
    assert sorted(problem.cluster_of()[warm.tour]) == list(range(40))
    # from a tour no move improves, the descent has nothing to do
    best = native_solver.solve(problem, time_limit_s=20, seed=1, max_iterations=NATIVE_ITERATIONS)
    again = solve(problem, "native", time_limit_s=20, initial=best.tour, iterations=300)
    assert again.cost <= best.cost + 1e-9
    # solvers without a warm start ignore it
    ortools = solve(problem, "ortools", time_limit_s=10, initial=best.tour, iterations=30)
    assert ortools.cost >= best.lower_bound
    with pytest.raises(InvalidOption, match="visit each of the 40 clusters once"):
        native_solver.solve(problem, time_limit_s=1, initial=start[:-1])
    with pytest.raises(InvalidOption, match="visit each of the 40 clusters once"):
        native_solver.solve(problem, time_limit_s=1, initial=np.r_[start[:-1], start[0]])


def test_native_walks_side_by_side_give_the_best_of_their_seeds(monkeypatch) -> None:
    """On a big instance each core runs its own seeded walk; the answer is the shorter one,
    and with an iteration limit it is the same every time."""
    problem = _random_problem(native_solver._PARALLEL_MIN_CLUSTERS + 10, 2, seed=8)
    assert native_solver._walks(problem.n_clusters, None) == min(2, os.cpu_count() or 1)
    both = [native_solver.solve(problem, time_limit_s=60, seed=4, max_iterations=300)]
    both.append(native_solver.solve(problem, time_limit_s=60, seed=4, max_iterations=300))
    assert np.array_equal(both[0].tour, both[1].tour)
    monkeypatch.setattr(native_solver, "_walks", lambda m, limit: 1)
    alone = [
        native_solver.solve(problem, time_limit_s=60, seed=s, max_iterations=300) for s in (4, 5)
    ]
    walks = min(2, os.cpu_count() or 1)
    assert both[0].cost == pytest.approx(min(a.cost for a in alone[:walks]))
    check_solution(problem, both[0])
