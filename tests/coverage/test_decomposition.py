"""Boustrophedon cells: monotone, disjoint, and together exactly the polygon."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import MultiPolygon, Polygon, box

from mission_planner.coverage.decomposition import cells_as_polygons, decompose
from mission_planner.geo import load_area
from mission_planner.testing.checks import check_cells, check_monotone
from tests.conftest import GEODATA, shared_lake


def _cells(poly: MultiPolygon, angle: float) -> list[Polygon]:
    return [c.polygon for c in cells_as_polygons(decompose(poly, angle))]


def test_convex_polygon_is_one_cell():
    poly = MultiPolygon([box(0, 0, 100, 50)])
    assert len(decompose(poly, math.pi / 2)) == 1


def test_u_shape_splits_where_the_sweep_does():
    u = box(0, 0, 200, 150).difference(box(60, 40, 140, 150))
    # passes along y (vertical): vertical lines cut the U once, so it is a single monotone cell
    assert len(_cells(MultiPolygon([u]), math.pi / 2)) == 1
    # passes along x: the sweep meets the bay, one arm continues the base's cell, one starts anew
    cells = _cells(MultiPolygon([u]), 0.0)
    assert len(cells) == 2
    check_cells(cells, MultiPolygon([u]))
    for c in cells:
        check_monotone(c, 0.0)


def test_two_holes_field():
    area = load_area(GEODATA / "thesis_two_holes.geojson")
    for deg in (0.0, 30.0, 90.0, 137.0):
        angle = math.radians(deg)
        cells = _cells(area.polygon, angle)
        check_cells(cells, area.polygon)
        for c in cells:
            check_monotone(c, angle)


@pytest.mark.parametrize("lake", ["lake_murray_sc", "lake_hartwell_sc_ga"])
def test_real_outlines_decompose_exactly(lake):
    area = load_area(shared_lake(lake))
    outline = area.simplified(6.0)  # the planner's tolerance at 60 m swath
    angle = math.radians(23.0)
    cells = _cells(outline, angle)
    check_cells(cells, outline, rel_tol=1e-6)
    for c in cells[:: max(1, len(cells) // 150)]:
        check_monotone(c, angle, samples=16)


def test_full_resolution_hartwell_decomposes():
    area = load_area(shared_lake("lake_hartwell_sc_ga"))
    mono = decompose(area.polygon, 0.4)
    total = sum(c.area for c in mono)
    assert abs(total - area.area_m2) < 1e-6 * area.area_m2
