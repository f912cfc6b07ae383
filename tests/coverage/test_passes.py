"""Passes: no wider than the swath, and their segments cover every point of their cell."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon, box

from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.verify import buffer_lines
from mission_planner.geo import load_area
from tests.conftest import GEODATA, SHARED_LAKES, shared_lake


def _covered(passes, swath):
    return shapely.union_all(
        shapely.buffer([LineString([p.a, p.b]) for p in passes], swath / 2, quad_segs=32)
    )


def test_rectangle_passes_are_even_and_exact():
    poly = MultiPolygon([box(0, 0, 100, 40)])
    passes = make_passes(decompose(poly, math.pi / 2), 30.0)
    assert len(passes) == 4
    assert all(p.width_m == pytest.approx(25.0) for p in passes)
    xs = sorted(p.a[0] for p in passes)
    assert xs == pytest.approx([12.5, 37.5, 62.5, 87.5])
    # the segment stops where the half-swath disc still reaches the corners: y in [r', 40 - r']
    reach = math.sqrt(15.0**2 - 12.5**2)
    for p in passes:
        lo, hi = sorted((p.a[1], p.b[1]))
        assert lo == pytest.approx(reach) and hi == pytest.approx(40 - reach)
    assert poly.difference(_covered(passes, 30.0)).area < 1e-3


def test_segments_are_no_longer_than_needed():
    # shortening a pass by 1 m at either end must uncover part of its strip
    tri = MultiPolygon([Polygon([(0, 0), (60, 0), (30, 80)])])
    passes = make_passes(decompose(tri, math.pi / 2), 20.0)
    for p in passes:
        strip = box(p.a[0] - p.width_m / 2, -1, p.a[0] + p.width_m / 2, 81).intersection(tri)
        full = strip.difference(_covered([p], 20.0)).area
        assert full < 1e-3 * strip.area
        dy = 1.0 if p.b[1] > p.a[1] else -1.0
        shorter = type(p)(p.index, p.cell_index, (p.a[0], p.a[1] + dy), p.b, p.width_m)
        assert strip.difference(_covered([shorter], 20.0)).area > 1e-3


@pytest.mark.parametrize("swath", [60.0, 285.0])
def test_sample_lake_fully_covered(swath):
    area = load_area(GEODATA / "sample_lake.geojson")
    outline = area.simplified(0.1 * swath)
    angle = math.radians(70.0)
    passes = make_passes(decompose(outline, angle), swath)
    assert all(p.width_m <= swath + 1e-9 for p in passes)
    missed = area.polygon.difference(_covered(passes, swath)).area
    assert missed / area.area_m2 < 1e-4


@pytest.mark.parametrize("lake", SHARED_LAKES or ["lake_murray_sc"])
@pytest.mark.parametrize("swath", [285.0, 60.0])
def test_every_shared_lake_is_covered(lake, swath):
    """>= 99.5 % of the original outline within half a swath of the passes (the plan's claim)."""
    area = load_area(shared_lake(lake))
    outline = area.simplified(0.1 * swath)
    angle = math.radians(11.0)
    passes = make_passes(decompose(outline, angle), swath)
    covered = area.polygon.intersection(_covered(passes, swath)).area / area.area_m2
    assert covered >= 0.995


@pytest.mark.parametrize(("count", "extent"), [(60, 500), (1000, 8000)])  # 1 thread, and all
def test_buffering_lines_one_by_one_gives_the_multi_line_buffer(count, extent):
    rng = np.random.default_rng(2)
    lines = [
        LineString(np.cumsum(rng.normal(0, 30, (int(rng.integers(2, 6)), 2)), axis=0) + c)
        for c in rng.uniform(0, extent, (count, 2))
    ]
    together = MultiLineString(lines).buffer(25.0, quad_segs=8)
    one_by_one = buffer_lines(lines, 25.0, 8)
    assert one_by_one.symmetric_difference(together).area < 1e-6 * together.area
    assert buffer_lines([], 25.0, 8).is_empty
