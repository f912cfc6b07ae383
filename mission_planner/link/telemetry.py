"""Telemetry a flying vehicle sends, as plain values (no MAVLink library types leak out).

A backend turns GLOBAL_POSITION_INT, MISSION_CURRENT, MISSION_ITEM_REACHED, HEARTBEAT and
STATUSTEXT into these; ``link.fly`` records a flight from them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "ItemReached",
    "MissionCurrent",
    "Position",
    "StatusText",
    "Telemetry",
    "VehicleState",
]


@dataclass(frozen=True)
class Position:
    """GLOBAL_POSITION_INT: vehicle time, degrees, metres above home, compass heading, m/s."""

    time_s: float
    lat_deg: float
    lon_deg: float
    alt_rel_m: float
    heading_deg: float | None
    north_m_s: float
    east_m_s: float


@dataclass(frozen=True)
class MissionCurrent:
    """MISSION_CURRENT: the NAV item being flown to; ``state`` MISSION_STATE (None: unsent)."""

    seq: int
    state: int | None = None


@dataclass(frozen=True)
class ItemReached:
    """MISSION_ITEM_REACHED: a mission item completed."""

    seq: int


@dataclass(frozen=True)
class VehicleState:
    """From HEARTBEAT: armed or not, the custom (flight) mode and MAV_STATE."""

    armed: bool
    custom_mode: int
    system_status: int


@dataclass(frozen=True)
class StatusText:
    """STATUSTEXT: a message for the operator (severity as MAV_SEVERITY)."""

    severity: int
    text: str


Telemetry = Position | MissionCurrent | ItemReached | VehicleState | StatusText
