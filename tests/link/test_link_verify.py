"""Read-back comparison: what ArduPilot rounds or drops is tolerated, anything else is a failure.

The expectations are written out by hand from ArduPilot's documented storage (not computed with
the module under test): Plane keeps a waypoint's param2/param3 as whole metres up to 255, Rover
keeps only param1 (whole seconds), lat/lon come back on the 1e-7 degree grid, INT frames as
their non-INT numbers, altitude truncated to centimetres.
"""

from __future__ import annotations

from dataclasses import replace

from mission_planner.link import VehicleInfo, compare_items
from mission_planner.mission import MavCmd, MavFrame, MissionItem, home_item

PLANE = VehicleInfo(1, 1, 1, 3)
ROVER = VehicleInfo(1, 1, 11, 3)
PX4_PLANE = VehicleInfo(1, 1, 1, 12)


def _wp(seq=1, **kw):
    base = MissionItem(
        seq, MavFrame.GLOBAL_RELATIVE_ALT, MavCmd.NAV_WAYPOINT, x=45.1234567, y=10.7654321, z=100.0
    )
    return replace(base, **kw)


def _cmp(planned, got, vehicle):
    return compare_items([home_item(45, 10), planned], [home_item(0, 0), got], vehicle)


def test_home_is_never_compared():
    assert _cmp(_wp(), _wp(), PLANE).equal  # homes (45,10) vs (0,0) differ: ignored


def test_plane_waypoint_radii_are_whole_metres_up_to_255():
    planned = _wp(param2=7.6, param3=300.0)
    ok = _cmp(planned, _wp(param2=7.0, param3=255.0), PLANE)
    assert ok.equal and any("rounded" in n for n in ok.notes)
    bad = _cmp(planned, _wp(param2=8.0, param3=255.0), PLANE)
    assert not bad.equal and "param2" in bad.differences[0]
    assert _cmp(_wp(param1=5.0), _wp(param1=0.0), PLANE).equal  # Plane drops the hold time


def test_rover_drops_waypoint_param2_and_param3_and_keeps_whole_seconds():
    planned = _wp(param1=3.7, param2=2.0, param3=1.0)
    ok = _cmp(planned, _wp(param1=3.0), ROVER)
    assert ok.equal and any("not stored" in n for n in ok.notes)
    assert not _cmp(planned, _wp(param1=4.0), ROVER).equal
    # A vehicle that echoes them back changed nothing, so nothing is said to be tolerated.
    echoed = _cmp(planned, _wp(param1=3.0, param2=2.0, param3=1.0), ROVER)
    assert echoed.equal and not any("not stored" in n for n in echoed.notes)


def test_coordinates_within_1e7_degree_and_altitude_within_a_centimetre():
    assert _cmp(_wp(), _wp(x=45.1234568), ROVER).equal
    assert not _cmp(_wp(), _wp(x=45.1234570), ROVER).equal
    assert _cmp(_wp(z=12.34), _wp(z=12.33), ROVER).equal  # float32 * 100, truncated
    assert not _cmp(_wp(z=12.34), _wp(z=12.2), ROVER).equal


def test_int_frames_come_back_as_non_int_numbers():
    planned = _wp(frame=MavFrame.GLOBAL_RELATIVE_ALT_INT)
    assert _cmp(planned, _wp(frame=MavFrame.GLOBAL_RELATIVE_ALT), ROVER).equal
    assert not _cmp(planned, _wp(frame=MavFrame.GLOBAL), ROVER).equal  # relative vs absolute


def test_non_location_commands_lose_x_y_and_frame_on_ardupilot():
    speed = MissionItem(
        1, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1, param2=2.5, param3=-1
    )
    back = replace(speed, frame=MavFrame.GLOBAL)
    assert _cmp(speed, back, ROVER).equal
    assert not _cmp(speed, replace(back, param2=2.0), ROVER).equal


def test_land_param4_comes_back_as_a_direction():
    land = MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT, MavCmd.NAV_LAND, x=45.0, y=10.0)
    assert _cmp(land, replace(land, param4=1.0), PLANE).equal
    assert not _cmp(land, replace(land, param4=-1.0), PLANE).equal


def test_counts_and_commands_must_match():
    r = compare_items([home_item(45, 10), _wp()], [home_item(45, 10)], ROVER)
    assert not r.equal and "holds 1 items, 2 were planned" in r.differences[0]
    other = replace(_wp(), command=MavCmd.NAV_LOITER_UNLIM)
    assert "command 16 planned" in _cmp(_wp(), other, ROVER).differences[0]


def test_other_firmware_is_compared_strictly():
    planned = _wp(param2=7.6)
    assert not _cmp(planned, _wp(param2=7.0), PX4_PLANE).equal
    assert _cmp(planned, _wp(param2=7.6), PX4_PLANE).equal
