"""Campaigns on the sample lake: sorties within their limits as written, from their sites."""

from __future__ import annotations

import numpy as np
import pytest
from pyproj import Geod

from mission_planner.errors import InfeasiblePlan, InvalidOption, TooManyItems
from mission_planner.mission import MavCmd
from mission_planner.mission.build import flown_positions
from mission_planner.missions import MissionOptions, plan_missions
from mission_planner.planner import plan
from tests.conftest import GEODATA, sample_boat_plan

SAMPLE = GEODATA / "sample_lake.geojson"
GEOD = Geod(ellps="WGS84")


@pytest.fixture(scope="module")
def boat_plan():
    return sample_boat_plan()


def _geodesic_m(mission) -> float:
    """The mission's length measured apart from the planner: geodesics between its places."""
    lat, lon = np.array(flown_positions(mission.items)).T
    return float(np.sum(GEOD.inv(lon[:-1], lat[:-1], lon[1:], lat[1:])[2]))


def _shore_lonlat(result, fraction: float) -> tuple[float, float]:
    ring = result.area.polygon.geoms[0].exterior
    p = ring.interpolate(fraction, normalized=True)
    lon, lat = result.area.to_lonlat(np.array([p.x]), np.array([p.y]))
    return float(lon[0]), float(lat[0])


def test_a_boat_survey_over_its_limits_flies_as_sorties_within_them(boat_plan):
    produced = plan_missions(boat_plan, MissionOptions(endurance_h=2.0))
    c = produced.summary.campaign
    assert c is not None and len(c.sorties) >= 3 and "items" in c.reason
    budget = 2.0 * 3600 * 0.8 * 2.0
    assert c.budget_m == pytest.approx(budget)
    site = c.sites[0]
    for planned, figures in zip(produced.missions, c.sorties, strict=True):
        items = planned.mission.items
        assert len(items) <= 655 and figures.items == len(items)
        assert _geodesic_m(planned.mission) <= budget
        assert figures.length_m == pytest.approx(_geodesic_m(planned.mission), rel=5e-3)
        # from the site and back to it: home is the site, the first waypoint there, RTL last
        assert (items[0].y, items[0].x) == pytest.approx((site.lon, site.lat), abs=1e-7)
        first = next(it for it in items[1:] if it.command == MavCmd.NAV_WAYPOINT)
        assert (first.y, first.x) == pytest.approx((site.lon, site.lat), abs=1e-6)
        assert items[-1].command == MavCmd.NAV_RETURN_TO_LAUNCH
        assert figures.share_coverage >= 0.999
    assert sum(s.passes for s in c.sorties) == len(boat_plan.passes)
    assert c.length_m == pytest.approx(sum(s.length_m for s in c.sorties))
    assert c.length_m > boat_plan.summary.total_length_m  # the ways out and back count
    assert produced.summary.mission_share_coverage >= 0.999
    doc = produced.summary.to_dict()["campaign"]
    assert doc["sorties"][0]["files"][0] == "mission_1.plan" and doc["sites"][0]["given"] is False


def test_the_optimiser_is_no_longer_than_the_exact_split(boat_plan):
    exact = plan_missions(boat_plan, MissionOptions(endurance_h=2.0, optimise=False))
    best = plan_missions(boat_plan, MissionOptions(endurance_h=2.0))
    assert best.summary.campaign.length_m <= exact.summary.campaign.length_m
    assert exact.summary.campaign.method == "exact split"


def test_sorties_leave_from_the_launch_sites_given(boat_plan):
    sites = (_shore_lonlat(boat_plan, 0.0), _shore_lonlat(boat_plan, 0.5))
    produced = plan_missions(boat_plan, MissionOptions(endurance_h=2.0, launches=sites))
    c = produced.summary.campaign
    assert [s.given for s in c.sites] == [True, True] and c.reason == "launch sites given"
    for s in c.sites:  # snapped into the boat's routing water, and how far is said
        assert 0 < s.moved_m < 200
    homes = {
        (round(m.mission.items[0].y, 6), round(m.mission.items[0].x, 6)) for m in produced.missions
    }
    assert homes <= {(round(s.lon, 6), round(s.lat, 6)) for s in c.sites}


def test_a_site_far_from_the_lake_is_refused_and_swapped_lat_lon_named(boat_plan):
    lon, lat = _shore_lonlat(boat_plan, 0.25)
    with pytest.raises(InvalidOption, match="km from the lake"):
        plan_missions(boat_plan, MissionOptions(launches=((lon + 0.5, lat),)))
    with pytest.raises(InvalidOption, match=rf"read as LAT,LON instead \({lon:g},{lat:g}\)"):
        plan_missions(boat_plan, MissionOptions(launches=((lat, lon),)))


def test_an_endurance_too_short_for_one_pass_names_it_and_what_is_needed(boat_plan):
    with pytest.raises(
        InfeasiblePlan,
        match=r"pass \d+ \(at .*\) is .* km from the nearest "
        r"launch site.*at least [\d.]+ h",
    ):
        plan_missions(boat_plan, MissionOptions(endurance_h=0.05))


def test_single_mission_refuses_what_does_not_fit(boat_plan):
    with pytest.raises(TooManyItems, match="--single-mission"):
        plan_missions(boat_plan, MissionOptions(single_mission=True))


