"""The simulated vehicle: ArduPilot's waypoint logic, L1 tracking, turn limits, current, planes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mission_planner.errors import InvalidOption
from mission_planner.flown import flown_report, mission_geometry
from mission_planner.geo import load_area
from mission_planner.mission import MavCmd, MavFrame, Mission, MissionItem, home_item
from mission_planner.sim.vehicle import SimParams, SimResult, SimVehicle, simulate
from tests.sim.sim_support import PROJ, lawnmower_mission, rectangle_lake


def _line_mission(points_xy, vehicle: str = "boat", speed: float = 2.0) -> Mission:
    lon, lat = PROJ.to_lonlat(
        np.array([p[0] for p in points_xy]), np.array([p[1] for p in points_xy])
    )
    items = [home_item(PROJ.lat0, PROJ.lon0)]
    items.append(MissionItem(1, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1, param2=speed))
    for x, y in zip(lon, lat, strict=True):
        items.append(
            MissionItem(len(items), MavFrame.GLOBAL_RELATIVE_ALT, MavCmd.NAV_WAYPOINT, x=y, y=x)
        )
    return Mission(tuple(items), vehicle, PROJ.lat0, PROJ.lon0)


def test_a_straight_leg_takes_its_length_over_speed_and_stops_inside_wp_radius():
    mission = _line_mission([(300.0, 0.0)])
    params = SimParams.for_vehicle("boat", wp_radius_m=2.0)
    result = simulate(mission, params, PROJ.to_xy)
    track = result.track
    assert track.completed and track.end_reason == "mission complete"
    assert track.reached == (2,)
    # 300 m at 2 m/s, from rest and to rest at ATC_ACCEL_MAX 1 m/s² (1 s lost at each end).
    assert result.time_s == pytest.approx(300.0 / 2.0 + 2.0, rel=0.01)
    assert math.hypot(track.x_m[-1] - 300.0, track.y_m[-1]) <= 2.0 + 0.5
    assert result.leg_errors.max_m.max() < 0.05


def test_turn_rate_never_exceeds_speed_over_radius():
    mission = _line_mission([(200.0, 0.0), (200.0, 60.0), (0.0, 60.0)])
    params = SimParams.for_vehicle("boat", turn_radius_m=20.0, dt_s=0.1)
    track = simulate(mission, params, PROJ.to_xy).track
    rate = np.abs(np.angle(np.exp(1j * np.diff(track.heading_rad)))) / np.diff(track.t_s)
    assert rate.max() <= 2.0 / 20.0 + 1e-9
    assert track.completed


def test_a_boat_starts_facing_its_first_leg_past_a_launch_waypoint_at_home():
    # A sortie's first waypoint is its launch site, home itself: SITL starts facing the first
    # leg (sitl_records README), so the boat must not start facing east and swing round.
    mission = _line_mission([(0.0, 0.0), (0.0, -200.0)])
    track = simulate(mission, SimParams.for_vehicle("boat"), PROJ.to_xy).track
    assert track.heading_rad[0] == pytest.approx(-math.pi / 2)
    assert np.abs(track.x_m).max() < 0.05


def test_a_larger_acceptance_radius_cuts_corners_earlier():
    mission = _line_mission([(200.0, 0.0), (200.0, 200.0)])
    corner = np.array([200.0, 0.0])
    closest = []
    for radius in (1.0, 25.0):
        params = SimParams.for_vehicle("boat", wp_radius_m=radius, turn_radius_m=5.0)
        track = simulate(mission, params, PROJ.to_xy).track
        closest.append(np.hypot(track.x_m - corner[0], track.y_m - corner[1]).min())
    assert closest[0] < 1.5 < 5.0 < closest[1]


def test_the_l1_controller_holds_the_leg_in_a_cross_current():
    mission = _line_mission([(600.0, 0.0)])
    params = SimParams.for_vehicle("boat", current_m_s=(0.0, 0.8))
    result = simulate(mission, params, PROJ.to_xy)
    track = result.track
    later = track.x_m > 100.0  # once captured, the crab angle holds the line
    assert np.abs(track.y_m[later]).max() < 0.5
    assert result.time_s == pytest.approx(598.0 / 2.0, rel=0.02)  # ground speed is held
    headings = track.heading_rad[later]
    # Ground speed 2 m/s along the leg: the water velocity is (2, -0.8), a 21.8 degree crab.
    assert np.degrees(np.median(headings)) == pytest.approx(-21.8, abs=0.5)


def test_a_boat_flies_the_lawnmower_inside_the_water_and_covers_what_was_planned(tmp_path):
    mission = lawnmower_mission()
    lake = load_area(rectangle_lake(tmp_path / "lake.geojson"))
    result = simulate(mission, SimParams.for_vehicle("boat"), lake.from_lonlat_xy)
    geometry = mission_geometry(mission, lake.from_lonlat_xy)
    report = flown_report(geometry, result.track, lake.polygon, 16.0, vehicle="boat")
    assert report.completed and report.end_reason == "mission complete"
    assert report.achieved_coverage >= 0.995 * report.planned_coverage
    assert report.min_shore_distance_m > 30.0 and report.outside_water_m == 0.0
    assert not report.lost_passes
    assert report.xtrack_max_m < 1.0


def test_a_plane_takes_off_climbs_flies_and_lands():
    mission = lawnmower_mission("plane", turn_radius_m=8.0, speed_m_s=12.0)
    params = SimParams.for_vehicle("plane", turn_radius_m=8.0)
    result = simulate(mission, params, PROJ.to_xy)
    track = result.track
    assert track.completed and track.end_reason == "landed"
    takeoff = next(it.seq for it in mission.items if it.command == MavCmd.NAV_TAKEOFF)
    assert track.reached[0] == takeoff
    assert track.alt_m.max() == pytest.approx(100.0, abs=0.5)
    assert track.alt_m[-1] == 0.0
    land = mission.items[-1]
    lx, ly = PROJ.to_xy(np.array([land.y]), np.array([land.x]))
    assert math.hypot(track.x_m[-1] - lx[0], track.y_m[-1] - ly[0]) < 15.0


def test_a_mission_that_cannot_finish_stops_at_the_time_limit():
    mission = _line_mission([(5000.0, 0.0)])
    result = simulate(mission, SimParams.for_vehicle("boat", time_limit_s=100.0), PROJ.to_xy)
    assert not result.completed and "time limit" in result.track.end_reason
    assert result.time_s == pytest.approx(100.0, abs=1.0)


def test_stepping_reports_reached_items_in_order():
    mission = _line_mission([(50.0, 0.0), (50.0, 50.0)])
    vehicle = SimVehicle(mission, SimParams.for_vehicle("boat"), PROJ.to_xy)
    assert vehicle.seq == 2
    while not vehicle.done:
        vehicle.step(0.2)
    assert vehicle.events == [("reached", 2), ("reached", 3)]


def test_bad_parameters_are_refused_with_the_reason():
    with pytest.raises(InvalidOption, match="turn radius"):
        SimParams.for_vehicle("boat", turn_radius_m=0.0)
    with pytest.raises(InvalidOption, match="boat, plane"):
        SimParams(vehicle="copter", turn_radius_m=1, wp_radius_m=1, cruise_speed_m_s=1)


def _pass_speeds(mission: Mission, params: SimParams) -> tuple[np.ndarray, SimResult]:
    """Ground speed of every step flown on a pass (m/s), and the flight."""
    result = simulate(mission, params, PROJ.to_xy)
    track = result.track
    on_pass = mission_geometry(mission, PROJ.to_xy).pass_index(track.seq) > 0
    step = np.hypot(np.diff(track.x_m), np.diff(track.y_m)) / np.diff(track.t_s)
    return step[on_pass[1:]], result


def test_a_boat_refuses_a_speed_before_its_first_waypoint_and_runs_at_wp_speed():
    # What ArduRover SITL did with the missions written before the fix
    # (../shared/sitl_records/README.md): AUTO starts in Loiter, which refuses DO_CHANGE_SPEED.
    mission = _line_mission([(300.0, 0.0), (300.0, 40.0)], speed=2.0)
    result = simulate(mission, SimParams.for_vehicle("boat", cruise_speed_m_s=5.0), PROJ.to_xy)
    track = result.track
    first_leg = (track.seq == 2) & (track.x_m > 50.0) & (track.x_m < 250.0)
    speed = np.hypot(np.diff(track.x_m), np.diff(track.y_m)) / np.diff(track.t_s)
    assert np.median(speed[first_leg[1:]]) == pytest.approx(5.0, abs=0.05)
    assert any("DO_CHANGE_SPEED 2 m/s refused" in note for note in result.notes)


def test_the_planned_boat_mission_runs_its_passes_at_the_survey_speed_whatever_wp_speed():
    mission = lawnmower_mission(speed_m_s=2.0)
    speeds, result = _pass_speeds(mission, SimParams.for_vehicle("boat", cruise_speed_m_s=5.0))
    assert result.completed and not result.notes
    assert np.median(speeds) == pytest.approx(2.0, abs=0.02) and speeds.max() < 2.1


def test_a_plane_takes_its_speed_before_the_first_waypoint():
    mission = lawnmower_mission("plane", turn_radius_m=8.0, speed_m_s=12.0)
    speeds, _ = _pass_speeds(mission, SimParams.for_vehicle("plane", cruise_speed_m_s=22.0))
    assert np.median(speeds) == pytest.approx(12.0, abs=0.2)
