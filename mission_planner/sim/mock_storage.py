"""What ArduPilot stores of a mission item, as the mock autopilot keeps and reads it back.

``store_item`` follows ``AP_Mission::mavlink_int_to_mission_cmd``: lat/lon as 1e-7 degree
integers, altitude as centimetres truncated, each command's params packed into AP_Mission's
small fields (Rover and Plane differently), an unstorable item refused with ArduPilot's
MAV_MISSION result. Checked item by item against real ArduRover and ArduPlane read-backs
(tests/link/test_sitl_records.py).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mission_planner.mission.mavlink_enums import (
    LOCATION_COMMANDS,
    MavCmd,
    MavFrame,
    MavMissionResult,
)
from mission_planner.mission.types import MissionItem

__all__ = ["STORED_GLOBAL_FRAMES", "e7", "legacy_xy", "store_item", "stored_alt_m"]

_R = MavMissionResult
_LOCATION_ALT_MAX_M = 83000.0

STORED_GLOBAL_FRAMES = {MavFrame.GLOBAL, MavFrame.GLOBAL_RELATIVE_ALT, MavFrame.GLOBAL_TERRAIN_ALT}
_ABSOLUTE_FRAMES = {MavFrame.MISSION, MavFrame.GLOBAL, MavFrame.GLOBAL_INT}
_RELATIVE_FRAMES = {MavFrame.GLOBAL_RELATIVE_ALT, MavFrame.GLOBAL_RELATIVE_ALT_INT}
_TERRAIN_FRAMES = {MavFrame.GLOBAL_TERRAIN_ALT, MavFrame.GLOBAL_TERRAIN_ALT_INT}
_NAN_PARAM4_OK = {MavCmd.NAV_WAYPOINT, MavCmd.NAV_LAND, MavCmd.NAV_TAKEOFF}
# Commands whose only stored param is param1 in 16 bits (cmd.p1 in AP_Mission).
_P1_U16_ONLY = {
    MavCmd.NAV_TAKEOFF,
    MavCmd.NAV_CONTINUE_AND_CHANGE_ALT,
    MavCmd.NAV_SPLINE_WAYPOINT,
    MavCmd.DO_SET_HOME,
    MavCmd.DO_SET_ROI,
}


def legacy_xy(item: MissionItem) -> tuple[float, float]:
    """x/y as ArduPilot puts them in a legacy MISSION_ITEM: int32 * 1e-7 in single precision."""
    if item.frame not in STORED_GLOBAL_FRAMES:
        return item.x, item.y
    scale = np.float32(1e-7)
    return float(np.float32(e7(item.x)) * scale), float(np.float32(e7(item.y)) * scale)


def e7(deg: float) -> int:
    return round(deg * 1e7)


def _f32(v: float) -> float:
    return float(np.float32(v))


def _c_uint(v: float, bits: int) -> int:
    """C's float -> unsigned conversion as ArduPilot relies on it (negative clamps to 0)."""
    if math.isnan(v) or v <= 0:
        return 0
    return min(int(v), (1 << bits) - 1)


def _c_int(v: float, bits: int) -> int:
    if math.isnan(v):
        return 0
    lim = 1 << (bits - 1)
    return max(-lim, min(int(v), lim - 1))


def _alt_cm(alt_m: float) -> int:
    """Location altitude: metres * 100 in single precision, truncated to whole centimetres."""
    return int(np.float32(alt_m) * np.float32(100.0))


def stored_alt_m(alt_m: float) -> float:
    """An altitude as ArduPilot keeps it in a Location (whole centimetres), back in metres."""
    return _cm_to_m(_alt_cm(alt_m))


def _cm_to_m(cm: int) -> float:
    return float(np.float32(cm) / np.float32(100.0))


