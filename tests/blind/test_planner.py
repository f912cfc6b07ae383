"""Plans: round trips from the start node, both planners, shortening, the registry."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from mission_planner.blind import PLANNERS, make_plan, reachability, shorten
from mission_planner.blind.planner import _Coverage, _usable_edges
from mission_planner.errors import InvalidOption


def _bfs(n, src, dst, start):
    adj = [[] for _ in range(n)]
    for s, t in zip(src, dst, strict=True):
        adj[s].append(t)
    dist = [-1] * n
    dist[start] = 0
    dq = deque([start])
    while dq:
        v = dq.popleft()
        for w in adj[v]:
            if dist[w] < 0:
                dist[w] = dist[v] + 1
                dq.append(w)
    return np.array(dist)


def test_reachability_matches_a_plain_bfs(brick_result):
    g = brick_result.graph
    reach = reachability(g, brick_result.start_node)
    n = g.nodes.size
    assert np.array_equal(reach.dist_from, _bfs(n, g.src, g.dst, brick_result.start_node))
    assert np.array_equal(reach.dist_to, _bfs(n, g.dst, g.src, brick_result.start_node))
    for node in np.flatnonzero(reach.dist_from > 0)[:50]:
        path = reach.path_from_start(g, int(node))
        assert len(path) == reach.dist_from[node] and g.dst[path[-1]] == node


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_plans_are_chains_of_round_trips_from_the_start_node(brick_result, name):
    g = brick_result.graph
    plan = brick_result.plans[name].plan
    start = brick_result.start_node
    assert plan.n_trips > 10
    assert g.src[plan.edges[0]] == start and g.dst[plan.edges[-1]] == start
    assert np.array_equal(g.dst[plan.edges[:-1]], g.src[plan.edges[1:]])
    for trip, cover in zip(plan.trips(), plan.coverage_edges, strict=True):
        assert g.src[trip[0]] == start and g.dst[trip[-1]] == start and cover in trip


def test_greedy_matches_the_thesis_coverage_with_a_much_shorter_plan(brick_result):
    thesis = brick_result.plans["thesis"]
    greedy = brick_result.plans["greedy"]
    assert greedy.ccr_fraction >= thesis.ccr_fraction - 0.01
    assert greedy.n_actions < 0.5 * thesis.n_actions


def test_shortening_keeps_every_covered_cell(brick_result):
    res = brick_result
    g, grid = res.graph, res.grid
    reach = reachability(g, res.start_node)
    cov = _Coverage(g, grid, res.radius_m, _usable_edges(g, reach))
    long_plan = res.plans["thesis"].plan
    short = shorten(long_plan, cov)
    assert short.n_actions < long_plan.n_actions
    before = np.zeros(grid.size, bool)
    after = np.zeros(grid.size, bool)
    for t in long_plan.trips():
        before[cov.trip_cells(t)] = True
    for t in short.trips():
        after[cov.trip_cells(t)] = True
    assert np.array_equal(before, after)


def test_unknown_planner_lists_the_choices(brick_result):
    res = brick_result
    with pytest.raises(InvalidOption, match="greedy, thesis"):
        make_plan(res.graph, res.grid, res.radius_m, res.start_node, "annealing")
