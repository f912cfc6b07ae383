"""The GTSP graph of a coverage plan and the path built from a tour."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.graph import (
    WeightCache,
    build_problem,
    entry_exit_arrays,
    steps_from_tour,
)
from mission_planner.coverage.solvers import solve
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.types import COVERAGE, Pass, Pose, Tour, TourStep
from mission_planner.testing.checks import (
    check_path,
    check_path_drives_passes,
    check_tour_visits_every_pass,
)


def _passes(n: int, spacing: float = 20.0, length: float = 200.0) -> list[Pass]:
    return [Pass(i, 0, (i * spacing, 0.0), (i * spacing, length), spacing) for i in range(n)]


def test_vertices_and_weights():
    passes = _passes(4)
    problem = build_problem(passes, (-50.0, -50.0), 15.0)
    assert problem.n_vertices == 9 and problem.n_clusters == 5
    assert [list(c) for c in problem.clusters[1:]] == [[1, 2], [3, 4], [5, 6], [7, 8]]
    entries, exits = entry_exit_arrays(passes)
    # pass 0 up exits at its top heading north; pass 1 down enters at its top heading south
    assert exits[0] == pytest.approx([0.0, 200.0, math.pi / 2])
    assert entries[3][:2] == pytest.approx([20.0, 200.0])
    assert entries[3][2] % (2 * math.pi) == pytest.approx(3 * math.pi / 2)
    want = dubins_lengths(exits[0:1], entries[3:4], 15.0)[0]
    assert problem.weights[1, 4] == pytest.approx(want)
    assert np.all(np.isinf(np.diag(problem.weights)[1:]))


def test_weight_cache_reuses_unmoved_ends_and_equals_a_fresh_build():
    """Passes re-cut, dropped and reordered between builds: the cached matrix is the one built
    from scratch, every time, and a new radius starts afresh."""
    passes = _passes(12)
    cache = WeightCache()
    rng = np.random.default_rng(3)
    for radius in (15.0, 15.0, 15.0, 9.0):
        fresh = build_problem(passes, (-50.0, -50.0), radius, closed=False)
        cached = build_problem(passes, (-50.0, -50.0), radius, closed=False, cache=cache)
        np.testing.assert_array_equal(cached.weights, fresh.weights)
        moved = rng.choice(len(passes), 3, replace=False)
        passes = [
            Pass(k, 0, p.a, (p.b[0], p.b[1] - 7.0) if p.index in moved else p.b, p.width_m)
            for k, p in enumerate(passes[2:][::-1] + passes[:1])  # one dropped
        ]


def test_tour_path_is_continuous_and_drives_each_pass_once():
    passes = _passes(6)
    start = (-30.0, -40.0)
    problem = build_problem(passes, start, 12.0)
    solution = solve(problem, "ortools", iterations=30)
    tour = Tour(Pose(*start, 0.0), steps_from_tour(solution.tour), solution.cost)
    path = tour_to_path(tour, passes, 12.0)
    check_tour_visits_every_pass(tour, passes)
    check_path(path, 12.0)
    check_path_drives_passes(path, tour, passes)
    assert path.coverage_length_m == pytest.approx(6 * 200.0)
    # the transit length the solver optimised is what the path really drives
    assert path.transit_length_m == pytest.approx(solution.cost, rel=1e-9)
    first, last = path.segments[0].start, path.segments[-1].end
    assert (first.x_m, first.y_m) == pytest.approx(start)
    assert (last.x_m, last.y_m) == pytest.approx(start, abs=1e-6)


def test_boustrophedon_order_is_found_for_wide_passes():
    # passes 40 m apart with a 15 m radius: the optimal tour alternates directions (U-turns)
    passes = _passes(5, spacing=40.0)
    problem = build_problem(passes, (0.0, -10.0), 15.0)
    solution = solve(problem, "ortools", iterations=30)
    steps = steps_from_tour(solution.tour)
    reverses = [s.reverse for s in steps]
    assert all(a != b for a, b in itertools.pairwise(reverses))


def test_steps_mapping():
    assert steps_from_tour(np.array([0, 3, 2, 6])) == (
        TourStep(1, False),
        TourStep(0, True),
        TourStep(2, True),
    )


def test_coverage_segments_are_tagged():
    passes = _passes(2)
    tour = Tour(Pose(0.0, -10.0, 0.0), (TourStep(0, False), TourStep(1, True)), 0.0)
    path = tour_to_path(tour, passes, 10.0)
    assert sum(1 for s in path.segments if s.kind == COVERAGE) == 2
