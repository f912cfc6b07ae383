"""The campaign from the command line: sites with negative longitudes, stale files, errors,
and resuming an interrupted sortie."""

from __future__ import annotations

import json
import re

import numpy as np

from mission_planner.campaign.resume import restart_item
from mission_planner.cli import main
from mission_planner.flown.fly import fly
from mission_planner.geo import load_area
from mission_planner.geofence.check import check_fence
from mission_planner.link import connect
from mission_planner.mission import MavCmd, read_mission
from mission_planner.mission.check import track_inside
from mission_planner.mission.files import read_plan_safety
from mission_planner.sim.mock_autopilot import FlightSim, MockAutopilot
from mission_planner.sim.vehicle import SimParams
from tests.conftest import GEODATA
from tests.sim.sim_support import FAST_GCS, FAST_MOCK

SAMPLE = str(GEODATA / "sample_lake.geojson")
BOAT = ["plan", SAMPLE, "--vehicle", "boat", "--swath-width", "60", "--turn-radius", "25"]
BOAT += ["--iterations", "300", "--quiet", "--endurance", "2"]


def _shore(fraction: float) -> str:
    area = load_area(SAMPLE)
    p = area.polygon.geoms[0].exterior.interpolate(fraction, normalized=True)
    lon, lat = area.to_lonlat(np.array([p.x]), np.array([p.y]))
    return f"{lon[0]:.6f},{lat[0]:.6f}"


def test_launch_sites_with_negative_longitudes_plan_a_campaign_and_resume_a_sortie(
    tmp_path, capsys
):
    out = tmp_path / "o"
    site = _shore(0.3)
    assert site.startswith("-")  # the sample lake is in South Carolina: west of Greenwich
    assert main([*BOAT, "--launch", site, "--start", site, "--out", str(out)]) == 0
    table = capsys.readouterr().out
    assert "sorties" in table and "launch sites given" in table
    assert "site 1" in table and "snapped" in table and "m into the water" in table
    doc = json.loads((out / "plan.json").read_text())
    sorties = doc["summary"]["campaign"]["sorties"]
    assert len(sorties) >= 3 and all(s["site"] == 1 for s in sorties)

    # sortie 2 stopped while heading to an item in its middle: resume it
    original = read_mission(out / "mission_2.waypoints")
    current = len(original.items) // 2
    assert main(["resume", str(out), "--sortie", "2", "--from-item", str(current)]) == 0
    said = capsys.readouterr().out
    assert "mission_2 resumed at item" in said
    resumed = read_mission(out / "resume_2.waypoints")
    items = resumed.items
    assert (items[0].x, items[0].y) == (original.items[0].x, original.items[0].y)  # home
    restart = max(
        k
        for k in range(1, current)
        if original.items[k].command == MavCmd.NAV_WAYPOINT and original.items[k].is_global
    )
    tail = [(it.command, it.x, it.y) for it in original.items[restart:]]
    assert [(it.command, it.x, it.y) for it in items[-len(tail) :]] == tail  # the rest, whole
    assert len(items) < len(original.items)
    area = load_area(SAMPLE)
    safe = area.polygon.buffer(-5.0).buffer(0.5)
    assert track_inside(resumed, area.from_lonlat_xy, safe) == (1.0, None)  # by water
    # the sortie's fence and rally points go with it, and hold the resumed way too
    fence, rally = read_plan_safety(out / "mission_2.plan")
    assert fence.zones and read_plan_safety(out / "resume_2.plan") == (fence, rally)
    assert check_fence(fence, [resumed], area.from_lonlat_xy).inside
    assert main(["resume", str(out), "--sortie", "2", "--from-item", str(current)]) == 2
    assert "would overwrite resume_2" in capsys.readouterr().err

    # From the vehicle: the boat drove part of sortie 2 and its link was lost; resume reads
    # where it is from the MISSION_CURRENT it streams.
    flight = FlightSim(params=SimParams.for_vehicle("boat", turn_radius_m=25.0), speedup=500)
    home = (original.home_lat_deg, original.home_lon_deg, 0.0)
    with MockAutopilot("boat", home=home, timing=FAST_MOCK, flight=flight) as mock:
        with connect(mock.udp_connection, timing=FAST_GCS) as client:
            assert client.upload(original).ok
            log = fly(client, original, time_limit_s=1200, position_hz=1.0)
        assert not log.completed and log.reached
        args = ["resume", str(out), "--sortie", "2", "--connection", mock.udp_connection]
        assert main([*args, "--overwrite"]) == 0
    heading_to = int(re.search(r"heading to item (\d+)", capsys.readouterr().out).group(1))
    assert heading_to > max(log.reached)  # where the vehicle is, not where the plan began
    resumed = read_mission(out / "resume_2.waypoints")
    restart = restart_item(original, heading_to)
    tail = [(it.command, it.x, it.y) for it in original.items[restart:]]
    assert [(it.command, it.x, it.y) for it in resumed.items[-len(tail) :]] == tail


def test_overwrite_removes_the_mission_files_of_an_earlier_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    for name in ("mission_40.plan", "mission_40.waypoints", "vehicle-3_2.geojson"):
        (out / name).write_text("an earlier lake's sortie")
    (out / "notes.txt").write_text("mine")
    ramps = tmp_path / "ramps.geojson"  # two boat ramps, as a GIS layer of Points holds them
    points = [[float(v) for v in _shore(f).split(",")] for f in (0.1, 0.6)]
    ramps.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {"type": "Point", "coordinates": p},
                    }
                    for p in points
                ],
            }
        )
    )
    assert main([*BOAT, "--launches", str(ramps), "--out", str(out), "--overwrite"]) == 0
    said = capsys.readouterr().out
    assert "removed 3 mission files of an earlier run" in said
    assert "site 2" in said
    names = {p.name for p in out.iterdir()}
    assert "mission_40.plan" not in names and "vehicle-3_2.geojson" not in names
    assert "notes.txt" in names and "mission_1.plan" in names
    sites = json.loads((out / "plan.json").read_text())["summary"]["campaign"]["sites"]
    assert [s["given"] for s in sites] == [True, True]


def test_a_launches_file_without_points_is_refused_naming_the_feature(tmp_path, capsys):
    bad = tmp_path / "ramps.geojson"
    bad.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
                    }
                ],
            }
        )
    )
    out = tmp_path / "o"
    assert main([*BOAT, "--launches", str(bad), "--out", str(out)]) == 2
    assert "feature 0: geometry is 'LineString', not a Point" in capsys.readouterr().err
    assert not out.exists()


def test_an_endurance_too_short_writes_nothing_and_says_what_is_needed(tmp_path, capsys):
    out = tmp_path / "o"
    assert main([*BOAT, "--endurance", "0.05", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "from the nearest launch site" in err and "Give an --endurance of at least" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def test_single_mission_refuses_a_survey_over_the_item_limit(tmp_path, capsys):
    out = tmp_path / "o"
    assert main([*BOAT, "--single-mission", "--out", str(out)]) == 2
    assert "items but the boat profile's limit is 655" in capsys.readouterr().err
    assert not out.exists()
