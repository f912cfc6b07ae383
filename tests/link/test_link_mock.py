"""The mock autopilot itself, spoken to with raw pymavlink: ArduPilot's vehicle-side rules."""

from __future__ import annotations

import socket
import time

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission_planner.sim.mock_autopilot import MockAutopilot, MockTiming


class _RawGcs:
    """A bare MAVLink 2 GCS on a UDP socket, to poke the mock without our client's logic."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.settimeout(0.05)
        self.addr = ("127.0.0.1", port)
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)

    def send(self, msg) -> None:
        self.sock.sendto(msg.pack(self.mav), self.addr)

    def collect(self, seconds: float) -> list:
        out, end = [], time.monotonic() + seconds
        parser = mavlink2.MAVLink(None)
        while time.monotonic() < end:
            try:
                data = self.sock.recv(65535)
            except TimeoutError:
                continue
            out += parser.parse_buffer(data) or []
        return out


def test_mock_rerequests_then_gives_up_like_ardupilot():
    timing = MockTiming(rerequest_s=0.1, upload_timeout_s=0.5, heartbeat_s=0.2)
    with MockAutopilot("boat", udp_port=0, tcp_port=None, timing=timing) as mock:
        gcs = _RawGcs(mock.udp_port)
        gcs.send(mavlink2.MAVLink_mission_count_message(1, 1, 3, 0))
        msgs = gcs.collect(1.0)
        gcs.sock.close()
    kinds = [m.get_type() for m in msgs]
    requests = [m for m in msgs if m.get_type() == "MISSION_REQUEST"]  # legacy, as ArduPilot
    assert len(requests) >= 3 and all(m.seq == 0 for m in requests)
    assert "MISSION_REQUEST_INT" not in kinds
    texts = [m.text for m in msgs if m.get_type() == "STATUSTEXT"]
    assert "Mission upload timeout" in texts
    acks = [m.type for m in msgs if m.get_type() == "MISSION_ACK"]
    assert acks == [mavlink2.MAV_MISSION_OPERATION_CANCELLED]


def test_mock_answers_out_of_order_and_unasked_items_as_ardupilot_does():
    with MockAutopilot("plane", udp_port=0, tcp_port=None) as mock:
        gcs = _RawGcs(mock.udp_port)
        item = mavlink2.MAVLink_mission_item_int_message(
            1, 1, 1, 6, 16, 0, 1, 0.0, 7.9, 300.0, 0.0, 451234567, 107654321, 50.0, 0
        )
        gcs.send(item)  # no upload running
        acks = [m.type for m in gcs.collect(0.3) if m.get_type() == "MISSION_ACK"]
        assert acks == [mavlink2.MAV_MISSION_ERROR]
        gcs.send(mavlink2.MAVLink_mission_count_message(1, 1, 2, 0))
        gcs.collect(0.1)
        gcs.send(item)  # seq 1 while it asks for 0
        acks = [m.type for m in gcs.collect(0.3) if m.get_type() == "MISSION_ACK"]
        assert acks == [mavlink2.MAV_MISSION_INVALID_SEQUENCE]
        home = mavlink2.MAVLink_mission_item_int_message(
            1, 1, 0, 0, 16, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0
        )
        gcs.send(home)
        gcs.collect(0.1)
        gcs.send(item)
        acks = [m.type for m in gcs.collect(0.3) if m.get_type() == "MISSION_ACK"]
        assert acks == [mavlink2.MAV_MISSION_ACCEPTED]
        stored = mock.mission()[1]
        gcs.sock.close()
    # ArduPlane packs acceptance (7.9 -> 7) and pass-by (300 -> 255) into one byte each.
    assert (stored.param2, stored.param3) == (7.0, 255.0)
    assert (stored.x, stored.y, stored.z, stored.frame) == (45.1234567, 10.7654321, 50.0, 3)
