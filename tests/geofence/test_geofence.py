"""The safety net on the sample lake: fences that hold every track, inside the water, islands
excluded, within ArduPilot's fence storage; rally points a straight RTL reaches."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.geofence import FenceOptions, plan_safety_net, refuse_unfenced
from mission_planner.geofence.band import fewer_vertices, fewest_chords
from mission_planner.geofence.check import check_fence
from mission_planner.mission import MavCmd
from mission_planner.mission.check import mission_track_xy
from mission_planner.mission.files import mission_file_text, read_plan_safety
from mission_planner.mission.geofence import (
    FENCE_STORAGE_BYTES,
    FenceZone,
    Geofence,
    RallyPoint,
    fence_from_items,
)
from mission_planner.missions import MissionOptions, plan_missions
from mission_planner.planner import plan
from tests.conftest import GEODATA, sample_boat_plan

SAMPLE = GEODATA / "sample_lake.geojson"


@pytest.fixture(scope="module")
def boat():
    result = sample_boat_plan()
    return result, plan_missions(result, MissionOptions())


def test_the_greedy_chords_of_a_square_band_are_its_four_corners():
    inner = box(1, 1, 9, 9)
    outer = box(-1, -1, 11, 11)
    ring = np.asarray(box(0, 0, 10, 10).segmentize(0.5).exterior.coords)[:-1]
    kept = ring[fewest_chords(ring, outer, inner)]
    p = Polygon(kept)
    assert len(kept) <= 5 and p.contains(inner) and outer.contains(p)


def test_an_octagon_in_a_square_band_merges_into_the_bands_corners():
    inner = box(2, 2, 8, 8)
    outer = box(-1, -1, 11, 11)
    octagon = np.array([(2, 0), (8, 0), (10, 2), (10, 8), (8, 10), (2, 10), (0, 8), (0, 2)], float)
    corners = np.asarray(outer.buffer(-0.01, join_style="mitre").exterior.coords)[:-1]
    kept = fewer_vertices(octagon, corners, outer, inner, (5.0, 5.0))
    p = Polygon(kept)
    assert len(kept) == 4 and p.is_valid and p.contains(inner) and outer.contains(p)
    # no candidate turns the band's corners: nothing is merged
    assert len(fewer_vertices(octagon, np.array([(5.0, 5.0)]), outer, inner, (5.0, 5.0))) == 8


def test_a_greedy_walk_there_and_back_is_no_polygon_and_the_next_chain_is_used(monkeypatch):
    """The walk's chords are tested one by one, so on one of Lake Saimaa's sortie fences it
    went out along a 4.4 km chord and straight back (two points): skipped, not a crash."""
    from mission_planner.geofence import zones

    calls = []

    def first_there_and_back(chain, allowed, forbidden):
        calls.append(len(chain))
        return (
            np.array([0, len(chain) // 2])
            if len(calls) == 1
            else fewest_chords(chain, allowed, forbidden)
        )

    monkeypatch.setattr(zones, "fewest_chords", first_there_and_back)
    inner = box(400, 400, 600, 600)
    zone = zones.inclusion_zone(box(0, 0, 1000, 1000), inner, 1.25, 84)
    assert len(calls) == 2 and zone is not None and zone.polygon.contains(inner)


def test_an_island_circle_is_kept_off_the_tracks_as_written_not_only_as_drawn():
    """A circle is written 0.1 % larger than drawn: round a 20 km island that is 20 m, so a
    track 10 m off the drawn circle gets a polygon instead (Lake Saimaa's one track outside
    its fence)."""
    from mission_planner.geofence.zones import exclusion_zone

    island = Point(0, 0).buffer(20_000, 64)
    for gap, circle in ((10.0, False), (100.0, True)):
        edge = island.exterior.bounds[2] + gap
        track_clearance = box(edge, -500, edge + 50, 500)
        zone = exclusion_zone(island, track_clearance, 1.25)
        assert zone is not None and (zone.polygon is None) == circle
        written = zone.polygon if not circle else Point(zone.center).buffer(zone.radius_m * 1.001)
        assert not written.intersects(track_clearance)


def test_storage_is_counted_as_ardupilot_does_and_items_read_back():
    square = ((0.0, 0.0), (0.0, 0.001), (0.001, 0.001), (0.001, 0.0))
    fence = Geofence(
        (FenceZone(True, square), FenceZone(False, center=(0.0005, 0.0005), radius_m=5.0))
    )
    # header 4 + polygon 2 + 4 x 8 + circle 13 + end 1
    assert fence.storage_bytes == 4 + 2 + 32 + 13 + 1
    items = fence.mission_items()
    assert [it.command for it in items] == [5001] * 4 + [5004]
    assert all(it.param1 == 4 for it in items[:4]) and items[4].param1 == 5.0
    assert fence_from_items(items) == fence
    with pytest.raises(ValueError, match="3 or more"):
        fence_from_items(items[:2])
    one = Geofence((FenceZone(True, tuple((0.0, i * 1e-4) for i in range(83))),))
    assert one.storage_bytes == FENCE_STORAGE_BYTES - 1  # 83 vertices: the most 672 bytes hold


def test_every_track_is_inside_the_fence_with_clearance_and_the_fence_inside_the_water(boat):
    result, produced = boat
    net = plan_safety_net(result, produced.missions, FenceOptions())
    assert net.sets and not net.unfenced
    lake = result.area.polygon.geoms[0]
    shore = Polygon(lake.exterior).buffer(-2.5 + 1e-3)
    islands = [Polygon(r).buffer(2.5 - 1e-3) for r in lake.interiors]
    for fenced in net.sets:
        missions = [m.mission for m in produced.missions if m.stem in fenced.stems]
        check = check_fence(fenced.fence, missions, result.area.from_lonlat_xy)
        assert check.inside and check.clearance_m >= 0.25 * (5 - 2.5) - 1e-6
        assert fenced.fence.item_count <= 84 and fenced.fence.storage_bytes <= FENCE_STORAGE_BYTES
        inclusion = fenced.zones_xy[0]
        assert inclusion.inclusion and shore.contains(inclusion.shape)
        exclusions = [z.shape for z in fenced.zones_xy[1:]]
        reached = [k for k in islands if k.intersects(inclusion.shape)]
        assert fenced.islands_fenced == len(reached) and fenced.islands_unfenced == 0
        for island in reached:  # each island it reaches, with its margin, is excluded
            assert any(e.contains(island) for e in exclusions)
        free = shapely.difference(inclusion.shape, shapely.union_all(exclusions))
        assert shapely.contains_xy(free, *fenced.rally_xy.T).all()
        assert fenced.rally_reach_fraction == 1.0


def test_rally_points_are_seen_in_a_straight_line_from_every_track_sample(boat):
    result, produced = boat
    net = plan_safety_net(result, produced.missions, FenceOptions())
    for m in produced.missions[:2]:  # one fence for all, or one each: the mission's own
        fenced = next(s for s in net.sets if m.stem in s.stems)
        free = shapely.difference(
            fenced.zones_xy[0].shape, shapely.union_all([z.shape for z in fenced.zones_xy[1:]])
        )
        track = mission_track_xy(m.mission, result.area.from_lonlat_xy)
        for p in LineString(track).segmentize(100.0).coords:
            near = fenced.rally_xy[np.argmin(np.hypot(*(fenced.rally_xy - p).T))]
            assert free.buffer(1e-6).covers(LineString([p, near]))


def test_a_fence_over_the_storage_becomes_one_per_mission_then_an_error(boat):
    result, produced = boat
    whole = plan_safety_net(result, produced.missions, FenceOptions()).sets[0]
    budget = whole.fence.item_count - 1
    each = plan_safety_net(result, produced.missions, FenceOptions(fence_points=budget))
    assert each.per_mission and len(each.sets) == len(produced.missions)
    for fenced in each.sets:
        assert fenced.fence.storage_bytes <= 8 * budget
        (mission,) = [m.mission for m in produced.missions if m.stem in fenced.stems]
        assert check_fence(fenced.fence, [mission], result.area.from_lonlat_xy).inside
    tiny = FenceOptions(fence_points=4)
    net = plan_safety_net(result, produced.missions, tiny)
    assert len(net.unfenced) == len(produced.missions) and not net.sets
    with pytest.raises(InfeasiblePlan, match=r"its fence needs \d+ points .* --fence-points 4"):
        refuse_unfenced(net, tiny)


def test_missions_whose_tracks_fall_apart_get_a_fence_each(boat):
    """No one polygon holds tracks in pieces (sorties from far-apart sites): one fence each,
    not the error of a track too near the shore (Lake Saimaa's first fenced campaign)."""
    result, produced = boat
    planned = produced.missions[0]
    items = planned.mission.items
    xy = mission_track_xy(planned.mission, result.area.from_lonlat_xy)
    first = replace(planned, mission=replace(planned.mission, items=items[:6]))
    near = LineString(xy[:6]).buffer(100.0)
    k = next(k for k in range(6, len(items) - 6) if not near.intersects(LineString(xy[k : k + 6])))
    far = (replace(items[0], x=items[k].x, y=items[k].y), *items[k : k + 5])
    far_items = tuple(replace(it, seq=i) for i, it in enumerate(far))
    second = replace(planned, stem="apart", mission=replace(planned.mission, items=far_items))
    net = plan_safety_net(result, [first, second], FenceOptions())
    assert net.per_mission and [s.stems for s in net.sets] == [(first.stem,), ("apart",)]
    for fenced, mission in zip(net.sets, (first, second), strict=True):
        assert check_fence(fenced.fence, [mission.mission], result.area.from_lonlat_xy).inside


def test_sorties_whose_fence_does_not_fit_are_cut_until_it_does(boat):
    result, produced = boat
    budget = 30
    fenced = plan_missions(result, MissionOptions(geofence=FenceOptions(fence_points=budget)))
    net = fenced.net
    assert net is not None and len(fenced.missions) > len(produced.missions)
    assert not net.unfenced  # every piece's fence fits (no single pass needs more here)
    for planned in fenced.missions:
        own = net.for_stem(planned.stem)
        assert own is not None and own.fence.storage_bytes <= 8 * budget
        check = check_fence(own.fence, [planned.mission], result.area.from_lonlat_xy)
        assert check.inside
    c = fenced.summary.campaign
    assert c is not None and len(c.sorties) == len(fenced.missions)
    assert sum(s.passes for s in c.sorties) == len(result.passes)
    g = fenced.summary.geofence
    assert g is not None and fenced.summary.mission_share_coverage >= 0.999
    assert g.recut is not None and g.recut[1] > g.recut[0]
    assert len(fenced.missions) - len(produced.missions) == g.recut[1] - g.recut[0]


def test_a_microsd_fence_file_sets_the_budget_and_is_recommended(boat):
    """BRD_SD_FENCE = 1 KB holds 1024 / 8 = 128 points (AC_PolyFence_loader::max_items), where
    internal storage holds 84; fence.param then says to set it."""
    result, produced = boat
    net = plan_safety_net(result, produced.missions, FenceOptions(sd_fence_kb=1))
    assert net.budget_points == 128 and net.sets
    assert all(s.fence.storage_bytes <= 1024 for s in net.sets)
    advice = {p.name: p.value for p in net.figures("boat").parameters}
    assert advice["BRD_SD_FENCE"] == 1
    internal = plan_safety_net(result, produced.missions, FenceOptions())
    assert internal.budget_points == 84
    assert "BRD_SD_FENCE" not in {p.name for p in internal.figures("boat").parameters}
    tiny = plan_safety_net(result, produced.missions, FenceOptions(fence_points=4))
    with pytest.raises(InfeasiblePlan, match=r"more than the 128 of --fence-sd-kb 1"):
        refuse_unfenced(replace(tiny, budget_points=128), FenceOptions(sd_fence_kb=1))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (FenceOptions(fence_margin_m=5.0), "--fence-margin must be from 0 up to"),
        (FenceOptions(fence_margin_m=-1.0), "--fence-margin must be from 0 up to"),
        (FenceOptions(fence_points=2), "--fence-points must be at least 3"),
        (FenceOptions(sd_fence_kb=0), "--fence-sd-kb must be 1..64"),
        (FenceOptions(sd_fence_kb=65), "--fence-sd-kb must be 1..64"),
        (FenceOptions(fence_points=100, sd_fence_kb=1), "not both"),
    ],
)
def test_bad_fence_options_are_refused(boat, options, message):
    with pytest.raises(InvalidOption, match=message):
        plan_safety_net(boat[0], boat[1].missions, options)


