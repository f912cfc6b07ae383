"""Value types of the mission stage: one MAVLink mission item and a whole mission (degrees, metres).

These sit at the MAVLink boundary, so positions are latitude/longitude in degrees and altitudes
in metres, as MAVLink and the mission files carry them. This module imports no algorithm module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from mission_planner.mission.mavlink_enums import GLOBAL_FRAMES, MavCmd, MavFrame

__all__ = ["Mission", "MissionItem", "home_item"]


@dataclass(frozen=True)
class MissionItem:
    """One mission item as MAVLink's MISSION_ITEM carries it.

    ``x``/``y`` are latitude/longitude in degrees when ``frame`` is a global frame (they become
    degrees * 1e7 integers only on the wire), otherwise the command's own param5/param6.
    ``z`` is the altitude in metres (relative to home in ``GLOBAL_RELATIVE_ALT``) or param7.
    ``frame`` is normally the non-INT global frame (0, 3, 10) as files and ArduPilot use; the
    link layer sends the ``_INT`` variant. ``param1``-``param4`` may be NaN where MAVLink allows
    "unset" (e.g. yaw); infinities are rejected.
    """

    seq: int
    frame: int
    command: int
    current: int = 0
    autocontinue: int = 1
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0

    def __post_init__(self) -> None:
        # Plain ints and floats only (no IntEnum or numpy scalars), so items compare, hash and
        # serialise the same whichever way they were made.
        for name in ("seq", "frame", "command", "current", "autocontinue"):
            object.__setattr__(self, name, int(getattr(self, name)))
        for name in ("param1", "param2", "param3", "param4", "x", "y", "z"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if not 0 <= self.seq <= 0xFFFF:
            raise ValueError(f"MissionItem.seq must be 0..65535, got {self.seq}")
        if not 0 <= self.command <= 0xFFFF:
            raise ValueError(f"MissionItem.command must be 0..65535, got {self.command}")
        if not 0 <= self.frame <= 0xFF:
            raise ValueError(f"MissionItem.frame must be 0..255, got {self.frame}")
        if self.current not in (0, 1) or self.autocontinue not in (0, 1):
            raise ValueError(
                f"MissionItem {self.seq}: current/autocontinue must be 0 or 1, "
                f"got {self.current}/{self.autocontinue}"
            )
        for name in ("param1", "param2", "param3", "param4"):
            if math.isinf(getattr(self, name)):
                raise ValueError(f"MissionItem {self.seq}: {name} must not be infinite")
        for name in ("x", "y", "z"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"MissionItem {self.seq}: {name} must be finite")
        if self.frame in GLOBAL_FRAMES and (abs(self.x) > 90.0 or abs(self.y) > 180.0):
            raise ValueError(
                f"MissionItem {self.seq}: latitude {self.x} / longitude {self.y} out of range"
            )

    @property
    def params(self) -> tuple[float, float, float, float]:
        """param1..param4 as a tuple."""
        return (self.param1, self.param2, self.param3, self.param4)

    @property
    def is_global(self) -> bool:
        """True when x/y are latitude/longitude."""
        return self.frame in GLOBAL_FRAMES

    def with_seq(self, seq: int) -> MissionItem:
        """A copy renumbered to ``seq`` (missions are renumbered when split or merged)."""
        return replace(self, seq=seq)


def home_item(lat_deg: float, lon_deg: float, alt_m: float = 0.0) -> MissionItem:
    """Item 0: the home placeholder ArduPilot overwrites with its own home on every read."""
    return MissionItem(
        seq=0,
        frame=MavFrame.GLOBAL,
        command=MavCmd.NAV_WAYPOINT,
        current=1,
        autocontinue=1,
        x=lat_deg,
        y=lon_deg,
        z=alt_m,
    )


@dataclass(frozen=True)
class Mission:
    """A whole mission for one vehicle: items numbered 0..n-1, item 0 the home placeholder.

    ``vehicle`` names the profile it was planned for (a ``PROFILES`` key, e.g. "boat"), or what a
    downloaded mission's vehicle reported. ``home_alt_m`` is AMSL (0 when unknown).
    ``speed_m_s`` is the planned cruise speed, written to QGC's ``cruiseSpeed``.
    """

    items: tuple[MissionItem, ...]
    vehicle: str
    home_lat_deg: float
    home_lon_deg: float
    home_alt_m: float = 0.0
    speed_m_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.items, tuple):
            object.__setattr__(self, "items", tuple(self.items))
        for i, item in enumerate(self.items):
            if item.seq != i:
                raise ValueError(f"Mission item at index {i} has seq {item.seq}; must be {i}")
        if not (abs(self.home_lat_deg) <= 90.0 and abs(self.home_lon_deg) <= 180.0):
            raise ValueError(
                f"Mission home {self.home_lat_deg}, {self.home_lon_deg} is not a lat/lon in degrees"
            )

    def __len__(self) -> int:
        return len(self.items)

    @property
    def nav_items(self) -> tuple[MissionItem, ...]:
        """Items after home that carry a position (the track the vehicle drives or flies)."""
        return tuple(it for it in self.items[1:] if it.is_global and (it.x != 0.0 or it.y != 0.0))
