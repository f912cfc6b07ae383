"""The fence enforced by the simulated vehicle and the flying mock: a mission edited to leave
the water is stopped at the fence; the unedited one flies through with the clearance reported."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from mission_planner import cli
from mission_planner.flown.fly import fly
from mission_planner.geofence import FenceOptions
from mission_planner.link import connect
from mission_planner.mission import MavCmd
from mission_planner.mission.files import mission_file_text
from mission_planner.missions import MissionOptions, plan_missions
from mission_planner.planner import plan
from mission_planner.sim.fence_guard import FenceGuard
from mission_planner.sim.mock_autopilot import FlightSim, MockAutopilot
from mission_planner.sim.vehicle import SimParams, simulate
from tests.conftest import sample_boat_plan
from tests.sim.sim_support import FAST_GCS, FAST_MOCK, SAMPLE


@pytest.fixture(scope="module")
def campaign():
    """The sample lake's boat plan and its sorties, each with its fence and rally points."""
    result = sample_boat_plan()
    produced = plan_missions(result, MissionOptions(pass_markers=True, geofence=FenceOptions()))
    return result, [(m.mission, produced.net.for_stem(m.stem)) for m in produced.missions]


def _flown(result, mission, fenced):
    params = SimParams.for_vehicle("boat", turn_radius_m=25.0)
    return simulate(mission, params, result.area.from_lonlat_xy, fence=_guard(result, fenced))


@pytest.fixture(scope="module")
def sortie(campaign):
    """The first sortie the simulated boat flies through inside its fence (what the tests of
    the fence's enforcement start from: the edit must be the only way out)."""
    result, sorties = campaign
    for mission, fenced in sorties:
        if _flown(result, mission, fenced).fence_breach is None:
            return result, mission, fenced
    pytest.fail("no sortie flies inside its fence")


def _astray(result, mission):
    """The mission with one waypoint halfway moved onto land, 150 m beyond the shore."""
    lake = result.area.polygon
    waypoints = [it for it in mission.items[1:] if it.command == MavCmd.NAV_WAYPOINT]
    victim = waypoints[len(waypoints) // 2]
    x, y = result.area.from_lonlat_xy(np.array([victim.y]), np.array([victim.x]))
    here = shapely.Point(float(x[0]), float(y[0]))
    shore = lake.exterior if hasattr(lake, "exterior") else lake.geoms[0].exterior
    near = shore.interpolate(shore.project(here))
    away = np.array([near.x - here.x, near.y - here.y])
    out = np.array([near.x, near.y]) + 150.0 * away / np.hypot(*away)
    lon, lat = result.area.to_lonlat(out[:1], out[1:])
    assert not lake.contains(shapely.Point(out))
    moved = dataclasses.replace(victim, x=float(lat[0]), y=float(lon[0]))
    items = tuple(moved if it.seq == victim.seq else it for it in mission.items)
    return dataclasses.replace(mission, items=items), victim.seq


def _guard(result, fenced):
    return FenceGuard.from_zones(fenced.fence.zones, fenced.rally, result.area.from_lonlat_xy)


def test_a_planned_sortie_flies_inside_its_fence_with_the_clearance_reported(sortie):
    result, mission, fenced = sortie
    flown = _flown(result, mission, fenced)
    assert flown.completed and flown.fence_breach is None
    assert flown.fence_clearance_m is not None and flown.fence_clearance_m > 0.5


@pytest.mark.parametrize(("radius", "headroom"), [(8.0, 0.0), (25.0, 0.1)])
def test_every_sortie_flies_inside_its_fence(radius, headroom):
    # 3 h sorties of the sample lake, flown by a boat that turns no tighter than `radius`:
    # at the default 8 m radius with no headroom; a 25 m boat needs its turns planned 10 %
    # wider (at 25 m one of five sorties breaches, bench/results/fence_flown.md)
    result = plan(
        SAMPLE,
        swath_width=60,
        turn_radius=radius * (1 + headroom),
        iterations=300,
        vehicle="boat",
    )
    options = MissionOptions(endurance_h=3.0, geofence=FenceOptions())
    produced = plan_missions(result, options)
    params = SimParams.for_vehicle("boat", turn_radius_m=radius)
    for planned in produced.missions:
        guard = _guard(result, produced.net.for_stem(planned.stem))
        flown = simulate(planned.mission, params, result.area.from_lonlat_xy, fence=guard)
        assert flown.completed and flown.fence_breach is None, planned.stem
        assert flown.fence_clearance_m > 0


@pytest.mark.parametrize("action", [2, 1])
def test_a_mission_edited_to_leave_the_water_is_stopped_by_the_fence(sortie, action):
    result, mission, fenced = sortie
    astray, seq = _astray(result, mission)
    params = SimParams.for_vehicle("boat", turn_radius_m=25.0)
    guard = _guard(result, fenced)
    flown = simulate(astray, params, result.area.from_lonlat_xy, fence=guard, fence_action=action)
    assert not flown.completed and flown.fence_breach is not None
    assert flown.fence_breach[3] == seq  # on the leg to the moved waypoint
    track = np.column_stack([flown.track.x_m, flown.track.y_m])
    if action == 2:
        # never on land: stopped within tenths of a metre of a fence 2.5 m inside the shore
        assert shapely.contains_xy(result.area.polygon, track[:, 0], track[:, 1]).all()
        assert "hold" in flown.track.end_reason
    else:  # RTL: straight to the nearest rally point (over land maybe: hence SmartRTL)
        assert "RTL" in flown.track.end_reason
        end = track[-1]
        assert np.min(np.hypot(*(guard.rally_xy - end).T)) <= params.wp_radius_m + 1.0
    unfenced = simulate(astray, params, result.area.from_lonlat_xy)
    outside = ~shapely.contains_xy(result.area.polygon, unfenced.track.x_m, unfenced.track.y_m)
    assert outside.any()  # without the fence it drives onto the land


def test_the_flying_mock_enforces_its_fence_over_mavlink(sortie):
    result, mission, fenced = sortie
    astray, _ = _astray(result, mission)
    home = (astray.home_lat_deg, astray.home_lon_deg, 0.0)
    params = SimParams.for_vehicle("boat", turn_radius_m=25.0)
    flight = FlightSim(params=params, speedup=20000, position_hz=1.0)
    with (
        MockAutopilot(
            "boat",
            home=home,
            timing=FAST_MOCK,
            flight=flight,
            params={"FENCE_ENABLE": 1, "FENCE_ACTION": 2},
        ) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload(astray).ok
        assert client.upload_items(fenced.fence.mission_items(), 1).verified
        log = fly(client, astray, time_limit_s=50_000, position_hz=1.0)
    assert not log.completed and log.end_reason.startswith("left AUTO for HOLD")
    assert any(t.startswith("Fence breached") for t in log.statustexts)


def test_simulate_reports_the_breach_of_an_edited_plan_and_exits_1(sortie, tmp_path, capsys):
    result, mission, fenced = sortie
    astray, seq = _astray(result, mission)
    path = tmp_path / "astray.plan"
    path.write_text(mission_file_text(astray, ".plan", fenced.fence, fenced.rally))
    args = ["simulate", str(path), "--lake", str(SAMPLE), "--swath-width", "60"]
    rc = cli.main([*args, "--turn-radius", "25"])
    out = capsys.readouterr().out
    assert rc == 1 and f"fence: BREACHED at item {seq}" in out