def test_the_plan_file_carries_the_fence_and_rally_as_qgc_loads_them(boat, tmp_path):
    result, produced = boat
    fenced = plan_safety_net(result, produced.missions, FenceOptions()).sets[0]
    planned = produced.missions[0]
    path = tmp_path / "m.plan"
    path.write_text(mission_file_text(planned.mission, ".plan", fenced.fence, fenced.rally))
    doc = json.loads(path.read_text())
    fence = doc["geoFence"]
    assert fence["version"] == 2 and isinstance(fence["circles"], list)
    assert all(p["version"] == 1 and isinstance(p["inclusion"], bool) for p in fence["polygons"])
    assert all(len(v) == 2 for p in fence["polygons"] for v in p["polygon"])  # [lat, lon]
    assert doc["rallyPoints"]["version"] == 2
    assert all(len(p) == 3 for p in doc["rallyPoints"]["points"])
    # a .plan lists polygons, then circles: the zones come back in that order
    qgc_order = sorted(fenced.fence.zones, key=lambda z: z.center is not None)
    assert read_plan_safety(path) == (Geofence(tuple(qgc_order)), fenced.rally)
    assert fenced.rally[0].mission_item(0).command == MavCmd.NAV_RALLY_POINT
    assert RallyPoint(1.0, 2.0, 3.7).mission_item(0).z == 3.0  # AP_Rally keeps whole metres