def store_item(msg: Any, is_int: bool, vehicle: str) -> tuple[int, MissionItem | None]:
    """What ArduPilot stores for an incoming item, as it would send it back (or an error)."""
    cmd = int(msg.command)
    p = [_f32(msg.param1), _f32(msg.param2), _f32(msg.param3), _f32(msg.param4)]
    for k, v in enumerate(p):
        if math.isinf(v) or (math.isnan(v) and not (k == 3 and cmd in _NAN_PARAM4_OK)):
            return _R.MAV_MISSION_INVALID_PARAM1 + k, None
    if is_int:
        lat_e7, lon_e7 = int(msg.x), int(msg.y)
    else:
        # ArduPilot multiplies the float degrees by 1e7 in single precision.
        lat_e7 = int(np.float32(msg.x) * np.float32(1e7))
        lon_e7 = int(np.float32(msg.y) * np.float32(1e7))
    out = [0.0, 0.0, 0.0, 0.0]
    if cmd == MavCmd.NAV_WAYPOINT:
        if vehicle == "plane":
            acp = min(0xFF, _c_uint(p[1], 16))
            passby = min(0xFF, _c_uint(p[2], 16))
            p1 = ((passby << 8) | (acp & 0xFF)) & 0xFFFF
            out[1], out[2] = float(p1 & 0xFF), float(p1 >> 8)
        else:
            out[0] = float(_c_uint(p[0], 16))  # hold time, whole seconds
    elif cmd == MavCmd.NAV_LOITER_UNLIM:
        p1 = _c_uint(abs(p[2]), 16)
        out[2] = -float(p1) if p[2] < 0 else float(p1)
    elif cmd == MavCmd.NAV_LOITER_TURNS:
        turns = _c_uint(p[0], 16)
        radius = _c_uint(abs(p[2]), 16)
        p1 = ((radius << 8) | (turns & 0xFF)) & 0xFFFF
        out[0], out[2] = float(p1 & 0xFF), float(p1 >> 8)
        if p[2] < 0:
            out[2] = -out[2]
        out[3] = 1.0 if p[3] > 0 else 0.0
    elif cmd == MavCmd.NAV_LOITER_TIME:
        out[0] = float(_c_uint(p[0], 16))
        out[2] = -1.0 if p[2] < 0 else 1.0
        out[3] = 1.0 if p[3] > 0 else 0.0
    elif cmd == MavCmd.NAV_RETURN_TO_LAUNCH or cmd == MavCmd.DO_LAND_START:
        pass
    elif cmd == MavCmd.NAV_LAND:
        out[0] = float(_c_uint(p[0], 16))
        out[3] = -1.0 if p[3] < 0 else 1.0
    elif cmd in _P1_U16_ONLY:
        out[0] = float(_c_uint(p[0], 16))
    elif cmd == MavCmd.NAV_LOITER_TO_ALT:
        p1 = _c_uint(abs(p[1]), 16)
        out[1] = -float(p1) if p[1] < 0 else float(p1)
        out[3] = 1.0 if p[3] > 0 else 0.0
    elif cmd in (MavCmd.CONDITION_DELAY, MavCmd.CONDITION_DISTANCE, MavCmd.DO_SET_CAM_TRIGG_DIST):
        out[0] = p[0]
    elif cmd == MavCmd.CONDITION_YAW:
        out = [p[0], p[1], float(_c_int(p[2], 8)), float(_c_uint(p[3], 8))]
    elif cmd == MavCmd.DO_JUMP:
        out[0], out[1] = float(_c_uint(p[0], 16)), float(_c_int(p[1], 16))
    elif cmd == MavCmd.DO_CHANGE_SPEED:
        out[0], out[1], out[2] = float(_c_uint(p[0], 8)), p[1], p[2]
    elif cmd == MavCmd.DO_SET_RELAY:
        out[0], out[1] = float(_c_uint(p[0], 8)), float(_c_uint(p[1], 8))
    elif cmd == MavCmd.DO_SET_SERVO:
        out[0], out[1] = float(_c_uint(p[0], 8)), float(_c_uint(p[1], 16))
    elif cmd == MavCmd.JUMP_TAG:
        out[0] = float(_c_uint(p[0], 16))  # cmd.content.jump.target, ArduPilot 4.4+
    else:
        return _R.MAV_MISSION_UNSUPPORTED, None
    frame = MavFrame.GLOBAL  # ArduPilot leaves the frame of a non-location item at 0
    x = y = z = 0.0
    if cmd in LOCATION_COMMANDS:
        if abs(lat_e7) > 90 * 10**7:
            return _R.MAV_MISSION_INVALID_PARAM5_X, None
        if abs(lon_e7) > 180 * 10**7:
            return _R.MAV_MISSION_INVALID_PARAM6_Y, None
        if math.isnan(msg.z) or abs(msg.z) >= _LOCATION_ALT_MAX_M:
            return _R.MAV_MISSION_INVALID_PARAM7, None
        f = int(msg.frame)
        if f in _ABSOLUTE_FRAMES:
            frame = MavFrame.GLOBAL
        elif f in _RELATIVE_FRAMES:
            frame = MavFrame.GLOBAL_RELATIVE_ALT
        elif f in _TERRAIN_FRAMES:
            frame = MavFrame.GLOBAL_TERRAIN_ALT
        else:
            return _R.MAV_MISSION_UNSUPPORTED_FRAME, None
        x, y, z = lat_e7 / 1e7, lon_e7 / 1e7, _cm_to_m(_alt_cm(msg.z))
    item = MissionItem(int(msg.seq), frame, cmd, 0, 1, *out, x=x, y=y, z=z)
    return _R.MAV_MISSION_ACCEPTED, item
