"""The simulated vehicle against the tracks real ArduPilot SITL flew with our missions
(../shared/sitl_records: ArduRover motorboat and ArduPlane, V4.7.0-dev)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mission_planner.flown import flown_report, mission_geometry
from mission_planner.geo import load_area
from mission_planner.mission import read_mission
from mission_planner.sim.vehicle import SimParams, simulate
from mission_planner.testing.recorded_track import pass_cross_track_m, read_recorded_track
from mission_planner.testing.survey import LocalProjection
from tests.conftest import GEODATA, sitl_record


def test_a_boat_tracks_its_passes_as_closely_as_ardurover_sitl_did():
    """The pond mission as SITL flew it: WP_SPEED 5 m/s ruled (the mission's speed came before
    its first waypoint, which ArduRover refuses), from where the boat had drifted to."""
    mission = dataclasses.replace(
        read_mission(sitl_record("rover_pond_flight/uploaded.waypoints")), vehicle="boat"
    )
    proj = LocalProjection(lon0=mission.home_lon_deg, lat0=mission.home_lat_deg)
    geometry = mission_geometry(mission, proj.to_xy)
    sitl = read_recorded_track(
        sitl_record("rover_pond_flight/track_sitl.geojson"), geometry, proj.to_xy
    )
    start = (float(sitl.x_m[0]), float(sitl.y_m[0]))
    # The drift before arming (13 m in the 211 s before the recorded flight) is all the water
    # moved the boat; the motorboat turned as tight as 4 m on the track, at low speed.
    drift = np.hypot(*start) / sitl.t_s[0]
    assert drift < 0.1
    direction = np.asarray(start) / np.hypot(*start)
    params = SimParams.for_vehicle(
        "boat", cruise_speed_m_s=5.0, turn_radius_m=4.0, current_m_s=tuple(drift * direction)
    )
    result = simulate(mission, params, proj.to_xy, start_xy=start)
    assert result.completed
    assert any("DO_CHANGE_SPEED 2 m/s refused" in note for note in result.notes)
    real = max(pass_cross_track_m(geometry, sitl).values())
    ours = max(pass_cross_track_m(geometry, result.track).values())
    assert real == pytest.approx(0.37, abs=0.01)
    assert real / 2.0 <= ours <= 2.0 * real
    # Slow through the turns, as ArduRover's S-curves are: within a fifth of SITL's time.
    assert result.time_s == pytest.approx(sitl.duration_s, rel=0.2)


def test_a_plane_loses_the_passes_arduplane_sitl_lost():
    mission = read_mission(sitl_record("plane_sortie_flight/uploaded.plan"))
    area = load_area(GEODATA / "sample_lake.geojson")
    geometry = mission_geometry(mission, area.from_lonlat_xy)
    sitl = read_recorded_track(
        sitl_record("plane_sortie_flight/track_sitl.geojson"), geometry, area.from_lonlat_xy
    )
    real = flown_report(geometry, sitl, area.polygon, 60.0, vehicle="plane")
    flown = simulate(mission, SimParams.for_vehicle("plane"), area.from_lonlat_xy).track
    ours = flown_report(geometry, flown, area.polygon, 60.0, vehicle="plane")
    real_lost = {p.index for p in real.lost_passes}
    ours_lost = {p.index for p in ours.lost_passes}
    assert real_lost == {1, 12, 15, 22}
    assert ours_lost == {12, 15, 22}
    # Pass 1, the first after take-off, is just over the 95 % line in the simulator: 93.6 %
    # of its strip on SITL, 95.5 % here.
    assert ours.passes[0].strip_coverage == pytest.approx(real.passes[0].strip_coverage, abs=0.03)
    assert ours.achieved_over_planned == pytest.approx(real.achieved_over_planned, abs=0.005)
