"""Mission files: .waypoints loads in pymavlink's mavwp, .plan has what QGC reads, round trips."""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import replace

import pytest

from mission_planner.errors import InvalidOption
from mission_planner.mission import (
    PROFILES,
    Mission,
    build_mission,
    get_profile,
    read_mission,
    write_mission_file,
    write_mission_files,
    write_missions,
)
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()


@pytest.fixture
def boat_mission() -> Mission:
    return build_mission(
        lawnmower_path(4),
        PROJ.to_lonlat,
        PROFILES["boat"],
        home_lonlat=PROJ.origin,
        camera_trigger_m=8.0,
    )


@pytest.fixture
def plane_mission() -> Mission:
    return build_mission(
        lawnmower_path(3, 400, 100, 50),
        PROJ.to_lonlat,
        get_profile("plane"),
        home_lonlat=PROJ.origin,
    )


def test_waypoints_file_is_wpl110_with_12_tab_columns_and_8_decimals(tmp_path, boat_mission):
    (path,) = write_mission_files(boat_mission, tmp_path, suffixes=(".waypoints",))
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    assert len(lines) == len(boat_mission.items) + 1
    number = re.compile(r"^-?\d+\.\d{8}$")
    for line in lines[1:]:
        cols = line.split("\t")
        assert len(cols) == 12
        assert all(c.isdigit() for c in cols[:4] + cols[11:])
        assert all(number.match(c) for c in cols[4:11]), line


def test_waypoints_file_loads_with_pymavlink_mavwp_unchanged(tmp_path, boat_mission):
    (path,) = write_mission_files(boat_mission, tmp_path, suffixes=(".waypoints",))
    saved = dict(os.environ)  # importing mavutil sets MAVLINK_DIALECT; keep this test clean
    try:
        from pymavlink import mavwp

        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) == len(boat_mission.items)
        for it in boat_mission.items:
            w = loader.wp(it.seq)
            assert (w.seq, w.frame, w.command, w.current, w.autocontinue) == (
                it.seq,
                it.frame,
                it.command,
                it.current,
                it.autocontinue,
            )
            assert (w.param1, w.param2, w.param3, w.param4) == pytest.approx(it.params, abs=1e-8)
            assert (w.x, w.y, w.z) == pytest.approx((it.x, it.y, it.z), abs=1e-8)
    finally:
        os.environ.clear()
        os.environ.update(saved)


def test_plan_file_has_every_field_qgroundcontrol_reads(tmp_path, plane_mission):
    (path,) = write_mission_files(plane_mission, tmp_path, suffixes=(".plan",))
    doc = json.loads(path.read_text())
    # PlanMasterController: fileType/version/groundStation, then mission, geoFence, rallyPoints.
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    assert isinstance(doc["groundStation"], str)
    assert doc["geoFence"] == {"version": 2, "circles": [], "polygons": []}
    assert doc["rallyPoints"] == {"version": 2, "points": []}
    m = doc["mission"]
    # MissionController::_loadJsonMissionFileV2 keys and types.
    assert m["version"] == 2
    assert m["firmwareType"] == 3  # MAV_AUTOPILOT_ARDUPILOTMEGA
    assert m["vehicleType"] == 1  # MAV_TYPE_FIXED_WING
    assert m["cruiseSpeed"] == 18.0 and isinstance(m["hoverSpeed"], float)
    assert m["plannedHomePosition"] == [PROJ.lat0, PROJ.lon0, 0.0]
    assert len(m["items"]) == len(plane_mission.items) - 1  # home is plannedHomePosition
    for k, item in enumerate(m["items"], start=1):
        # MissionItem::load: type, frame, command, params[7], autoContinue, doJumpId.
        assert item["type"] == "SimpleItem"
        assert isinstance(item["autoContinue"], bool)
        assert isinstance(item["command"], int) and isinstance(item["frame"], int)
        assert item["doJumpId"] == k
        assert len(item["params"]) == 7
        assert all(p is None or isinstance(p, int | float) for p in item["params"])
        src = plane_mission.items[k]
        assert item["params"][4:] == [src.x, src.y, src.z]
    boat = json.loads(
        write_mission_files(
            replace(plane_mission, vehicle="boat"), tmp_path / "b", suffixes=(".plan",)
        )[0].read_text()
    )
    assert boat["mission"]["vehicleType"] == 11  # MAV_TYPE_SURFACE_BOAT


@pytest.mark.parametrize("suffix", [".plan", ".waypoints", ".geojson"])
def test_every_format_reads_back_the_same_items(tmp_path, boat_mission, suffix):
    target = write_mission_file(boat_mission, tmp_path / f"m{suffix}")
    back = read_mission(target)
    assert back.items == boat_mission.items
    assert (back.home_lat_deg, back.home_lon_deg) == (
        boat_mission.home_lat_deg,
        boat_mission.home_lon_deg,
    )
    if suffix != ".waypoints":  # WPL carries no vehicle type
        assert back.vehicle == "boat"


def test_nan_params_survive_every_format(tmp_path, boat_mission):
    items = list(boat_mission.items)
    items[3] = replace(items[3], param4=math.nan)
    m = replace(boat_mission, items=tuple(items))
    for suffix in (".plan", ".waypoints", ".geojson"):
        back = read_mission(write_mission_file(m, tmp_path / f"n{suffix}"))
        assert math.isnan(back.items[3].param4)
    plan = json.loads((tmp_path / "n.plan").read_text())
    assert plan["mission"]["items"][2]["params"][3] is None  # QGC writes NaN as null


def test_sorties_are_numbered(tmp_path, boat_mission):
    written = write_missions([boat_mission, boat_mission], tmp_path)
    assert sorted(p.name for p in written) == sorted(
        f"mission_{k}{s}" for k in (1, 2) for s in (".plan", ".waypoints", ".geojson")
    )


def test_a_failed_write_leaves_nothing_behind(tmp_path, boat_mission, monkeypatch):
    calls = {"n": 0}
    real_fsync = os.fsync

    def failing_fsync(fd):
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError(28, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", failing_fsync)
    with pytest.raises(OSError):
        write_mission_files(boat_mission, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_bad_files_say_what_and_where(tmp_path):
    bad = tmp_path / "bad.waypoints"
    bad.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t45\t10\t0\n")
    with pytest.raises(InvalidOption, match=r"bad.waypoints:2: 11 columns, expected 12"):
        read_mission(bad)
    bad.write_text("QGC WPL 100\n")
    with pytest.raises(InvalidOption, match="expected 'QGC WPL 110'"):
        read_mission(bad)
    survey = tmp_path / "survey.plan"
    survey.write_text(
        json.dumps(
            {
                "fileType": "Plan",
                "version": 1,
                "mission": {
                    "items": [{"type": "ComplexItem"}],
                    "plannedHomePosition": [45, 10, 0],
                    "firmwareType": 3,
                },
            }
        )
    )
    with pytest.raises(InvalidOption, match="only SimpleItem"):
        read_mission(survey)
    with pytest.raises(InvalidOption, match="unknown mission file type"):
        read_mission(tmp_path / "m.kml")
