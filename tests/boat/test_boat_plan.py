"""Boat plans end to end: the path never leaves safe water, and the reachable lake is covered."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon, box

from mission_planner.geo import load_area
from mission_planner.planner import plan
from mission_planner.testing.checks import (
    check_path,
    check_path_drives_passes,
    check_tour_visits_every_pass,
)
from tests.boat.lakes import area_from_metres
from tests.conftest import SHARED_LAKES, shared_lake

MARGIN = 5.0


def _samples(result, spacing=1.0):
    return np.concatenate([line[:, :2] for p in result.paths for line in p.sample(spacing)])


def _assert_in_safe_water(result, margin=MARGIN):
    """Every metre of the path is inside the lake shrunk by the margin (checked here, afresh)."""
    safe = result.area.polygon.buffer(-margin + 1e-6)
    pts = _samples(result)
    inside = shapely.contains_xy(safe, pts[:, 0], pts[:, 1])
    assert inside.all(), f"{(~inside).sum()} of {len(pts)} samples leave safe water"
    assert result.summary.boat.inside_safe_water_fraction == 1.0


def test_an_island_on_a_pass_line_is_driven_around_not_through():
    island = Point(500, 200).buffer(60)
    area = area_from_metres(box(0, 0, 1000, 400).difference(island))
    result = plan(area, swath_width=40, turn_radius=10, angle_deg=0, vehicle="boat", iterations=300)
    _assert_in_safe_water(result)
    check_path(result.path, 10.0, tol_m=1e-5)
    check_tour_visits_every_pass(result.tour, result.passes)
    check_path_drives_passes(result.path, result.tour, result.passes)
    # the tour's transit is what the boat drives, not the solver's last (partly Dubins) weights
    assert result.tour.transit_length_m == pytest.approx(result.path.transit_length_m, rel=1e-9)
    # the projected island: what the lake's hole became in metres
    hole = Polygon(result.area.polygon.geoms[0].interiors[0])
    pts = _samples(result)
    assert shapely.distance(hole, shapely.points(pts)).min() >= MARGIN - 1e-6
    # passes on the island's line stop short of it and go on beyond it
    assert result.summary.boat.reachable_coverage_fraction >= 0.99
    assert result.summary.boat.shoreline_passes >= 2  # the outer shore and the island


def test_an_arm_narrower_than_twice_the_margin_is_reported_unreachable():
    lake = shapely.union_all([box(0, 0, 500, 400), box(500, 196, 700, 204), box(700, 0, 1200, 400)])
    area = area_from_metres(lake)
    west = area.from_lonlat_xy(np.array([-81.2 + 10 / 92_000]), np.array([34.05 + 200 / 110_574]))
    lon, lat = area.to_lonlat(west[0], west[1])
    result = plan(
        area,
        swath_width=40,
        turn_radius=10,
        vehicle="boat",
        start_lonlat=(float(lon[0]), float(lat[0])),
        iterations=300,
    )
    _assert_in_safe_water(result)
    unreachable = result.summary.boat.unreachable
    assert len(unreachable) == 1
    assert "margin" in unreachable[0].reason
    assert unreachable[0].area_m2 == pytest.approx(490 * 390, rel=0.03)
    assert unreachable[0].lon > lon[0] + 700 / 92_000
    assert result.summary.boat.reachable_coverage_fraction >= 0.99
    # the whole lake is not covered: the east basin is left out, and said to be
    assert result.summary.coverage_fraction < 0.6


def test_plane_plans_are_unchanged_by_the_boat_model(sample_lake):
    boat = plan(sample_lake, swath_width=120, turn_radius=15, vehicle="boat", iterations=300)
    plane = plan(sample_lake, swath_width=120, turn_radius=15, vehicle="plane", iterations=300)
    assert (
        plane.summary.boat is None and "inside_safe_water_fraction" not in plane.summary.to_dict()
    )
    assert plane.summary.coverage_fraction >= 0.9999
    # staying in the water costs length: never less than the thesis model's plan
    assert boat.summary.total_length_m > 0.97 * plane.summary.total_length_m


def test_a_bad_shore_margin_is_a_clear_error(sample_lake):
    from mission_planner.errors import InvalidOption

    with pytest.raises(InvalidOption, match="shore-margin"):
        plan(sample_lake, swath_width=100, turn_radius=10, vehicle="boat", shore_margin_m=-1)
    with pytest.raises(InvalidOption, match="vehicle"):
        plan(sample_lake, swath_width=100, turn_radius=10, vehicle="submarine")


def _test_settings(area) -> tuple[float, float]:
    """A swath that keeps the test's plan to a few hundred passes, and its outline tolerance."""
    swath = max(285.0, math.sqrt(area.area_m2) / 12)
    return swath, 0.05 * swath


