"""The flying mock over real loopback sockets: upload, arm, AUTO, fly, record, report."""

from __future__ import annotations

import socket
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission_planner.errors import LinkError
from mission_planner.flown import flown_report, mission_geometry
from mission_planner.flown.fly import FlightTiming, fly
from mission_planner.geo import load_area
from mission_planner.link import connect
from mission_planner.mission import MavCmd
from mission_planner.sim.mock_autopilot import FlightSim, MockAutopilot
from mission_planner.sim.vehicle import SimParams, simulate
from tests.sim.sim_support import (
    FAST_GCS,
    FAST_MOCK,
    SAMPLE,
    lawnmower_mission,
    rectangle_lake,
    sample_boat_mission,
)


def _home(mission):
    return (mission.home_lat_deg, mission.home_lon_deg, 0.0)


def test_the_sample_lake_boat_mission_is_flown_over_mavlink_and_covers_what_was_planned():
    mission = sample_boat_mission()
    area = load_area(SAMPLE)
    params = SimParams.for_vehicle("boat", turn_radius_m=25.0)
    flight = FlightSim(params=params, speedup=20000, position_hz=1.0)
    with (
        MockAutopilot("boat", home=_home(mission), timing=FAST_MOCK, flight=flight) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload(mission).ok
        log = fly(client, mission, time_limit_s=50_000, position_hz=1.0)
    assert log.completed and log.end_reason == "mission complete"  # ended on its own
    assert log.reached[-1] == len(mission.items) - 1  # MISSION_ITEM_REACHED of the RTL
    assert len(log) > 1000
    geometry = mission_geometry(mission, area.from_lonlat_xy)
    report = flown_report(
        geometry, log.track(area.from_lonlat_xy), area.polygon, 60.0, vehicle="boat"
    )
    assert report.planned_coverage > 0.99
    assert report.achieved_coverage >= 0.98 * report.planned_coverage
    # The planner's boat turns still swing over the shore at pass ends (boat safety is its own
    # issue): the flown track leaves the water no more than the mission's own legs do.
    assert report.outside_water_m <= 1.1 * report.planned_outside_water_m + 20.0
    # Over MAVLink or straight from the simulator: the same flight, the same figures.
    direct = simulate(mission, params, area.from_lonlat_xy)
    same = flown_report(geometry, direct.track, area.polygon, 60.0, vehicle="boat")
    assert abs(same.achieved_coverage - report.achieved_coverage) < 0.002


def test_a_boat_on_tcp_stays_in_the_water_and_a_plane_lands_and_disarms(tmp_path):
    lake = load_area(rectangle_lake(tmp_path / "lake.geojson"))
    boat = lawnmower_mission()
    flight = FlightSim(speedup=2000, position_hz=2.0)
    with (
        MockAutopilot("boat", home=_home(boat), timing=FAST_MOCK, flight=flight) as mock,
        connect(mock.tcp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload(boat).ok
        log = fly(client, boat, time_limit_s=5000, position_hz=2.0)
    assert log.completed
    report = flown_report(
        mission_geometry(boat, lake.from_lonlat_xy),
        log.track(lake.from_lonlat_xy),
        lake.polygon,
        16.0,
        vehicle="boat",
    )
    assert report.min_shore_distance_m > 0 and report.outside_water_m == 0.0
    assert report.achieved_coverage >= 0.98 * report.planned_coverage

    plane = lawnmower_mission("plane", turn_radius_m=8.0, speed_m_s=12.0)
    params = SimParams.for_vehicle("plane", turn_radius_m=8.0)
    flight = FlightSim(params=params, speedup=2000, position_hz=4.0)
    with (
        MockAutopilot(
            "plane",
            home=_home(plane),
            timing=FAST_MOCK,
            flight=flight,
            params={"RTL_AUTOLAND": 2},  # DO_LAND_START needs it, or ArduPlane never arms
        ) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload(plane).ok
        log = fly(client, plane, time_limit_s=5000, position_hz=4.0)
    assert log.completed
    assert "Auto disarmed" in log.statustexts
    assert log.alt_m.max() > 99.0 and log.alt_m[-1] < 1.0
    assert plane.items[-1].command == MavCmd.NAV_LAND


class _RawGcs:
    """A bare MAVLink 2 GCS on UDP, to check the mock's answers without our client's logic."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.settimeout(0.05)
        self.addr = ("127.0.0.1", port)
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.parser = mavlink2.MAVLink(None)

    def command(self, cmd: int, *params: float) -> None:
        p = [*params, *[0.0] * (7 - len(params))]
        msg = mavlink2.MAVLink_command_long_message(1, 1, cmd, 0, *p)
        self.sock.sendto(msg.pack(self.mav), self.addr)

    def collect(self, seconds: float) -> list:
        out, end = [], time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                data = self.sock.recv(65535)
            except TimeoutError:
                continue
            out += self.parser.parse_buffer(data) or []
        return out


def _acks(msgs):
    return [(m.command, m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]


def test_the_mock_answers_arm_mode_and_mission_start_as_ardupilot_does():
    flight = FlightSim(speedup=1.0)
    with MockAutopilot("boat", udp_port=0, tcp_port=None, timing=FAST_MOCK, flight=flight) as mock:
        gcs = _RawGcs(mock.udp_port)
        gcs.command(mavlink2.MAV_CMD_MISSION_START)  # nothing uploaded yet
        gcs.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        gcs.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 10)
        gcs.command(mavlink2.MAV_CMD_DO_SET_MODE, 1, 99)
        gcs.command(mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL, 33, 100_000)
        gcs.command(mavlink2.MAV_CMD_DO_REPOSITION)
        msgs = gcs.collect(0.6)
        gcs.sock.close()
    assert _acks(msgs) == [
        (mavlink2.MAV_CMD_MISSION_START, mavlink2.MAV_RESULT_FAILED),
        (mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, mavlink2.MAV_RESULT_ACCEPTED),
        (mavlink2.MAV_CMD_DO_SET_MODE, mavlink2.MAV_RESULT_ACCEPTED),
        (mavlink2.MAV_CMD_DO_SET_MODE, mavlink2.MAV_RESULT_FAILED),
        (mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL, mavlink2.MAV_RESULT_ACCEPTED),
        (mavlink2.MAV_CMD_DO_REPOSITION, mavlink2.MAV_RESULT_UNSUPPORTED),
    ]
    beats = [m for m in msgs if m.get_type() == "HEARTBEAT"]
    assert beats[-1].base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
    assert beats[-1].custom_mode == 10
    positions = [m for m in msgs if m.get_type() == "GLOBAL_POSITION_INT"]
    assert positions and positions[-1].lat == round(45.0 * 1e7)  # parked at home


def test_a_mock_without_a_flight_stays_silent_to_commands_as_before():
    with MockAutopilot("boat", udp_port=0, tcp_port=None, timing=FAST_MOCK) as mock:
        gcs = _RawGcs(mock.udp_port)
        gcs.command(mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        msgs = gcs.collect(0.3)
        gcs.sock.close()
    assert not _acks(msgs)
    kinds = {m.get_type() for m in msgs}
    assert "GLOBAL_POSITION_INT" not in kinds and "HEARTBEAT" in kinds
    beats = [m for m in msgs if m.get_type() == "HEARTBEAT"]
    assert beats[-1].custom_mode == 0 and beats[-1].system_status == mavlink2.MAV_STATE_STANDBY


def test_a_plane_with_do_land_start_does_not_arm_on_stock_rtl_autoland_and_says_why():
    plane = lawnmower_mission("plane", turn_radius_m=8.0, speed_m_s=12.0)
    flight = FlightSim(params=SimParams.for_vehicle("plane", turn_radius_m=8.0), speedup=2000)
    with (
        MockAutopilot("plane", home=_home(plane), timing=FAST_MOCK, flight=flight) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        assert client.upload(plane).ok
        assert client.read_param("RTL_AUTOLAND") == 0.0  # ArduPlane's default
        with pytest.raises(LinkError, match="RTL_AUTOLAND"):
            fly(client, plane, time_limit_s=5000, position_hz=4.0, timing=FlightTiming(1.0, 0.2))
        assert client.set_param("RTL_AUTOLAND", 2.0) == 2.0
        log = fly(client, plane, time_limit_s=5000, position_hz=4.0)
    assert log.completed