def test_a_plane_fence_holds_its_tracks_by_twice_its_turn_radius():
    result = plan(SAMPLE, swath_width=80, turn_radius=30, iterations=200, vehicle="plane")
    produced = plan_missions(result, MissionOptions())
    net = plan_safety_net(result, produced.missions, FenceOptions())
    for fenced in net.sets:
        missions = [m.mission for m in produced.missions if m.stem in fenced.stems]
        check = check_fence(fenced.fence, missions, result.area.from_lonlat_xy)
        assert check.inside and check.clearance_m >= 60 - 1e-6
        assert len(fenced.zones_xy) == 1  # a plane flies over islands
    with pytest.raises(InvalidOption, match="a boat's"):
        plan_safety_net(result, produced.missions, FenceOptions(fence_margin_m=1.0))


def test_islands_the_storage_cannot_hold_are_left_out_and_named(boat):
    result, produced = boat
    for planned in produced.missions:  # a sortie whose own fence excludes an island
        (own,) = plan_safety_net(result, [planned], FenceOptions()).sets
        if own.islands_fenced:
            break
    else:
        pytest.fail("no sortie of the sample lake passes an island")
    room = own.zones_xy[0].items + 1  # the inclusion fits, no exclusion does (13+ bytes)
    (tight,) = plan_safety_net(result, [planned], FenceOptions(fence_points=room)).sets
    assert tight.islands_fenced == 0 and tight.islands_unfenced == own.islands_fenced
    assert len(tight.islands_left_out) == tight.islands_unfenced
    x0, y0, x1, y1 = result.area.polygon.bounds
    for lon, lat, area_m2 in tight.islands_left_out:
        x, y = result.area.from_lonlat_xy(np.array([lon]), np.array([lat]))
        assert x0 <= x[0] <= x1 and y0 <= y[0] <= y1 and area_m2 > 0
