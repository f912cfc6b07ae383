"""What real ArduPilot SITL stored from our missions (../shared/sitl_records): the verifier
accepts exactly that, and the mock autopilot stores exactly that."""

from __future__ import annotations

import dataclasses
import math

import pytest

from mission_planner.link import VehicleInfo, compare_items, connect
from mission_planner.mission import MavAutopilot, MavCmd, MavType, Mission, read_mission
from mission_planner.sim.mock_autopilot import MockAutopilot
from tests.conftest import sitl_record
from tests.link.link_support import FAST_GCS, FAST_MOCK

# (uploaded, downloaded, vehicle): the read-backs real ArduRover and ArduPlane gave.
RECORDS = [
    ("rover_pond_readback/uploaded.waypoints", "rover_pond_readback/downloaded.waypoints", "boat"),
    ("rover_sortie_readback/uploaded.waypoints", "rover_sortie_readback/downloaded.plan", "boat"),
    ("plane_sortie_flight/uploaded.plan", "plane_sortie_flight/downloaded.plan", "plane"),
]
_MAV_TYPE = {"boat": MavType.SURFACE_BOAT, "plane": MavType.FIXED_WING}
_ONE_METRE_DEG = 1.0 / 111_195.0


def _load(uploaded: str, downloaded: str) -> tuple[Mission, Mission]:
    return read_mission(sitl_record(uploaded)), read_mission(sitl_record(downloaded))


def _ardupilot(vehicle: str) -> VehicleInfo:
    return VehicleInfo(1, 1, _MAV_TYPE[vehicle], MavAutopilot.ARDUPILOTMEGA)


def _replace(items: tuple, seq: int, **changes: float) -> tuple:
    out = list(items)
    out[seq] = dataclasses.replace(out[seq], **changes)
    return tuple(out)


@pytest.mark.parametrize(("uploaded", "downloaded", "vehicle"), RECORDS)
def test_the_verifier_accepts_the_real_read_back_and_nothing_moved_or_changed(
    uploaded, downloaded, vehicle
):
    sent, stored = _load(uploaded, downloaded)
    info = _ardupilot(vehicle)
    assert compare_items(sent.items, stored.items, info).equal
    waypoint = next(it.seq for it in stored.items[2:] if it.command == MavCmd.NAV_WAYPOINT)
    moved = _replace(stored.items, waypoint, x=stored.items[waypoint].x + _ONE_METRE_DEG)
    found = compare_items(sent.items, moved, info)
    assert not found.equal and f"item {waypoint}: latitude" in found.differences[0]
    speed = next(it.seq for it in stored.items if it.command == MavCmd.DO_CHANGE_SPEED)
    changed = _replace(stored.items, speed, command=int(MavCmd.DO_SET_CAM_TRIGG_DIST))
    found = compare_items(sent.items, changed, info)
    assert not found.equal and f"item {speed}: command" in found.differences[0]


@pytest.mark.parametrize(("uploaded", "downloaded", "vehicle"), RECORDS)
def test_the_mock_stores_what_ardupilot_stored(uploaded, downloaded, vehicle):
    sent, stored = _load(uploaded, downloaded)
    mock_vehicle = dataclasses.replace(sent, vehicle=vehicle)  # .waypoints do not say
    with (
        MockAutopilot(vehicle, timing=FAST_MOCK) as mock,
        connect(mock.udp_connection, timing=FAST_GCS) as client,
    ):
        client.upload(mock_vehicle, timeout_s=120)
        got = client.download(timeout_s=120)
    assert len(got.items) == len(stored.items)
    for mine, real in zip(got.items[1:], stored.items[1:], strict=True):  # home is the vehicle's
        where = f"item {real.seq}"
        assert (mine.command, mine.frame) == (real.command, real.frame), where
        for k, (a, b) in enumerate(zip(mine.params, real.params, strict=True), start=1):
            assert a == b or (math.isnan(a) and math.isnan(b)), f"{where} param{k}: {a} vs {b}"
        assert (mine.x, mine.y) == pytest.approx((real.x, real.y), abs=1e-9), where
        assert mine.z == pytest.approx(real.z, abs=0.01), where
