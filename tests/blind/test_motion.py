"""One motion: the covered region (Theorem 2) by brute force, the safety test, the bound."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from mission_planner.blind import (
    bound_distance,
    configuration_space,
    coverable_region,
    motion_ccr,
    plan_ccr,
    predict_motion,
)


def _trajectories(p, q, pl, pr, n, rng):
    """Segments from points of [p, q] to points of [p', q'] (every possible trajectory ends so)."""
    s = rng.uniform(0, 1, n)
    t = rng.uniform(0, 1, n)
    s[:4] = [0, 0, 1, 1]
    t[:4] = [0, 1, 0, 1]
    a = p + s[:, None] * (q - p)
    b = pr + t[:, None] * (pl - pr)
    return a, b


def _dist(points, a, b):
    """(n_points, n_segments) distances."""
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    return np.array([shapely.distance(lines, shapely.Point(v)) for v in points])


@pytest.fixture
def square_motion():
    """A motion across a 1 m square: [p, q] at the bottom, landing [p', q'] at the top."""
    p, q = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    left, right = np.array([-0.05, 1.0]), np.array([1.05, 1.0])  # q' (from p), p' (from q)
    return p, q, left, right


def test_ccr_is_within_r_of_every_trajectory(square_motion):
    p, q, left, right = square_motion
    r = 0.6
    ccr = motion_ccr(p, q, left, right, r)
    assert not ccr.is_empty
    rng = np.random.default_rng(0)
    a, b = _trajectories(p, q, left, right, 300, rng)
    inside = shapely.get_coordinates(ccr)
    grid = rng.uniform([-0.1, 0], [1.1, 1], size=(3000, 2))
    inside = np.vstack([inside, grid[shapely.contains_xy(ccr, *grid.T)]])
    assert _dist(inside, a, b).max() <= r + 1e-12


def test_diagonal_stadia_of_the_issue_text_would_over_claim(square_motion):
    # Stad(p, p') ∩ Stad(q, q') with p' landing from q are the diagonals: a point near their
    # crossing is within r of both, yet a trajectory hugging one side passes far from it.
    p, q, left, right = square_motion
    r = 0.3
    diag = shapely.buffer(shapely.LineString([p, right]), r).intersection(
        shapely.buffer(shapely.LineString([q, left]), r)
    )
    a, b = _trajectories(p, q, left, right, 300, np.random.default_rng(1))
    assert _dist(shapely.get_coordinates(diag), a, b).max() > r + 0.1
    ours = motion_ccr(p, q, left, right, r)
    assert ours.is_empty or _dist(shapely.get_coordinates(ours), a, b).max() <= r + 1e-12


def test_predict_motion_across_a_room_is_safe_and_lands_where_expected():
    cs = configuration_space(box(0, 0, 6, 4), 0.3)
    b = cs.boundary
    k = int(np.flatnonzero(np.abs(b.angle) < 1e-9)[0])  # the bottom wall, pointing +x
    m = predict_motion(b, [2.0, 0.3], [3.0, 0.3], k, math.pi / 2, math.radians(2))
    assert m.safe, m.reason
    spread = 3.4 * math.tan(math.radians(2))
    assert m.land_left == pytest.approx((2.0 - spread, 3.7), abs=1e-12)
    assert m.land_right == pytest.approx((3.0 + spread, 3.7), abs=1e-12)


def test_predict_motion_rejects_a_pillar_in_the_way(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    k = int(np.flatnonzero((b.ring == 0) & (np.abs(b.angle) < 1e-9))[0])
    # Straight up from under the pillar's edge: part of the cone hits the pillar.
    m = predict_motion(b, [2.3, 0.3], [2.8, 0.3], k, math.pi / 2, math.radians(1))
    assert not m.safe
    # Sideways toward a corner region with the cone leaving the wall: still a clean landing?
    grazing = predict_motion(b, [2.3, 0.3], [2.8, 0.3], k, math.radians(0.5), math.radians(1))
    assert not grazing.safe and "wall" in grazing.reason


def test_bound_distance_formula():
    assert bound_distance(0.3, math.radians(45)) == pytest.approx(0.6)
    t = math.tan(math.radians(1))
    assert bound_distance(0.3, math.radians(1)) == pytest.approx(0.3 * (t + 1) / t)


def test_coverable_region_of_a_big_room_is_a_frame():
    room = box(0, 0, 40, 40)
    theta = math.radians(3)
    reg = coverable_region(room, 0.3, theta)
    d = bound_distance(0.3, theta)
    assert reg.area == pytest.approx(40 * 40 - (40 - 2 * d) ** 2, rel=1e-6)


def test_plan_ccr_stays_inside_the_bound(open_room_3deg):
    res = open_room_3deg
    assert 0.5 < res.bound_fraction < 0.95  # the bound really cuts here
    for rep in res.plans.values():
        assert rep.ccr_fraction > 0.1
        outside = rep.ccr.difference(res.bound_region).area
        assert outside <= 1e-9 * res.cspace.environment.area
        union = plan_ccr(res.graph, rep.plan, res.radius_m)
        assert union.area >= rep.ccr.area - 1e-9