def test_a_fleets_sorties_are_shared_out_on_their_lengths_as_written():
    fleet = plan(SAMPLE, swath_width=60, turn_radius=25, iterations=300, vehicle="boat", vehicles=2)
    produced = plan_missions(fleet, MissionOptions(endurance_h=1.5))
    c = produced.summary.campaign
    loads = [sum(s.length_m for s in c.sorties if s.vehicle == v) for v in (1, 2)]
    longest = max(s.length_m for s in c.sorties)
    assert min(loads) > 0 and max(loads) - min(loads) <= longest  # LPT's balance
    assert c.makespan_s == pytest.approx(max(loads) / 2.0)
    stems = [m.stem for m in produced.missions]
    assert "vehicle-1_1" in stems and "vehicle-2_1" in stems
    assert all(s.share_coverage >= 0.999 for s in c.sorties)
    assert produced.summary.mission_share_coverage >= 0.999


def test_a_site_on_water_cut_off_from_the_plans_is_refused_not_moved_across():
    """Two ponds 1.5 km apart: the campaign works the first site's water; a ramp on the other
    pond is not silently snapped over the land between them."""
    lon0, lat0 = -81.40, 34.25
    d_lon, d_lat = 0.0065, 0.0054  # about 600 m

    def square(west):
        ring = [
            [west, lat0],
            [west + d_lon, lat0],
            [west + d_lon, lat0 + d_lat],
            [west, lat0 + d_lat],
            [west, lat0],
        ]
        return {
            "type": "Feature",
            "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [ring]},
        }

    ponds = {"type": "FeatureCollection", "features": [square(lon0), square(lon0 + 0.0230)]}
    near = (lon0 + d_lon / 2, lat0 - 0.0003)  # just south of the first pond
    other = (lon0 + 0.0230 + d_lon / 2, lat0 - 0.0003)  # just south of the second
    result = plan(
        ponds, swath_width=60, turn_radius=10, iterations=100, vehicle="boat", start_lonlat=near
    )
    with pytest.raises(InvalidOption, match="on water cut off from it"):
        plan_missions(result, MissionOptions(endurance_h=0.5, launches=(near, other)))
    produced = plan_missions(result, MissionOptions(endurance_h=1.0, launches=(near,)))
    assert produced.summary.campaign.sites[0].moved_m < 200


def test_a_boats_way_out_is_the_water_routes_straight_legs_then_a_turn_onto_its_pass(boat_plan):
    from mission_planner.campaign.build import way_by_water
    from mission_planner.coverage.graph import departure_pose
    from mission_planner.coverage.types import Path, Straight

    transits = boat_plan.transits
    site = boat_plan.tour.start
    # the pass entry farthest from the start, behind the islands from there
    entries = [p.entry(False) for p in boat_plan.passes]
    far = max(entries, key=lambda e: (e.x_m - site.x_m) ** 2 + (e.y_m - site.y_m) ** 2)
    start = departure_pose((site.x_m, site.y_m), far)
    way = way_by_water(transits, start, far, outbound=True)
    route = transits.polyline(np.array([site.x_m, site.y_m]), np.array([far.x_m, far.y_m]))
    corners = len(route) - 2
    legs = [s for s in way if isinstance(s, Straight)]
    assert corners > 0 and len(legs) >= corners  # one straight leg per leg of the route
    end = way[-1].end  # arriving on the pass, aligned with it
    assert (end.x_m, end.y_m) == pytest.approx((far.x_m, far.y_m), abs=1e-6)
    assert np.cos(end.heading_rad - far.heading_rad) == pytest.approx(1.0, abs=1e-9)
    points = np.concatenate(Path(way).sample(1.0))[:, :2]
    assert transits.water.inside(points).all()  # every metre in safe water


def test_a_small_sortie_is_absorbed_by_a_nearby_one_with_room(monkeypatch):
    """Sample lake, plane, 0.3 h batteries: the split leaves short sorties the optimiser's
    re-solves cannot fill; absorbing them gives fewer sorties, a shorter campaign, every pass
    flown once, each sortie within its limits as written."""
    import mission_planner.campaign.plan as campaign_plan

    result = plan(SAMPLE, swath_width=60, turn_radius=50, vehicle="plane", iterations=200)
    options = MissionOptions(endurance_h=0.3)
    absorbed = plan_missions(result, options).campaign
    monkeypatch.setattr(campaign_plan, "absorb_small", lambda builder, sites, s, seed: s)
    kept = plan_missions(result, options).campaign
    assert len(absorbed.sorties) < len(kept.sorties)
    total = sum(s.length_m for s in absorbed.sorties)
    assert total < sum(s.length_m for s in kept.sorties)
    flown = sorted(step.pass_index for s in absorbed.sorties for step in s.tour.steps)
    assert flown == list(range(len(result.passes)))
    for s in absorbed.sorties:
        assert s.items <= 655 and _geodesic_m(s.mission) <= absorbed.budget_m * 1.001


def test_a_pass_longer_than_a_sortie_can_drive_is_shared_by_sorties(boat_plan):
    # 0.5 h: a 2,880 m budget; the longest pass is 2.3 km, some 1 km from the site: whole, it
    # fits no sortie with its ways out and back, so passes over 720 m are cut into pieces
    produced = plan_missions(boat_plan, MissionOptions(endurance_h=0.5, optimise=False))
    c = produced.summary.campaign
    assert max(p.length_m for p in boat_plan.passes) > c.budget_m / 2
    assert sum(s.passes for s in c.sorties) > len(boat_plan.passes)  # pieces, not passes
    for planned in produced.missions:
        assert _geodesic_m(planned.mission) <= c.budget_m
    assert min(s.share_coverage for s in c.sorties) >= 0.999
    assert produced.summary.mission_share_coverage >= 0.999
