"""The MAVSDK backend (mavsdk 4.x, in-process, no mavsdk_server) against the same mock."""

from __future__ import annotations

import pytest

from mission_planner import cli_link
from mission_planner.errors import VehicleRejected
from mission_planner.link import connect
from mission_planner.mission import MavCmd, write_mission_file
from mission_planner.sim.mock_autopilot import MockAutopilot, MockTiming
from tests.link.link_support import FAST_CLI, FAST_GCS, boat_mission, plane_600

pytest.importorskip("mavsdk", reason="the mavsdk extra is not installed")

# MAVSDK's own timers are fixed (about a second); a mock re-requesting every 10 ms floods it
# and, on a loaded machine, made its upload time out. These timers are still 4x ArduPilot's.
FAST_MOCK = MockTiming(rerequest_s=0.25, upload_timeout_s=8.0, heartbeat_s=0.1)


def test_mavsdk_uploads_and_downloads_the_mission():
    mission = boat_mission(4, camera_trigger_m=10.0)
    with MockAutopilot("boat", timing=FAST_MOCK) as mock:
        with connect(mock.udp_connection, backend="mavsdk", timing=FAST_GCS) as client:
            assert client.backend == "mavsdk"
            report = client.upload(mission, timeout_s=30)
            back = client.download(timeout_s=30)
            client.clear(timeout_s=10)
        stored_after_clear = mock.mission()
    assert report.ok and report.items == len(mission.items)
    assert len(back.items) == len(mission.items)
    for want, got in zip(mission.items[1:], back.items[1:], strict=True):
        assert got.command == want.command
        if want.command == MavCmd.NAV_WAYPOINT:
            assert (got.x, got.y, got.z) == (want.x, want.y, want.z)
    assert (back.home_lat_deg, back.home_lon_deg) == (mock.home[0], mock.home[1])
    assert len(stored_after_clear) == 1


def test_mavsdk_600_items_over_tcp_and_from_the_cli(tmp_path, capsys):
    mission = plane_600()
    path = write_mission_file(mission, tmp_path / "p.plan")
    with MockAutopilot("plane", timing=FAST_MOCK) as mock:
        rc = cli_link.main(
            [
                "upload",
                str(path),
                "--connection",
                mock.tcp_connection,
                "--backend",
                "mavsdk",
                *FAST_CLI,
                "-q",
            ]
        )
        stored = mock.mission()
    assert rc == 0, capsys.readouterr().err
    assert [it.command for it in stored] == [it.command for it in mission.items]


def test_mavsdk_reports_the_vehicle_refusal():
    with MockAutopilot("boat", max_items=20, timing=FAST_MOCK) as mock:
        with (
            connect(mock.udp_connection, backend="mavsdk", timing=FAST_GCS) as client,
            pytest.raises(VehicleRejected) as err,
        ):
            client.upload(boat_mission(4), timeout_s=10)
        assert mock.stats.items_stored == 0
    assert err.value.result == "TOO_MANY_MISSION_ITEMS"


def test_mavsdk_refuses_a_plan_with_a_fence_before_sending_the_mission(tmp_path, capsys):
    from mission_planner.mission.files import mission_file_text
    from mission_planner.mission.geofence import FenceZone, Geofence

    mission = boat_mission(4)
    lat, lon = mission.home_lat_deg, mission.home_lon_deg
    square = ((lat, lon), (lat, lon + 0.01), (lat + 0.01, lon + 0.01), (lat + 0.01, lon))
    path = tmp_path / "fenced.plan"
    path.write_text(mission_file_text(mission, ".plan", Geofence((FenceZone(True, square),))))
    with MockAutopilot("boat", timing=FAST_MOCK) as mock:
        args = ["upload", str(path), "--connection", mock.udp_connection, "--backend", "mavsdk"]
        assert cli_link.main([*args, *FAST_CLI]) == 2
        assert len(mock.mission()) == 1  # nothing sent
    assert "does not send fences" in capsys.readouterr().err
