"""Fence and rally points over real loopback sockets: sent with the mission, verified by
read-back, read and cleared by type, and refused as ArduPilot refuses them."""

from __future__ import annotations

import pytest

from mission_planner import cli_link
from mission_planner.errors import VehicleRejected
from mission_planner.link import connect
from mission_planner.mission.files import mission_file_text
from mission_planner.mission.geofence import FenceZone, Geofence, RallyPoint, fence_from_items
from mission_planner.sim.mock_autopilot import Faults, MockAutopilot
from tests.link.link_support import FAST_CLI, FAST_GCS, FAST_MOCK, boat_mission


def _square(lat: float, lon: float, d: float, n: int = 4) -> tuple[tuple[float, float], ...]:
    import math

    return tuple(  # on the 1e-7 degree grid the vehicle stores
        (
            round(lat + d * math.sin(2 * math.pi * k / n), 7),
            round(lon + d * math.cos(2 * math.pi * k / n), 7),
        )
        for k in range(n)
    )


def _net(mission):
    lat, lon = mission.home_lat_deg, mission.home_lon_deg
    fence = Geofence(
        (
            FenceZone(True, _square(lat, lon, 0.05, 12)),
            FenceZone(False, _square(lat + 0.01, lon, 0.001)),
            FenceZone(False, center=(lat - 0.01, lon), radius_m=12.5),
        )
    )
    return fence, (RallyPoint(lat, lon, 0.0), RallyPoint(lat + 0.002, lon + 0.002, 7.9))


def test_a_plan_file_s_fence_and_rally_go_up_with_the_mission_verified_even_when_lossy(
    tmp_path, capsys
):
    mission = boat_mission()
    fence, rally = _net(mission)
    path = tmp_path / "survey.plan"
    path.write_text(mission_file_text(mission, ".plan", fence, rally))
    with MockAutopilot("boat", faults=Faults.lossy(0.15), timing=FAST_MOCK, seed=3) as mock:
        rc = cli_link.main(
            ["upload", str(path), "--connection", mock.udp_connection, *FAST_CLI, "-q"]
        )
        stored_fence, stored_rally = mock.fence(), mock.rally()
        out = capsys.readouterr()
        assert rc == 0, out.err
        assert "uploaded the fence from survey.plan: 17 items, verified" in out.out
        assert "uploaded the rally from survey.plan: 2 items, verified" in out.out
        assert fence_from_items(stored_fence) == fence  # lat/lon exact at 1e-7, counts, radius
        assert [p.z for p in stored_rally] == [0.0, 7.0]  # AP_Rally keeps whole metres
        assert all(it.frame == 0 for it in stored_fence)  # ArduPilot reads a fence back in GLOBAL
        down = tmp_path / "all.plan"
        rc = cli_link.main(
            [
                "download",
                "--type",
                "all",
                "--out",
                str(down),
                "--connection",
                mock.udp_connection,
                *FAST_CLI,
            ]
        )
        assert rc == 0
        from mission_planner.mission.files import read_plan_safety

        assert read_plan_safety(down)[0] == fence
        rc = cli_link.main(
            ["clear", "--type", "fence", "--connection", mock.udp_connection, *FAST_CLI]
        )
        assert rc == 0 and mock.fence() == () and len(mock.rally()) == 2 and len(mock.mission()) > 1
        rc = cli_link.main(
            ["clear", "--type", "all", "--connection", mock.udp_connection, *FAST_CLI]
        )
        assert rc == 0 and mock.rally() == () and len(mock.mission()) == 1


def test_no_fence_and_no_rally_leave_the_vehicle_s_as_they_are(tmp_path, capsys):
    mission = boat_mission()
    path = tmp_path / "survey.plan"
    path.write_text(mission_file_text(mission, ".plan", *_net(mission)))
    with MockAutopilot("boat", timing=FAST_MOCK) as mock:
        args = ["upload", str(path), "--connection", mock.udp_connection, *FAST_CLI, "-q"]
        assert cli_link.main([*args, "--no-fence", "--no-rally"]) == 0
        assert mock.fence() == () and mock.rally() == ()


def _round_home(vertices: int) -> Geofence:
    """One inclusion polygon of ``vertices`` round the test mission's home."""
    mission = boat_mission()
    return Geofence(
        (FenceZone(True, _square(mission.home_lat_deg, mission.home_lon_deg, 0.01, vertices)),)
    )


def test_a_fence_over_the_vehicle_s_storage_is_refused_and_the_old_one_kept():
    small = _round_home(4)
    # 84 items pass the count check (672 / 8) but 84 vertices need 679 of the 672 bytes
    big = _round_home(84)
    huge = _round_home(85)
    with (
        MockAutopilot("boat", timing=FAST_MOCK) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload_items(small.mission_items(), 1).verified
        with pytest.raises(VehicleRejected, match="Fence exceeds storage size"):
            client.upload_items(big.mission_items(), 1)
        with pytest.raises(
            VehicleRejected, match=r"Only 84 items.*BRD_SD_FENCE 1.*--fence-points 84"
        ):
            client.upload_items(huge.mission_items(), 1)
        assert fence_from_items(client.download_items(1)) == small


def test_the_microsd_file_named_holds_the_fence_s_bytes_and_count():
    from mission_planner.link.pymavlink_backend import sd_fence_kb_for

    assert sd_fence_kb_for(_round_home(127).mission_items()) == 1  # 1023 bytes
    assert sd_fence_kb_for(_round_home(128).mission_items()) == 2  # 1031 bytes


def test_a_vehicle_with_a_microsd_fence_file_stores_a_larger_fence():
    """BRD_SD_FENCE = 1 (read at boot): 1 KB of fence storage, 128 items; 85 vertices fit."""
    huge = _round_home(85)
    over = _round_home(128)  # 1031 of 1024 bytes
    with (
        MockAutopilot("boat", timing=FAST_MOCK, params={"BRD_SD_FENCE": 1}) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload_items(huge.mission_items(), 1).verified
        with pytest.raises(VehicleRejected, match="Fence exceeds storage size"):
            client.upload_items(over.mission_items(), 1)
        assert fence_from_items(client.download_items(1)) == huge


def test_brd_sd_fence_set_after_boot_takes_effect_only_at_the_next_boot():
    """AC_PolyFence_loader::init attaches the microSD file once, at boot."""
    huge = _round_home(85)
    with (
        MockAutopilot("boat", timing=FAST_MOCK) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.set_param("BRD_SD_FENCE", 1) == 1
        with pytest.raises(VehicleRejected, match=r"Only 84 items"):
            client.upload_items(huge.mission_items(), 1)