@pytest.mark.parametrize("name", SHARED_LAKES or ["lake_murray_sc"])
def test_boat_plan_on_every_shared_lake_stays_in_safe_water(name):
    area = load_area(shared_lake(name))
    swath, tolerance = _test_settings(area)
    coarse = shapely.simplify(area.polygon, tolerance, preserve_topology=True)
    parts = [g for g in shapely.get_parts(coarse) if isinstance(g, Polygon) and g.area > 0]
    area = dataclasses.replace(area, polygon=MultiPolygon(parts))
    result = plan(area, swath_width=swath, turn_radius=10, vehicle="boat", iterations=300)
    _assert_in_safe_water(result)
    check_path(result.path, 10.0, tol_m=1e-5)
    assert result.summary.boat.reachable_coverage_fraction >= 0.99
    # (a transit with no safe way may have been priced, but the tour must not use it: the
    # path check above says it does not)
    assert result.summary.boat.min_shore_distance_m >= MARGIN - 1e-6


def test_the_time_limit_bounds_the_whole_lazy_solve_and_pricing_is_timed_apart(sample_lake):
    """Every round's search together stays within --time-limit (it once reached 77 s at 60);
    pricing the transits is the boat model's work and is reported beside it."""
    result = plan(sample_lake, swath_width=60, turn_radius=25, vehicle="boat", time_limit_s=1.0)
    solve = result.summary.solve
    assert solve.solve_rounds is not None and solve.solve_rounds >= 2
    assert solve.solve_time_s <= 1.5  # the limit, give or take the last chunk of iterations
    assert solve.pricing_time_s is not None and solve.pricing_time_s > 0
    assert result.timings_s["solve"] >= solve.solve_time_s + solve.pricing_time_s - 0.05


def test_a_lake_solved_in_parts_reports_its_lazy_rounds_and_whether_they_converged(sample_lake):
    parts = plan(
        sample_lake,
        swath_width=60,
        turn_radius=25,
        vehicle="boat",
        iterations=200,
        dense_max_passes=20,
    )
    solve = parts.summary.solve
    assert solve.solve_mode == "parts"
    assert solve.solve_rounds is not None and solve.solve_rounds >= 2  # several parts' solves
    assert isinstance(solve.transits_converged, bool)
    flat = parts.summary.to_dict()
    assert flat["solve_rounds"] == solve.solve_rounds
    assert flat["transits_converged"] == solve.transits_converged


def test_the_closest_approach_to_shore_is_exact_near_and_far_from_it():
    from shapely.geometry import box

    from mission_planner.boat.checks import NEAR_SHORE_M, min_shore_distance

    lake = box(0, 0, 1000, 1000).difference(box(400, 400, 600, 600))  # an island in the middle
    near = np.array([[500.0, 380.0], [500.0, 200.0]])  # 20 m off the island
    assert min_shore_distance(lake, near) == pytest.approx(20.0)
    far = np.array([[200.0, 200.0], [800.0, 250.0]])  # 200 m from every shore: the fallback
    assert NEAR_SHORE_M < 200.0
    assert min_shore_distance(lake, far) == pytest.approx(200.0)


def test_curved_passes_are_kept_exactly_when_every_metre_is_in_safe_water():
    """The one-test-a-pass shortcut keeps the same passes as testing every 1 m sample, on
    water shrunk so that some passes leave it."""
    from mission_planner.boat import _inside_safe_water, layout_boat
    from mission_planner.boat.transits import CHECK_SPACING_M
    from mission_planner.coverage.types import Path
    from tests.conftest import GEODATA

    lake = load_area(GEODATA / "sample_lake.geojson").polygon
    layout = layout_boat(lake, 60.0, 25.0, 0.0, 5.0, None)
    curved = layout.passes[layout.straight_passes :]
    water = dataclasses.replace(layout.water, safe=layout.water.safe.buffer(-40.0))
    by_samples = [
        p.index
        for p in curved
        if water.inside(np.concatenate(Path(p.route).sample(CHECK_SPACING_M))[:, :2]).all()
    ]
    kept = _inside_safe_water(curved, water, 0)
    assert 0 < len(by_samples) < len(curved)  # the test means something: some leave it
    assert [p.route for p in kept] == [p.route for p in curved if p.index in by_samples]
