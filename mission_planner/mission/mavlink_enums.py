"""The few MAVLink enum values the mission stage writes, named, so no module here needs pymavlink.

Values are those of the MAVLink ``common``/``ardupilotmega`` definitions. pymavlink itself is
imported only by ``link/pymavlink_backend.py``; these integers are the shared vocabulary.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    "GLOBAL_FRAMES",
    "INT_FRAME_OF",
    "LOCATION_COMMANDS",
    "NON_INT_FRAME_OF",
    "MavAutopilot",
    "MavCmd",
    "MavFrame",
    "MavMissionResult",
    "MavMissionType",
    "MavType",
    "decode_xy",
    "encode_xy",
    "mission_result_name",
]


class MavCmd(IntEnum):
    """MAV_CMD values used in survey missions (and a few a mission file may carry)."""

    NAV_WAYPOINT = 16
    NAV_LOITER_UNLIM = 17
    NAV_LOITER_TURNS = 18
    NAV_LOITER_TIME = 19
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    NAV_CONTINUE_AND_CHANGE_ALT = 30
    NAV_LOITER_TO_ALT = 31
    NAV_SPLINE_WAYPOINT = 82
    CONDITION_DELAY = 112
    CONDITION_DISTANCE = 114
    CONDITION_YAW = 115
    DO_JUMP = 177
    DO_CHANGE_SPEED = 178
    DO_SET_HOME = 179
    DO_SET_RELAY = 181
    DO_SET_SERVO = 183
    DO_LAND_START = 189
    DO_SET_ROI = 201
    DO_SET_CAM_TRIGG_DIST = 206
    JUMP_TAG = 600
    NAV_FENCE_RETURN_POINT = 5000
    NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
    NAV_FENCE_CIRCLE_INCLUSION = 5003
    NAV_FENCE_CIRCLE_EXCLUSION = 5004
    NAV_RALLY_POINT = 5100


class MavFrame(IntEnum):
    """MAV_FRAME values for mission items."""

    GLOBAL = 0
    LOCAL_NED = 1
    MISSION = 2
    GLOBAL_RELATIVE_ALT = 3
    GLOBAL_INT = 5
    GLOBAL_RELATIVE_ALT_INT = 6
    GLOBAL_TERRAIN_ALT = 10
    GLOBAL_TERRAIN_ALT_INT = 11


class ArduMode(IntEnum):
    """ArduRover and ArduPlane custom mode numbers shared by both (``Mode::Number``)."""

    AUTO = 10
    INITIALISING = 16


class MavType(IntEnum):
    """MAV_TYPE values of the vehicles we plan for (and the ones we recognise on a link)."""

    GENERIC = 0
    FIXED_WING = 1
    QUADROTOR = 2
    GCS = 6
    GROUND_ROVER = 10
    SURFACE_BOAT = 11


class MavAutopilot(IntEnum):
    """MAV_AUTOPILOT values: who wrote the firmware."""

    GENERIC = 0
    ARDUPILOTMEGA = 3
    INVALID = 8
    PX4 = 12


class MavMissionType(IntEnum):
    """MAV_MISSION_TYPE: which list the mission protocol carries (ALL only to clear)."""

    MISSION = 0
    FENCE = 1
    RALLY = 2
    ALL = 255

    @property
    def label(self) -> str:
        """How an operator reads it: "mission", "fence", "rally points", "all"."""
        return {1: "fence", 2: "rally points"}.get(int(self), self.name.lower())


class MavMissionResult(IntEnum):
    """MAV_MISSION_RESULT: the ``type`` field of MISSION_ACK."""

    MAV_MISSION_ACCEPTED = 0
    MAV_MISSION_ERROR = 1
    MAV_MISSION_UNSUPPORTED_FRAME = 2
    MAV_MISSION_UNSUPPORTED = 3
    MAV_MISSION_NO_SPACE = 4
    MAV_MISSION_INVALID = 5
    MAV_MISSION_INVALID_PARAM1 = 6
    MAV_MISSION_INVALID_PARAM2 = 7
    MAV_MISSION_INVALID_PARAM3 = 8
    MAV_MISSION_INVALID_PARAM4 = 9
    MAV_MISSION_INVALID_PARAM5_X = 10
    MAV_MISSION_INVALID_PARAM6_Y = 11
    MAV_MISSION_INVALID_PARAM7 = 12
    MAV_MISSION_INVALID_SEQUENCE = 13
    MAV_MISSION_DENIED = 14
    MAV_MISSION_OPERATION_CANCELLED = 15


def mission_result_name(value: int) -> str:
    """Enum name of a MISSION_ACK result, or ``MAV_MISSION_RESULT(<n>)`` for unknown values."""
    try:
        return MavMissionResult(value).name
    except ValueError:
        return f"MAV_MISSION_RESULT({value})"


# Frames whose x/y are latitude/longitude (scaled by 1e7 in MISSION_ITEM_INT).
GLOBAL_FRAMES = frozenset(
    {
        MavFrame.GLOBAL,
        MavFrame.GLOBAL_RELATIVE_ALT,
        MavFrame.GLOBAL_INT,
        MavFrame.GLOBAL_RELATIVE_ALT_INT,
        MavFrame.GLOBAL_TERRAIN_ALT,
        MavFrame.GLOBAL_TERRAIN_ALT_INT,
    }
)
INT_FRAME_OF = {
    MavFrame.GLOBAL: MavFrame.GLOBAL_INT,
    MavFrame.GLOBAL_RELATIVE_ALT: MavFrame.GLOBAL_RELATIVE_ALT_INT,
    MavFrame.GLOBAL_TERRAIN_ALT: MavFrame.GLOBAL_TERRAIN_ALT_INT,
}
NON_INT_FRAME_OF = {v: k for k, v in INT_FRAME_OF.items()}

# Commands whose x, y, z ArduPilot keeps as a location (AP_Mission::stored_in_location).
LOCATION_COMMANDS = frozenset(
    {
        MavCmd.NAV_WAYPOINT,
        MavCmd.NAV_LOITER_UNLIM,
        MavCmd.NAV_LOITER_TURNS,
        MavCmd.NAV_LOITER_TIME,
        MavCmd.NAV_LAND,
        MavCmd.NAV_TAKEOFF,
        MavCmd.NAV_CONTINUE_AND_CHANGE_ALT,
        MavCmd.NAV_LOITER_TO_ALT,
        MavCmd.NAV_SPLINE_WAYPOINT,
        MavCmd.DO_SET_HOME,
        MavCmd.DO_LAND_START,
        MavCmd.DO_SET_ROI,
    }
)


def encode_xy(frame: int, x: float, y: float) -> tuple[int, int]:
    """x/y of a MissionItem as MISSION_ITEM_INT integers: degrees * 1e7 in global frames.

    Local frames are metres * 1e4 (MAVLink spec); MAV_FRAME_MISSION and the rest go as-is.
    """
    if frame in GLOBAL_FRAMES:
        return round(x * 1e7), round(y * 1e7)
    if frame == MavFrame.LOCAL_NED:
        return round(x * 1e4), round(y * 1e4)
    return round(x), round(y)


def decode_xy(frame: int, xi: int, yi: int) -> tuple[float, float]:
    """Inverse of :func:`encode_xy`: MISSION_ITEM_INT integers back to degrees (or metres)."""
    if frame in GLOBAL_FRAMES:
        return xi / 1e7, yi / 1e7
    if frame == MavFrame.LOCAL_NED:
        return xi / 1e4, yi / 1e4
    return float(xi), float(yi)
