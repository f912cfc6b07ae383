"""Node layers (Algorithm 3) and safe edges (Algorithm 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from mission_planner.blind import (
    THESIS_LAYERS,
    Layer,
    build_graph,
    configuration_space,
    make_nodes,
    predict_motion,
    scaled_layers,
)
from mission_planner.errors import InvalidOption


def test_layer_segments_are_evenly_spread_and_stay_off_the_corners():
    cs = configuration_space(box(0, 0, 10.6, 2.6), 0.3)  # walls of 10 m and 2 m
    nodes = make_nodes(cs.boundary, [Layer(3.0, 2.0)], 0.3)
    on_long = nodes.edge == int(np.argmax(cs.boundary.length))
    assert on_long.sum() == 5  # ceil((10 - 2m - 3) / 2) + 1 segments
    assert np.allclose(nodes.length, 3.0)
    starts = np.hypot(*(nodes.p[on_long] - cs.boundary.a[nodes.edge[on_long]]).T)
    assert np.all(np.diff(starts) <= 2.0 + 1e-12)
    assert starts.min() > 0 and starts.max() + 3.0 < 10.0
    assert nodes.size == 10  # the 2 m walls are too short for 3 m segments


def test_corner_layers_only_near_edge_ends_and_duplicates_go():
    cs = configuration_space(box(0, 0, 10.6, 2.6), 0.3)
    b = cs.boundary
    nodes = make_nodes(b, [Layer(0.5, 0.25, 1.0), Layer(0.5, 0.25, 1.0)], 0.3)
    s0 = np.hypot(*(nodes.p - b.a[nodes.edge]).T)
    s1 = np.hypot(*(nodes.q - b.a[nodes.edge]).T)
    far = np.minimum(s0, b.length[nodes.edge] - s1)
    assert far.max() <= 1.0 + 1e-9
    keys = {(e, round(x, 9)) for e, x in zip(nodes.edge, s0, strict=True)}
    assert len(keys) == nodes.size


def test_thesis_layers_scale_with_the_radius():
    assert scaled_layers(0.3) == THESIS_LAYERS
    big = scaled_layers(0.6)
    assert big[0].length_m == pytest.approx(6.0) and big[-1].corner_m == pytest.approx(0.6)
    with pytest.raises(InvalidOption):
        Layer(0.0, 1.0)


def test_every_edge_lands_inside_its_target_and_agrees_with_the_scalar_test(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    nodes = make_nodes(b, scaled_layers(0.3), 0.3)
    theta = math.radians(1.5)
    g = build_graph(b, nodes, theta)
    assert g.size > 100
    # Landing points lie on the target node.
    for land in (g.land_left, g.land_right):
        t = nodes.q[g.dst] - nodes.p[g.dst]
        lam = np.einsum("ij,ij->i", land - nodes.p[g.dst], t) / np.einsum("ij,ij->i", t, t)
        assert lam.min() >= -1e-12 and lam.max() <= 1 + 1e-12
    # The whole cone leaves the source wall.
    off = np.mod(g.action_rad - b.angle[nodes.edge[g.src]], 2 * np.pi)
    assert (off - theta).min() > 0 and (off + theta).max() < np.pi
    rng = np.random.default_rng(0)
    for e in rng.choice(g.size, 40, replace=False):
        s = g.src[e]
        m = predict_motion(b, nodes.p[s], nodes.q[s], nodes.edge[s], g.action_rad[e], theta)
        assert m.safe, m.reason
        assert m.target_edge == g.target_edge[e]
        assert np.allclose(m.land_left, g.land_left[e], atol=1e-9)
        assert np.allclose(m.land_right, g.land_right[e], atol=1e-9)


def test_no_trajectory_of_an_edge_touches_the_pillar(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    nodes = make_nodes(b, scaled_layers(0.3), 0.3)
    theta = math.radians(1.0)
    g = build_graph(b, nodes, theta)
    pillar = Polygon(cs.polygon.interiors[0])  # the pillar grown by r (C-space obstacle)
    bottom = (b.ring[nodes.edge[g.src]] == 0) & (np.abs(b.angle[nodes.edge[g.src]]) < 1e-9)
    top = (b.ring[g.target_edge] == 0) & (np.abs(np.abs(b.angle[g.target_edge]) - np.pi) < 1e-9)
    sel = np.flatnonzero(bottom & top)
    assert sel.size > 20
    rng = np.random.default_rng(2)
    y_top = b.a[g.target_edge[sel[0]], 1]
    for e in sel:
        s = g.src[e]
        lam = rng.uniform(0, 1, 30)
        lam[:2] = [0, 1]
        x = nodes.p[s] + lam[:, None] * (nodes.q[s] - nodes.p[s])
        phi = g.action_rad[e] + rng.uniform(-theta, theta, 30)
        phi[:2] = [g.action_rad[e] + theta, g.action_rad[e] - theta]
        t = (y_top - x[:, 1]) / np.sin(phi)
        end = x + t[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        lines = shapely.linestrings(np.stack([x, end], axis=1))
        assert not shapely.intersects(lines, pillar).any()
    # And straight up from under the pillar there is no edge at all.
    under = (nodes.p[g.src[sel], 0] > 2.3) & (nodes.q[g.src[sel], 0] < 3.7)
    steep = np.abs(g.action_rad[sel] - np.pi / 2) < math.radians(10)
    assert not np.any(under & steep)


def test_theta_out_of_range_is_refused(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    nodes = make_nodes(cs.boundary, scaled_layers(0.3), 0.3)
    with pytest.raises(InvalidOption, match="theta"):
        build_graph(cs.boundary, nodes, math.radians(50))
