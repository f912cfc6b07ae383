"""A boat mission split into sorties goes out and back by water, and the items are checked so.

The sample lake has two islands. A sortie's way out from the launch and back to it is driven
straight from item to item; straight, it can cross an island (it did, before the sorties were
routed by water: 115 m over land in the README's own command).
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString

from mission_planner.cli import main
from mission_planner.errors import UnsafePlan
from mission_planner.geo import load_area
from mission_planner.mission import get_profile, read_mission
from mission_planner.mission.check import mission_track_xy, track_inside
from mission_planner.mission.split import split_mission
from mission_planner.missions import (
    MissionOptions,
    PlannedMission,
    plan_missions,
    refuse_missions_leaving_water,
)
from mission_planner.planner import plan
from tests.conftest import GEODATA, sample_boat_plan

SAMPLE = GEODATA / "sample_lake.geojson"
ARGS = ["--vehicle", "boat", "--swath-width", "60", "--turn-radius", "25", "--iterations", "300"]


@pytest.fixture(scope="module")
def boat_plan():
    return sample_boat_plan()


def _launch(result):
    start = result.tour.start
    lon, lat = result.area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    return float(lon[0]), float(lat[0])


def test_cli_sorties_stay_in_safe_water(tmp_path):
    out = tmp_path / "o"
    assert main(["plan", str(SAMPLE), *ARGS, "--quiet", "--out", str(out)]) == 0
    files = sorted(out.glob("mission_*.waypoints"))
    assert len(files) >= 2
    area = load_area(SAMPLE)  # the independent region: the lake given, less the 5 m margin
    safe = area.polygon.buffer(-5.0).buffer(0.5)
    for f in files:
        inside, first = track_inside(read_mission(f), area.from_lonlat_xy, safe)
        assert inside == 1.0 and first is None, f.name


def test_straight_sortie_legs_would_cross_an_island_and_are_refused(boat_plan):
    profile = get_profile("boat", turn_radius_m=25.0)
    straight = split_mission(
        boat_plan.path,
        boat_plan.area.to_lonlat,
        profile,
        home_lonlat=_launch(boat_plan),
        transit="straight",
        max_length_m=8000.0,  # a dozen sorties: some way out or back passes the island
    )
    by_water = split_mission(
        boat_plan.path,
        boat_plan.area.to_lonlat,
        profile,
        home_lonlat=_launch(boat_plan),
        transit=boat_plan.transits.polyline,
        max_length_m=8000.0,
    )
    lake = boat_plan.area.polygon
    over_land = [
        LineString(mission_track_xy(m, boat_plan.area.from_lonlat_xy)).difference(lake).length
        for m in straight
    ]
    assert max(over_land) > 10.0  # the test means something: a straight way crosses land
    with pytest.raises(UnsafePlan, match="straight legs leave safe water"):
        refuse_missions_leaving_water(
            boat_plan,
            [PlannedMission(0, f"mission_{k}", m) for k, m in enumerate(straight, 1)],
            0.3,
        )
    refuse_missions_leaving_water(
        boat_plan, [PlannedMission(0, f"mission_{k}", m) for k, m in enumerate(by_water, 1)], 0.3
    )


def test_the_library_routes_a_boats_sorties_by_water_whatever_the_caller(boat_plan):
    """plan() -> plan_missions(): no option turns the ways out and back straight."""
    produced = plan_missions(boat_plan, MissionOptions(turn_radius_m=25.0))
    assert len(produced.missions) >= 2
    area = boat_plan.area
    safe = area.polygon.buffer(-5.0).buffer(0.5)
    for planned in produced.missions:
        inside, first = track_inside(planned.mission, area.from_lonlat_xy, safe)
        assert inside == 1.0 and first is None, planned.stem
    assert produced.summary.mission_share_coverage >= 0.999
    assert produced.summary.vehicle_parameters[0].name == "WP_RADIUS"


def test_a_boat_finishing_anywhere_stays_in_the_water_and_ends_at_its_last_pass():
    result = plan(
        SAMPLE, swath_width=60, turn_radius=25, iterations=300, vehicle="boat", finish="anywhere"
    )
    s = result.summary
    assert s.boat.inside_safe_water_fraction == 1.0 and s.finish == "anywhere"
    last = result.tour.steps[-1]
    end = result.passes[last.pass_index].exit(last.reverse)
    assert np.hypot(result.path.end.x_m - end.x_m, result.path.end.y_m - end.y_m) < 1e-6
    assert s.transit_length_m == pytest.approx(result.path.transit_length_m)


def test_missions_are_for_the_plans_own_vehicle(boat_plan):
    """MissionOptions() takes the plan's vehicle and turn radius; another vehicle is refused."""
    from mission_planner.errors import InvalidOption

    (planned,) = plan_missions(boat_plan, MissionOptions(max_items=3000, endurance_h=12)).missions
    assert planned.mission.vehicle == "boat"
    with pytest.raises(InvalidOption, match="a boat plan cannot become plane missions"):
        plan_missions(boat_plan, MissionOptions(vehicle="plane"))
