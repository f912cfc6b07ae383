"""The exact shore test against dense sampling, the bulk Dubins words against one by one, and
the navmesh's A* against a full Dijkstra."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import Point, box

from mission_planner.boat.shore_index import ShoreIndex
from mission_planner.boat.transits import WaterTransits
from mission_planner.boat.water import make_water
from mission_planner.coverage.dubins import dubins_paths
from mission_planner.coverage.types import Arc, Path, Pose, Straight
from mission_planner.geo import load_area
from tests.conftest import shared_lake

# a pond with an island and a peninsula: straights and turns meet its edges in every way
POND = (
    box(0, 0, 400, 300)
    .difference(box(150, 100, 220, 170))
    .difference(box(300, 0, 310, 200))
    .union(Point(0, 150).buffer(40))
)


def _random_paths(rng: np.random.Generator, n: int) -> list[tuple]:
    paths = []
    for _ in range(n):
        start = Pose(*rng.uniform([0, 0, -math.pi], [400, 300, math.pi]))
        if rng.random() < 0.5:
            piece = Straight(start, float(rng.uniform(0, 150)))
        else:
            turn = int(rng.choice([-1, 1]))
            piece = Arc(start, float(rng.uniform(2, 40)), turn, float(rng.uniform(0, 7)))
        rest = Straight(piece.end, float(rng.uniform(0, 60)))
        paths.append((piece, rest))
    return paths


def _sampled_inside(polygon, segments, spacing: float = 0.01) -> bool:
    xy = np.concatenate(Path(segments).sample(spacing))[:, :2]
    return bool(shapely.contains_xy(polygon, xy[:, 0], xy[:, 1]).all())


def test_exact_crossings_agree_with_centimetre_samples():
    index = ShoreIndex(POND)
    paths = _random_paths(np.random.default_rng(7), 600)
    disagree = 0
    for segments in paths:
        start = segments[0].start
        exact_inside = POND.contains(Point(start.x_m, start.y_m)) and not index.crosses(segments)
        sampled = _sampled_inside(POND, segments)
        assert not (exact_inside and not sampled), segments  # never safe where samples leave
        disagree += sampled and not exact_inside
    # the other way only by grazing a corner between two samples: a handful at most
    assert disagree <= 3


def test_lines_cross_is_crosses_of_each_straight():
    index = ShoreIndex(POND)
    rng = np.random.default_rng(3)
    p, q = rng.uniform([0, 0], [400, 300], (300, 2)), rng.uniform([0, 0], [400, 300], (300, 2))
    bulk = index.lines_cross(p, q)
    for i in range(len(p)):
        d = q[i] - p[i]
        one = Straight(Pose(p[i, 0], p[i, 1], math.atan2(d[1], d[0])), float(np.hypot(*d)))
        assert bulk[i] == index.crosses((one,))


def test_bulk_word_lengths_are_what_the_transit_model_finds_one_by_one():
    water = make_water(POND, 2.0, 5.0, 20.0, (50.0, 50.0))
    transits = WaterTransits(water, 5.0)
    rng = np.random.default_rng(11)
    starts = np.column_stack([rng.uniform(0, 400, 400), rng.uniform(0, 300, 400)])
    starts = np.column_stack([starts, rng.uniform(-math.pi, math.pi, 400)])
    ends = np.column_stack([starts[:, :2] + rng.normal(0, 40, (400, 2)), starts[:, 2] + 1.0])
    bulk = transits.word_lengths(starts, ends)
    for s, e, length in zip(starts, ends, bulk, strict=True):
        a, b = Pose(*s), Pose(*e)
        inside = water.inside(s[None, :2])[0]
        expected = next(
            (
                ell
                for ell, segs in dubins_paths(a, b, 5.0)
                if inside and not transits._shore.crosses(segs)
            ),
            math.inf,
        )
        assert length == pytest.approx(expected, abs=1e-9) or (
            math.isinf(length) and math.isinf(expected)
        )
    assert np.isfinite(bulk).sum() > 100 and np.isinf(bulk).sum() > 20  # both kinds tested


def test_a_star_route_costs_what_dijkstra_finds_on_a_real_reservoir():
    area = load_area(shared_lake("lake_jocassee_sc_nc"))
    water = make_water(area.polygon, 5.0, 8.0, 60.0, None)
    mesh = WaterTransits(water, 8.0).mesh
    rng = np.random.default_rng(5)
    inside = [xy for xy in rng.uniform(*np.reshape(water.routing.bounds, (2, 2)), (400, 2))]
    inside = [tuple(xy) for xy in inside if mesh.locate(tuple(xy)) is not None][:60]
    graph = mesh._graph
    for p, q in zip(inside[::2], inside[1::2], strict=False):
        src, dst = mesh.locate(p), mesh.locate(q)
        cost = dijkstra(graph, indices=src)[dst]
        route = mesh.shortest_path(p, q)
        assert (route is None) == math.isinf(cost)
        if route is not None and src != dst:
            chain, t = 0.0, dst  # the A* chain's cost, walked back through its predecessors
            while t != src:
                prev = mesh._scratch.pred[t]  # this thread's A* scratch
                chain += float(graph[prev, t])
                t = prev
            assert chain == pytest.approx(cost, rel=1e-9, abs=1e-6)
