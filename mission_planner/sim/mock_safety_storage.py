"""What ArduPilot stores of fence and rally items, as the mock autopilot keeps and reads them.

Fence (``MissionItemProtocol_Fence.cpp``, ``AC_PolyFence_loader.cpp``): frames GLOBAL,
RELATIVE_ALT or TERRAIN_ALT (and their _INT), else UNSUPPORTED_FRAME; lat/lon kept exactly as
1e-7 degree integers, z dropped; a vertex's param1 (its polygon's count) 0..255, a circle's
radius > 0 as a float; read back with frame 0 (GLOBAL). Nothing is written until the last item
has arrived: then the fence is validated (``validate_fence``: every polygon 3 or more vertices,
each carrying the same count) and must fit the storage (672 bytes on Rover and Plane with
16 KB, ``max_items`` = 84; with BRD_SD_FENCE, read at boot, the microSD file's), else the
upload ends with MAV_MISSION_ERROR.

Rally (``MissionItemProtocol_Rally.cpp``, ``AP_Rally``): command 5100 only; the altitude an
int16 of whole metres (truncated), out of its range INVALID_PARAM7; read back in
GLOBAL_RELATIVE_ALT (or GLOBAL when sent absolute); at most 50 points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mission_planner.mission.geofence import (
    FENCE_STORAGE_BYTES,
    MAX_POLYGON_VERTICES,
    RALLY_MAX_POINTS,
    fence_from_items,
)
from mission_planner.mission.mavlink_enums import (
    MavCmd,
    MavFrame,
    MavMissionResult,
    MavMissionType,
)
from mission_planner.mission.types import MissionItem

__all__ = [
    "FENCE_TYPE",
    "RALLY_TYPE",
    "capacity",
    "fence_refusal",
    "store_fence_item",
    "store_rally_item",
]

FENCE_TYPE = MavMissionType.FENCE
RALLY_TYPE = MavMissionType.RALLY
_R = MavMissionResult
_FENCE_COMMANDS = {
    MavCmd.NAV_FENCE_RETURN_POINT,
    MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    MavCmd.NAV_FENCE_CIRCLE_INCLUSION,
    MavCmd.NAV_FENCE_CIRCLE_EXCLUSION,
}
_CIRCLES = {MavCmd.NAV_FENCE_CIRCLE_INCLUSION, MavCmd.NAV_FENCE_CIRCLE_EXCLUSION}
_ABSOLUTE = {MavFrame.GLOBAL, MavFrame.GLOBAL_INT}
_RELATIVE = {MavFrame.GLOBAL_RELATIVE_ALT, MavFrame.GLOBAL_RELATIVE_ALT_INT}
_TERRAIN = {MavFrame.GLOBAL_TERRAIN_ALT, MavFrame.GLOBAL_TERRAIN_ALT_INT}


def capacity(mission_type: int, fence_bytes: int = FENCE_STORAGE_BYTES) -> int:
    """MissionItemProtocol's ``max_items()`` for a fence (storage / 8) or rally upload."""
    return fence_bytes // 8 if mission_type == FENCE_TYPE else RALLY_MAX_POINTS


def _lat_lon(msg: Any, is_int: bool) -> tuple[float, float]:
    if is_int:
        return int(msg.x) / 1e7, int(msg.y) / 1e7
    lat_e7 = int(np.float32(msg.x) * np.float32(1e7))
    lon_e7 = int(np.float32(msg.y) * np.float32(1e7))
    return lat_e7 / 1e7, lon_e7 / 1e7


def store_fence_item(msg: Any, is_int: bool, seq: int) -> tuple[int, MissionItem | None]:
    """A fence item as ArduPilot keeps it and sends it back, or the refusal."""
    cmd = int(msg.command)
    if cmd not in _FENCE_COMMANDS:
        return _R.MAV_MISSION_UNSUPPORTED, None
    if int(msg.frame) not in _ABSOLUTE | _RELATIVE | _TERRAIN:
        return _R.MAV_MISSION_UNSUPPORTED_FRAME, None
    p1 = float(np.float32(msg.param1))
    if not math.isfinite(p1):
        return _R.MAV_MISSION_INVALID_PARAM1, None
    if cmd in _CIRCLES:
        if p1 <= 0:
            return _R.MAV_MISSION_INVALID_PARAM1, None
    elif cmd != MavCmd.NAV_FENCE_RETURN_POINT:
        if not 0 <= p1 <= MAX_POLYGON_VERTICES:
            return _R.MAV_MISSION_INVALID_PARAM1, None
        p1 = float(int(p1))
    else:
        p1 = 0.0
    lat, lon = _lat_lon(msg, is_int)
    return _R.MAV_MISSION_ACCEPTED, MissionItem(seq, MavFrame.GLOBAL, cmd, param1=p1, x=lat, y=lon)


def store_rally_item(msg: Any, is_int: bool, seq: int) -> tuple[int, MissionItem | None]:
    """A rally point as AP_Rally keeps it and sends it back, or the refusal."""
    if int(msg.command) != MavCmd.NAV_RALLY_POINT:
        return _R.MAV_MISSION_UNSUPPORTED, None
    frame = int(msg.frame)
    if frame in _ABSOLUTE:
        back = MavFrame.GLOBAL
    elif frame in _RELATIVE:
        back = MavFrame.GLOBAL_RELATIVE_ALT
    else:
        return _R.MAV_MISSION_UNSUPPORTED_FRAME, None
    z = float(msg.z)
    if not (math.isfinite(z) and -32768 <= z <= 32767):
        return _R.MAV_MISSION_INVALID_PARAM7, None
    lat, lon = _lat_lon(msg, is_int)
    item = MissionItem(seq, back, MavCmd.NAV_RALLY_POINT, x=lat, y=lon, z=float(math.trunc(z)))
    return _R.MAV_MISSION_ACCEPTED, item


def fence_refusal(
    items: Sequence[MissionItem], fence_bytes: int = FENCE_STORAGE_BYTES
) -> str | None:
    """Why ArduPilot would refuse this whole fence once received (its STATUSTEXT), or None."""
    try:
        fence = fence_from_items(items)
    except ValueError:
        return "Fence validation failed"
    returns = sum(it.command == MavCmd.NAV_FENCE_RETURN_POINT for it in items)
    if returns > 1:
        return "Fence validation failed"
    if fence.storage_bytes + 9 * returns > fence_bytes:
        return "Fence exceeds storage size"
    return None
