"""sitl_scripts/fly_mission.py, run as a user runs it: no SITL, a SITL stand-in, the flying mock."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from mission_planner.link.sitl import EXIT_NO_SITL, mission_home, sitl_command
from mission_planner.mission import write_mission_file
from mission_planner.sim.mock_autopilot import FlightSim, MockAutopilot
from mission_planner.sim.vehicle import SimParams
from tests.conftest import ROOT
from tests.sim.sim_support import (
    FAST_MOCK,
    SAMPLE,
    lawnmower_mission,
    rectangle_lake,
    sample_boat_mission,
)

SCRIPT = ROOT / "sitl_scripts" / "fly_mission.py"


def _run(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
    )


def test_without_a_sitl_binary_it_says_how_to_build_one_and_exits_3(tmp_path):
    mission = write_mission_file(lawnmower_mission(), tmp_path / "m.plan")
    lake = rectangle_lake(tmp_path / "lake.geojson")
    common = [str(mission), "--lake", str(lake), "--swath-width", "16"]
    for extra in ([], ["--sitl", str(tmp_path / "no" / "ardurover")]):
        done = _run(*common, *extra)
        assert done.returncode == EXIT_NO_SITL == 3
        assert (
            "git clone --recurse-submodules https://github.com/ArduPilot/ardupilot" in done.stderr
        )
        assert "./waf configure --board sitl" in done.stderr and "./waf rover" in done.stderr
        assert done.stdout == ""


def test_against_the_flying_mock_it_uploads_flies_records_and_reports(tmp_path):
    mission = sample_boat_mission()
    path = write_mission_file(mission, tmp_path / "boat.plan")
    out = tmp_path / "flown"
    params = SimParams.for_vehicle("boat", turn_radius_m=25.0)
    home = (mission.home_lat_deg, mission.home_lon_deg, 0.0)
    flight = FlightSim(params=params, speedup=20000)
    with MockAutopilot("boat", home=home, timing=FAST_MOCK, flight=flight) as mock:
        connection = mock.udp_connection
        done = _run(
            str(path),
            "--lake",
            str(SAMPLE),
            "--swath-width",
            "60",
            "--connection",
            connection,
            "--out",
            str(out),
            "--json",
        )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout[: done.stdout.rindex("}") + 1])
    assert report["flown_by"] == f"the vehicle on {connection}"
    assert report["completed"] and report["end_reason"] == "mission complete"
    assert report["achieved_coverage"] >= 0.98 * report["planned_coverage"]
    assert "uploaded" in done.stderr and "armed" in done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["flown.png", "track.geojson"]


def _fake_ardupilot_tree(root: Path, name: str = "ardurover") -> Path:
    """build/sitl/bin/NAME (the stand-in) and the parameter files where ArduPilot keeps them:
    Tools/autotest/default_params/{rover,motorboat}.parm and Tools/autotest/models/plane.parm
    (which, like ArduPlane's, leaves RTL_AUTOLAND at its default 0)."""
    autotest = root / "Tools" / "autotest"
    (autotest / "default_params").mkdir(parents=True)
    (autotest / "models").mkdir(parents=True)
    for name_ in ("rover.parm", "motorboat.parm"):
        (autotest / "default_params" / name_).write_text("WP_RADIUS 2\n")
    (autotest / "models" / "plane.parm").write_text("WP_RADIUS 90\nRTL_AUTOLAND 0\n")
    binary = root / "build" / "sitl" / "bin" / name
    binary.parent.mkdir(parents=True)
    fake = Path(__file__).with_name("fake_sitl.py")
    binary.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{fake}" "$@"\n')
    binary.chmod(binary.stat().st_mode | stat.S_IXUSR)
    return binary


def test_with_a_sitl_binary_it_starts_it_at_home_with_its_defaults_and_stops_it(tmp_path):
    binary = _fake_ardupilot_tree(tmp_path / "ardupilot")
    mission = lawnmower_mission()
    path = write_mission_file(mission, tmp_path / "m.waypoints")
    lake = rectangle_lake(tmp_path / "lake.geojson")
    done = _run(
        str(path),
        "--lake",
        str(lake),
        "--swath-width",
        "16",
        "--sitl",
        str(binary),
        "--model",
        "motorboat",
        "--speedup",
        "2000",
    )
    assert done.returncode == 0, done.stderr
    assert "completed (mission complete)" in done.stdout
    assert "ArduPilot SITL ardurover --model motorboat" in done.stdout
    started = next(line for line in done.stderr.splitlines() if line.startswith("starting "))
    assert "--defaults" in started and "motorboat.parm" in started
    assert "--serial0 udpclient:127.0.0.1:" in started
    assert "--serial1 none --serial2 none" in started and " -S " not in started
    # The start-up races SITL has, which the stand-in plays: it initialises (0 items), then
    # refuses AUTO until it has a position; the script waits each out.
    assert "waiting for the vehicle to finish initialising" in done.stderr
    assert "waiting for the vehicle to accept AUTO" in done.stderr
    pids = subprocess.run(["pgrep", "-f", str(binary.parent)], capture_output=True, text=True)
    assert pids.stdout.strip() == ""  # SITL was stopped with the script
    assert not list(Path(tempfile.gettempdir()).glob(f"mission-planner-sitl-*/{path.name}"))


def test_a_plane_with_rtl_autoland_0_is_refused_at_once_and_flies_with_set_params(tmp_path):
    binary = _fake_ardupilot_tree(tmp_path / "ardupilot", "arduplane")
    mission = lawnmower_mission("plane", turn_radius_m=8.0, speed_m_s=12.0)
    path = write_mission_file(mission, tmp_path / "m.plan")
    lake = rectangle_lake(tmp_path / "lake.geojson", margin_m=400.0)
    common = [str(path), "--lake", str(lake), "--swath-width", "16", "--sitl", str(binary)]
    common += ["--model", "plane", "--speedup", "2000"]
    refused = _run(*common)
    assert refused.returncode == 2
    assert "RTL_AUTOLAND = 0 on the vehicle, the mission needs 1 or 2" in refused.stderr
    assert "--set-params" in refused.stderr
    flown = _run(*common, "--set-params")
    assert flown.returncode == 0, flown.stderr
    assert "set RTL_AUTOLAND from 0 to 2 (verified by read-back)" in flown.stderr
    assert "flight             completed" in flown.stdout


def test_the_sitl_command_line_is_what_sim_vehicle_py_passes():
    mission = lawnmower_mission()
    lat, lon, alt, heading = mission_home(mission)
    assert (lat, lon) == (45.0, 10.0) and heading == pytest.approx(0.0, abs=1.0)  # north first
    cmd = sitl_command(
        Path("/x/ardurover"),
        "motorboat",
        (lat, lon, alt, heading),
        speedup=10,
        defaults=[Path("/p/rover.parm"), Path("/p/motorboat.parm")],
        serial0="udpclient:127.0.0.1:14551",
    )
    assert cmd[:2] == ["/x/ardurover", "-w"] and "-S" not in cmd
    assert cmd[-4:] == ["--serial1", "none", "--serial2", "none"]
    assert cmd[cmd.index("--home") + 1] == "45.0000000,10.0000000,0.0,0"
    assert cmd[cmd.index("--defaults") + 1] == "/p/rover.parm,/p/motorboat.parm"
    assert cmd[cmd.index("--serial0") + 1] == "udpclient:127.0.0.1:14551"
    assert os.fspath(SCRIPT).endswith("sitl_scripts/fly_mission.py")
