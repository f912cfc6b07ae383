"""C-space erosion and its discretised, oriented boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from mission_planner.blind import configuration_space
from mission_planner.errors import InvalidGeometry, InvalidOption


def test_box_erodes_to_a_smaller_box_with_four_long_walls():
    cs = configuration_space(box(0, 0, 4, 3), 0.5)
    b = cs.boundary
    assert b.size == 4  # collinear buffer vertices are merged into whole walls
    assert sorted(np.round(b.length, 9)) == [2.0, 2.0, 3.0, 3.0]
    assert cs.polygon.equals_exact(box(0.5, 0.5, 3.5, 2.5), 1e-9) or cs.polygon.equals(
        box(0.5, 0.5, 3.5, 2.5)
    )


def test_c_lies_left_of_every_edge_including_holes(pillar_room):
    cs = configuration_space(pillar_room, 0.3)
    b = cs.boundary
    mid = 0.5 * (b.a + b.b)
    left = np.stack([-b.unit[:, 1], b.unit[:, 0]], axis=1)
    inside = shapely.contains_xy(cs.polygon, *(mid + 1e-6 * left).T)
    outside = shapely.contains_xy(cs.polygon, *(mid - 1e-6 * left).T)
    assert inside.all() and not outside.any()
    assert set(np.unique(b.ring)) == {0, 1}


def test_pillar_corners_become_arcs_of_radius_r(pillar_room):
    r = 0.3
    cs = configuration_space(pillar_room, r, quad_segs=16)
    hole = cs.boundary.a[cs.boundary.ring == 1]
    # Every hole vertex is exactly r from the pillar (chord ends lie on the true arc).
    d = shapely.distance(shapely.points(hole), box(2.5, 1.5, 3.5, 2.5))
    assert np.allclose(d, r, atol=1e-9)
    assert hole.shape[0] > 4 * 8


def test_component_holding_the_start_is_kept():
    dumbbell = box(0, 0, 2, 2).union(box(2, 0.9, 3, 1.1)).union(box(3, 0, 5, 2))
    left = configuration_space(dumbbell, 0.3, start_xy_m=(0.3, 1.0))
    right = configuration_space(dumbbell, 0.3, start_xy_m=(4.7, 1.0))
    assert left.polygon.centroid.x < 2 < 3 < right.polygon.centroid.x


@pytest.mark.parametrize("radius", [0, -1, math.nan, math.inf])
def test_bad_radius_is_an_invalid_option(radius):
    with pytest.raises(InvalidOption, match="radius"):
        configuration_space(box(0, 0, 1, 1), radius)


def test_no_room_for_the_robot_is_invalid_geometry():
    with pytest.raises(InvalidGeometry, match="smaller --radius"):
        configuration_space(box(0, 0, 1, 1), 0.6)


def test_invalid_polygon_is_rejected():
    bowtie = Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    with pytest.raises(InvalidGeometry, match="invalid"):
        configuration_space(bowtie, 0.1)
