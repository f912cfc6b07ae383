"""Ray shooting: against shapely, with and without the culling hint."""

from __future__ import annotations

import numpy as np
import shapely

from mission_planner.blind import configuration_space, shoot_ray
from mission_planner.blind.rays import candidate_edges


def _reference(cs, origin, angle):
    """First boundary point along the ray, by shapely (slow, exact enough)."""
    far = origin + 100.0 * np.array([np.cos(angle), np.sin(angle)])
    hit = shapely.LineString([origin, far]).intersection(cs.polygon.boundary)
    pts = shapely.get_coordinates(hit)
    d = np.hypot(*(pts - origin).T)
    return pts[np.argmin(np.where(d > 1e-9, d, np.inf))]


def test_hits_match_shapely_from_interior_points(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    rng = np.random.default_rng(3)
    pts = shapely.get_coordinates(shapely.points(rng.uniform([0, 0], [6, 4], size=(400, 2))))
    pts = pts[shapely.contains_xy(cs.polygon, *pts.T)][:100]
    ang = rng.uniform(0, 2 * np.pi, pts.shape[0])
    hits = shoot_ray(cs.boundary, pts, ang)
    assert (hits.edge >= 0).all()
    for o, a, h in zip(pts, ang, hits.point, strict=True):
        assert np.allclose(h, _reference(cs, o, a), atol=1e-9)
    # The hit lies on the edge it names.
    b = cs.boundary
    e = hits.edge
    cross = (hits.point[:, 0] - b.a[e, 0]) * b.unit[e, 1] - (hits.point[:, 1] - b.a[e, 1]) * b.unit[
        e, 0
    ]
    assert np.abs(cross).max() < 1e-9


def test_skip_ignores_the_wall_the_robot_stands_on(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    k = int(np.argmax(b.length))
    origin = 0.5 * (b.a[k] + b.b[k])
    inward = b.angle[k] + np.pi / 2
    hit = shoot_ray(b, origin[None], np.array([inward]), skip=k)
    assert hit.edge[0] != k and hit.distance[0] > 0.5


def test_culled_shooting_equals_full_shooting_even_when_the_hint_is_wrong(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    tree = shapely.STRtree(b.lines())
    rng = np.random.default_rng(5)
    origins = np.column_stack([rng.uniform(0.5, 1.5, 500), rng.uniform(0.5, 3.5, 500)])
    ang = rng.uniform(-0.3, 0.3, 500)
    full = shoot_ray(b, origins, ang)
    for reach in (0.5, 2.0, 10.0):  # 0.5 m is far too short: many rays must be re-shot
        cand = candidate_edges(b, origins, ang, reach, tree, ref_angle=0.0)
        assert cand.size < b.size
        culled = shoot_ray(b, origins, ang, candidates=cand, reach=reach)
        assert np.array_equal(culled.edge, full.edge)
        assert np.allclose(culled.point, full.point, atol=0, rtol=0)
