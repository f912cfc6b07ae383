"""The Monte Carlo check: no violations for real plans, and it does catch broken geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mission_planner.blind import MODES, monte_carlo
from mission_planner.blind.simulate import _max_seg_dist2
from mission_planner.errors import InvalidOption


def _mc(res, planner="greedy", **kw):
    return monte_carlo(
        res.cspace.boundary,
        kw.pop("graph", res.graph),
        res.plans[planner].plan,
        res.start.xy_m,
        res.start.edge,
        res.radius_m,
        **kw,
    )


def test_greedy_plan_has_no_violations(brick_result):
    rep = _mc(brick_result, runs=500, seed=1, union_runs=2, coverage_check="every")
    assert rep.violations == 0 and rep.runs_with_violation == 0
    assert rep.steps == brick_result.plans["greedy"].n_actions
    assert rep.max_state_error_m < 1e-9
    # Extremal runs come close to the guaranteed boundary: the check is sharp, not slack.
    assert -1e-3 < rep.max_coverage_excess_m <= 1e-9
    assert set(rep.modes) == set(MODES) and sum(rep.modes.values()) == 500


def test_thesis_plan_has_no_violations(brick_result):
    rep = _mc(brick_result, "thesis", runs=60, seed=2, union_runs=1)
    assert rep.violations == 0


def test_a_larger_error_than_planned_is_caught(brick_result):
    # The robot's real error is 3x what the graph was built for: the claims must fail.
    g = brick_result.graph
    wrong = dataclasses.replace(g, theta_rad=3 * g.theta_rad)
    rep = _mc(brick_result, graph=wrong, runs=100, seed=3, union_runs=1)
    assert rep.state_violations > 0 and rep.coverage_violations > 0
    assert rep.runs_with_violation > 50


def test_an_over_claimed_ccr_is_caught(brick_result):
    # Claim the CCR of a robot 10 % larger than the one that drives: coverage must fail.
    rep = _mc(brick_result, runs=50, seed=4, union_runs=1, claim_radius_m=0.33)
    assert rep.coverage_violations > 0 and rep.union_violations > 0
    assert rep.state_violations == 0


def test_max_seg_dist_matches_brute_force():
    rng = np.random.default_rng(9)
    pts = rng.uniform(-2, 2, (17, 2))
    a = rng.uniform(-3, 3, (200, 2))
    b = a + rng.uniform(-2, 2, (200, 2))
    b[0] = a[0]
    got = np.sqrt(_max_seg_dist2(pts, a, b))
    ab = b - a
    want = []
    for i in range(200):
        l2 = ab[i] @ ab[i]
        t = np.clip(((pts - a[i]) @ ab[i]) / l2, 0, 1) if l2 > 0 else np.zeros(17)
        want.append(np.hypot(*(pts - a[i] - t[:, None] * ab[i]).T).max())
    assert np.allclose(got, want, atol=1e-12)


def test_runs_must_be_positive(brick_result):
    with pytest.raises(InvalidOption):
        _mc(brick_result, runs=0)


def test_theta_is_the_graphs(brick_result):
    assert math.isclose(brick_result.graph.theta_rad, math.radians(1.0))
