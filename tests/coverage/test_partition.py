"""Solving in spatial parts (large lakes) and the geometric transit lower bound."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.graph import build_problem
from mission_planner.coverage.partition import solve_in_parts, split_passes, transit_lower_bound
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.solvers import tour_cost
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.types import Pass, Pose, Tour
from mission_planner.geo import load_area
from mission_planner.testing.checks import check_path, check_tour_visits_every_pass
from tests.conftest import GEODATA


@pytest.fixture(scope="module")
def lake_passes():
    area = load_area(GEODATA / "sample_lake.geojson")
    angle = math.radians(80.0)
    return make_passes(decompose(area.simplified(3.0), angle), 30.0)


def test_parts_partition_the_passes(lake_passes):
    parts = split_passes(lake_passes, 20)
    assert all(len(p) <= 20 for p in parts)
    assert sorted(np.concatenate(parts).tolist()) == list(range(len(lake_passes)))


def test_tour_in_parts_is_a_valid_continuous_tour(lake_passes):
    start = (462200.0, 3789850.0)
    parts = solve_in_parts(
        lake_passes, start, 25.0, solver="ortools", time_limit_s=10.0, iterations=30, max_part=25
    )
    assert parts.lazy is None  # no transit model, no rounds and no pricing
    tour = Tour(Pose(*start, 0.0), parts.steps, 0.0)
    check_tour_visits_every_pass(tour, lake_passes)
    path = tour_to_path(tour, lake_passes, 25.0)
    check_path(path, 25.0)
    assert path.transit_length_m >= transit_lower_bound(lake_passes, start, 25.0)


def _brute_force_transit(passes, start, radius):
    problem = build_problem(passes, start, radius)
    best = math.inf
    for order in itertools.permutations(range(len(passes))):
        for dirs in itertools.product((0, 1), repeat=len(passes)):
            tour = np.array([0] + [1 + 2 * i + d for i, d in zip(order, dirs, strict=True)])
            best = min(best, tour_cost(problem.weights, tour))
    return best


@pytest.mark.parametrize("seed", range(6))
def test_lower_bound_is_below_the_optimum(seed):
    rng = np.random.default_rng(seed)
    passes = []
    for i in range(5):
        a = rng.uniform(-100, 100, 2)
        h = rng.uniform(0, 2 * math.pi)
        length = rng.uniform(5, 80)
        passes.append(
            Pass(i, 0, tuple(a), (a[0] + length * math.cos(h), a[1] + length * math.sin(h)), 10.0)
        )
    start = tuple(rng.uniform(-150, 150, 2))
    radius = float(rng.uniform(5, 30))
    optimum = _brute_force_transit(passes, start, radius)
    bound = transit_lower_bound(passes, start, radius, k=2)
    assert 0 < bound <= optimum + 1e-9


def test_solve_tour_reports_a_bound_and_chooses_parts_above_the_limit(lake_passes):
    start = (462200.0, 3789850.0)
    dense = solve_tour(lake_passes, start, 25.0, solver="ortools", iterations=30)
    parts = solve_tour(
        lake_passes, start, 25.0, solver="ortools", iterations=30, dense_max_passes=10
    )
    assert dense.mode == "dense" and parts.mode == "parts"
    for solved in (dense, parts):
        assert 0 < solved.tour.lower_bound_m <= solved.tour.transit_length_m
        assert solved.tour.status == "feasible"
