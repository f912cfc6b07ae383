"""Lazy transit pricing: the closing solve, and the triangle-inequality spread of a detour."""

from __future__ import annotations

import numpy as np
import pytest

from mission_planner.coverage import lazy
from mission_planner.coverage.dubins import dubins_path
from mission_planner.coverage.graph import build_problem, entry_exit_arrays
from mission_planner.coverage.solvers import solve, tour_cost
from mission_planner.coverage.types import Pass, Pose

WALL_X = 100.0  # transits across this line pay a detour, as round a peninsula


class _WallTransits:
    """A transit model with a wall: crossing x = WALL_X costs a 400 m detour."""

    slack_m = 0.0

    def __init__(self, radius: float) -> None:
        self.radius = radius
        self.asked: list[tuple[Pose, Pose]] = []

    def length(self, a: Pose, b: Pose) -> float:
        self.asked.append((a, b))
        across = (a.x_m - WALL_X) * (b.x_m - WALL_X) < 0
        return sum(s.length_m for s in self.path(a, b)) + (400.0 if across else 0.0)

    def path(self, a: Pose, b: Pose):
        return dubins_path(a, b, self.radius)


def _passes() -> list[Pass]:
    # two columns of passes either side of the wall, 30 m apart
    xs = [10.0 + 30.0 * i for i in range(3)] + [130.0 + 30.0 * i for i in range(3)]
    return [Pass(i, int(x > WALL_X), (x, 0.0), (x, 300.0), 30.0) for i, x in enumerate(xs)]


def test_a_closing_solve_leaves_a_tour_whose_every_transit_was_priced_before_it(monkeypatch):
    monkeypatch.setattr(lazy, "MAX_ROUNDS", 1)  # the rounds run out at once
    monkeypatch.setattr(lazy, "EXTRA_ROUNDS", 0)
    passes, start, radius = _passes(), (0.0, -20.0), 10.0
    problem = build_problem(passes, start, radius)
    model = _WallTransits(radius)

    def solve_once(p, seconds, warm):
        return solve(p, "native", time_limit_s=seconds, seed=1, initial=warm, iterations=200)

    solution, rounds = lazy.solve_lazily(problem, passes, start, None, model, solve_once, 1.0)
    assert rounds.converged
    tour = np.asarray(solution.tour)
    entries, exits = entry_exit_arrays(passes)
    real = 0.0
    for u, v in zip(tour, np.roll(tour, -1), strict=True):
        a, b = lazy._edge_poses(int(u), int(v), entries, exits, start, start)
        real += model.length(a, b)
    # the solver's own objective for the tour it returned is the real cost: nothing was
    # priced after it
    assert tour_cost(problem.weights, tour) == pytest.approx(real)
    assert rounds.closing_round  # the first tour crossed the wall once too often
    assert solution.status == "feasible"
    assert solution.lower_bound is None or solution.lower_bound <= real + 1e-6


def test_a_detour_raises_its_neighbours_both_ways_from_the_transit_s_own_ends():
    passes = _passes()
    entries, exits = entry_exit_arrays(passes)
    weights = np.zeros((len(entries) + 1, len(entries) + 1))
    cells = np.repeat([p.cell_index for p in passes], 2)
    u, v = 5, 7  # pass 2 driven up (exit at its top) to pass 3 driven up (entry at its foot)
    real = 2000.0

    def everywhere(xy, cell, points, point_cells):
        return np.ones(len(points), dtype=bool)

    trees = lazy.pose_trees(exits, entries)
    lazy._spread(weights, exits, entries, trees, cells, u, v, real, 0.0, everywhere)
    x_u, e_v = exits[u - 1, :2], entries[v - 1, :2]
    assert (weights > 0).sum() > 10  # neighbours of the detour went up
    for r in range(len(exits)):
        for c in range(len(entries)):
            out = real - np.hypot(*(exits[r, :2] - x_u)) - np.hypot(*(entries[c, :2] - e_v))
            back = real - np.hypot(*(exits[r, :2] - e_v)) - np.hypot(*(entries[c, :2] - x_u))
            # never above what the triangle inequality allows from the priced transit's ends
            assert weights[r + 1, c + 1] <= max(out, back, 0.0) + 1e-9
