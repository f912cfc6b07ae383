"""The boat package's pieces: fillets, the navmesh's shortest paths, water, shoreline rings."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from mission_planner.boat.fillet import fillet_polyline
from mission_planner.boat.navmesh import NavMesh
from mission_planner.boat.shoreline import ring_count, shoreline_passes, split_route
from mission_planner.boat.water import make_water
from mission_planner.coverage.types import COVERAGE, TRANSIT, Arc, Path
from mission_planner.testing.checks import check_path


def test_fillet_rounds_every_corner_with_the_turn_radius_and_joins_exactly():
    zigzag = np.array([[0, 0], [100, 0], [100, 100], [200, 100], [200, 0], [300, 50]])
    segments = fillet_polyline(zigzag, 10.0, TRANSIT)
    check_path(Path(segments), 10.0, tol_m=1e-9)
    arcs = [s for s in segments if isinstance(s, Arc)]
    assert len(arcs) == 4 and all(a.radius_m == 10.0 for a in arcs)
    end = segments[-1].end
    assert math.hypot(end.x_m - 300, end.y_m - 50) < 1e-9


def test_fillet_cuts_a_corner_too_tight_for_the_radius():
    # a 2 m notch cannot hold two 10 m fillets: it is cut, the rest still joins up
    notch = np.array([[0, 0], [50, 0], [51, 2], [52, 0], [100, 0]])
    segments = fillet_polyline(notch, 10.0, TRANSIT)
    check_path(Path(segments), 10.0, tol_m=1e-9)
    ys = np.concatenate(Path(segments).sample(0.5))[:, 1]
    assert ys.max() < 2.0


def test_closed_ring_fillet_starts_where_it_ends():
    ring = np.asarray(box(0, 0, 200, 100).exterior.coords)
    segments = fillet_polyline(ring, 15.0, COVERAGE, closed=True)
    path = Path(segments)
    check_path(path, 15.0, tol_m=1e-9)
    assert math.hypot(path.start.x_m - path.end.x_m, path.start.y_m - path.end.y_m) < 1e-9
    # four quarter circles instead of four corners
    assert path.length_m == pytest.approx(600 - 8 * 15 + 2 * math.pi * 15)


def test_navmesh_path_bends_round_the_peninsula_at_its_corners():
    water = box(0, 0, 100, 100).difference(box(45, 0, 55, 80))
    route = NavMesh(water).shortest_path((20, 10), (80, 10))
    assert route is not None
    np.testing.assert_allclose(route, [[20, 10], [45, 80], [55, 80], [80, 10]])
    assert water.buffer(1e-9).covers(LineString(route))


def test_navmesh_says_when_no_water_route_exists():
    two_ponds = shapely.union_all([box(0, 0, 10, 10), box(20, 0, 30, 10)])
    mesh = NavMesh(two_ponds)
    assert mesh.shortest_path((5, 5), (25, 5)) is None
    assert mesh.shortest_path((5, 5), (50, 5)) is None  # outside the water


def test_navmesh_water_distances_go_round_the_land_and_say_where_none():
    water = shapely.union_all(
        [box(0, 0, 100, 100).difference(box(45, 0, 55, 80)), box(200, 0, 210, 10)]
    )
    far = NavMesh(water).distances_from(
        (20, 10), np.array([(30, 10), (80, 10), (205, 5), (50, 50)])
    )
    round_it = math.hypot(25, 70) + 10 + math.hypot(25, 70)
    np.testing.assert_allclose(far, [10, round_it, np.inf, np.inf])


def test_navmesh_route_legs_count_the_corners_and_end_straight_on():
    water = box(0, 0, 100, 100).difference(box(45, 0, 55, 80))
    targets = np.array([(80, 10), (30, 10), (20, 10)])
    ends = np.array([(80, 5), (30, 10), (20, 10)])  # the first goes on 5 m past its target
    length, legs, bearing = NavMesh(water).legs_from((20, 10), targets, ends)
    round_it = math.hypot(25, 70) + 10 + math.hypot(25, 70)
    np.testing.assert_allclose(length, [round_it + 5, 10, 0])
    np.testing.assert_array_equal(legs, [4, 1, 0])  # round the peninsula, then south
    np.testing.assert_allclose(bearing[:2], [-math.pi / 2, 0])
    assert math.isnan(bearing[2])  # no leg: the site is the target


def test_navmesh_straight_line_inside_one_convex_piece():
    mesh = NavMesh(box(0, 0, 1000, 1000))
    route = mesh.shortest_path((10, 10), (990, 900))
    np.testing.assert_allclose(route, [[10, 10], [990, 900]])


def test_water_reports_an_arm_cut_off_by_the_margin():
    # two basins joined by a channel 8 m wide: a 5 m margin closes it
    lake = shapely.union_all([box(0, 0, 400, 400), box(400, 196, 600, 204), box(600, 0, 1000, 400)])
    water = make_water(lake, 5.0, 8.0, 40.0, (10.0, 200.0))
    assert water.safe.distance(Point(10, 200)) < 6
    assert water.safe.bounds[2] < 401
    cut = [u for u in water.unreachable if "margin" in u.reason]
    assert len(cut) == 1 and cut[0].centroid_xy[0] > 600
    assert cut[0].area_m2 == pytest.approx(390 * 390, rel=0.02)


def test_water_keeps_the_whole_lake_when_the_channel_is_wide():
    lake = shapely.union_all([box(0, 0, 400, 400), box(400, 150, 600, 250), box(600, 0, 1000, 400)])
    water = make_water(lake, 5.0, 8.0, 40.0, (10.0, 200.0))
    assert water.unreachable == ()
    assert water.working.area == pytest.approx(water.safe.area, rel=0.01)


def test_shoreline_rings_stay_in_safe_water_and_cover_the_band():
    lake = Polygon([(0, 0), (800, 0), (800, 300), (400, 500), (0, 300)]).difference(
        Point(400, 200).buffer(60)
    )
    swath, radius, margin = 40.0, 10.0, 5.0
    water = make_water(lake, margin, radius, swath, (1.0, 1.0))
    rings = ring_count(swath, radius, margin)
    passes = shoreline_passes(water, swath, radius, rings, margin, 0)
    assert passes and all(p.route is not None for p in passes)
    for p in passes:
        check_path(Path(p.route), radius, tol_m=1e-6)
        pts = np.concatenate(Path(p.route).sample(1.0))[:, :2]
        assert water.inside(pts).all()
    lines = shapely.union_all(
        [LineString(np.concatenate(Path(p.route).sample(1.0))[:, :2]) for p in passes]
    )
    band = lake.difference(lake.buffer(-0.9 * swath))  # ring 0 reaches 0.95 swath in
    covered = lines.buffer(swath / 2).intersection(band).area / band.area
    assert covered > 0.95  # the corners are left to the pocket passes


def test_split_route_cuts_into_equal_pieces_that_join():
    ring = np.asarray(box(0, 0, 200, 100).exterior.coords)
    route = fillet_polyline(ring, 15.0, COVERAGE, closed=True)
    pieces = split_route(route, 100.0)
    lengths = [sum(s.length_m for s in p) for p in pieces]
    assert len(pieces) == round(Path(route).length_m / 100)
    assert max(lengths) - min(lengths) < 1e-6
    check_path(Path(tuple(s for p in pieces for s in p)), 15.0, tol_m=1e-9)


def test_a_transit_with_no_way_by_water_is_an_error_not_a_straight_dubins_path():
    from mission_planner.boat.transits import WaterTransits
    from mission_planner.coverage.types import Pose
    from mission_planner.errors import UnsafePlan

    # two basins joined by a channel 8 m wide: a 5 m margin closes it
    lake = shapely.union_all([box(0, 0, 400, 400), box(400, 196, 600, 204), box(600, 0, 1000, 400)])
    water = make_water(lake, 5.0, 8.0, 40.0, (10.0, 200.0))
    transits = WaterTransits(water, 8.0)
    here, beyond = Pose(100.0, 200.0, 0.0), Pose(800.0, 200.0, 0.0)
    assert math.isinf(transits.length(here, beyond))
    with pytest.raises(
        UnsafePlan, match="no transit by water from \\(100, 200\\) to \\(800, 200\\)"
    ):
        transits.path(here, beyond)


def test_the_checks_sample_a_path_in_chunks_exactly_as_in_one_go(monkeypatch):
    from mission_planner.boat import checks
    from tests.conftest import sample_boat_plan

    paths = sample_boat_plan().paths
    whole = np.concatenate([line[:, :2] for p in paths for line in p.sample(1.0)])
    monkeypatch.setattr(checks, "CHUNK_POINTS", 997)  # dozens of chunks
    chunked = checks.map_samples(lambda xy: xy, paths, 1.0)
    assert len(chunked) > 20
    np.testing.assert_array_equal(np.concatenate(chunked), whole)


def test_the_inside_share_tests_straights_whole_and_counts_every_sample_as_one_by_one():
    # a path that leaves safe water on a straight and on an arc: the straights found inside
    # by one test each must give the same count, and the same first sample outside, as
    # testing every sample
    from mission_planner.boat.checks import INSIDE_SPACING_M, inside_share
    from mission_planner.coverage.types import Pose, Straight

    water = make_water(box(0, 0, 400, 300), 5.0, 8.0, 40.0, (200.0, 150.0))
    out = Straight(Pose(50.0, 150.0, math.pi / 2), 200.0, TRANSIT)  # to y = 350: 55 m outside
    back = Arc(out.end, 20.0, -1, math.pi, TRANSIT)
    home = Straight(back.end, 250.0, COVERAGE)
    inside_run = Straight(Pose(100.0, 100.0, 0.0), 200.0, COVERAGE)
    paths = (Path((inside_run,)), Path((out, back, home)))
    share, first = inside_share(water, paths)
    samples = np.concatenate([line[:, :2] for p in paths for line in p.sample(INSIDE_SPACING_M)])
    ok = water.inside(samples)
    assert 0.5 < share < 1.0 and share == pytest.approx(ok.mean(), abs=1e-12)
    assert first == tuple(samples[np.flatnonzero(~ok)[0]])


def test_the_inside_share_in_many_chunks_on_threads_is_the_share_of_every_sample(monkeypatch):
    from mission_planner.boat import checks
    from tests.conftest import sample_boat_plan

    result = sample_boat_plan()
    water = make_water(result.area.polygon, 20.0, 25.0, 60.0, None)  # 15 m more than planned
    whole = np.concatenate([line[:, :2] for p in result.paths for line in p.sample(1.0)])
    monkeypatch.setattr(checks, "CHUNK_POINTS", 997)  # dozens of chunks, on every core
    share, first = checks.inside_share(water, result.paths)
    ok = water.inside(whole)
    assert 0.9 < share < 1.0 and share == pytest.approx(ok.mean(), abs=1e-12)
    assert first == tuple(whole[np.flatnonzero(~ok)[0]])


def test_each_chunk_sample_is_told_the_segment_it_lies_on(monkeypatch):
    from mission_planner.boat import checks
    from tests.conftest import sample_boat_plan

    paths = sample_boat_plan().paths
    monkeypatch.setattr(checks, "CHUNK_POINTS", 997)
    for xy, k, on in checks._map_chunks(lambda xy, k, on: (xy, k, on), paths, 1.0):
        segments = paths[k].segments
        for seg in {int(i) for i in on}:
            mine = xy[on == seg]
            line = shapely.LineString(
                segments[seg].pose_at(np.linspace(0, segments[seg].length_m, 200))[:, :2]
            )
            assert shapely.distance(line, shapely.points(mine)).max() < 0.05


def test_the_closest_approach_skips_deep_water_and_finds_the_same_distance():
    from mission_planner.boat import checks

    lake = box(0, 0, 1000, 600).difference(box(450, 250, 550, 350))  # an island
    shore = checks._shore_edges(lake)
    deep = checks._deep_water(lake)
    xy = np.random.default_rng(3).uniform((1, 1), (999, 599), (5000, 2))
    xy = xy[shapely.contains_xy(lake, xy[:, 0], xy[:, 1])]
    assert (~shapely.contains_xy(deep, xy[:, 0], xy[:, 1])).sum() < len(xy) / 2  # it skips
    far_out = np.array([[200.0, 300.0], [800.0, 300.0]])  # none within 50 m: the fallback
    for points in (xy, far_out):
        assert checks._nearest(shore, points, deep) == checks._nearest(shore, points)


@pytest.mark.parametrize(
    ("y", "length"),
    [(5.5, 800.0), (300.0, 300.0)],  # 5.5 m off the south shore: the band; 50 m: the fallback
)
def test_the_closest_approach_is_that_of_every_sample(y, length):
    from types import SimpleNamespace

    from mission_planner.boat import checks
    from mission_planner.coverage.types import COVERAGE, Path, Pose, Straight

    lake = box(0, 0, 1000, 600).difference(box(450, 250, 550, 350))  # an island
    path = Path((Straight(Pose(100.0, y, 0.0), length, COVERAGE),))
    water = SimpleNamespace(lake=lake, shore_margin_m=5.0)
    xy = np.concatenate(path.sample(checks.DISTANCE_SPACING_M))[:, :2]
    every = float(shapely.distance(shapely.points(xy), lake.boundary).min())
    assert checks._closest_approach(water, (path,)) == pytest.approx(every, abs=1e-9)
