"""The autopilot's own safety net at the MAVLink boundary: fence zones and rally points (degrees).

ArduPilot keeps the fence and the rally points apart from the mission, each uploaded with the
mission protocol under its own MISSION_TYPE (1 fence, 2 rally). A fence is polygons and circles,
each an inclusion (stay inside) or an exclusion (stay out). These value types carry what those
items carry, and turn into and back from the items; the geometry that makes them is in
:mod:`mission_planner.geofence`.

Storage is ArduPilot's (``libraries/AC_Fence/AC_PolyFence_loader.cpp``, ``write_fence`` and
``fence_storage_space_required``): a 4-byte header, 2 bytes per polygon (type, a uint8 vertex
count) and 8 per vertex (int32 lat, lon), 13 per circle (type, lat, lon, float radius), 9 for
a return point, and a 1-byte end marker; ``max_items()`` is the storage size / 8. On Rover and
Plane with 16 KB of storage or more (``StorageManager.cpp``: the StorageFence areas add up to
672 bytes; CubeOrange and SITL alike) that is 84 items, 83 vertices for one polygon.

With ``BRD_SD_FENCE`` = K (KB, default 0) the fence lives in ``APM/fence.stg`` on the microSD
card instead: ``AC_PolyFence_loader::init`` attaches that file to the fence storage at boot
(``StorageAccess::attach_file``: min(0xFFFF, K x 1024) bytes), so ``max_items()`` grows with it;
a polygon still has at most 255 vertices. Firmware builds it only for boards with 1 MB of RAM or
more, a filesystem and over 1 MB of flash (``AP_SDCARD_STORAGE_ENABLED``: H7-class boards such
as CubeOrange or Pixhawk 6X).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mission_planner.mission.mavlink_enums import MavCmd, MavFrame
from mission_planner.mission.types import MissionItem

__all__ = [
    "FENCE_STORAGE_BYTES",
    "MAX_POLYGON_VERTICES",
    "RALLY_MAX_POINTS",
    "SD_FENCE_MAX_KB",
    "FenceZone",
    "Geofence",
    "RallyPoint",
    "fence_from_items",
    "fence_storage_bytes",
    "fence_storage_size",
    "rally_from_items",
    "rally_items",
    "sd_fence_kb_holding",
]

#: ArduPilot Rover/Plane fence storage on boards with 16 KB or more (StorageManager.cpp).
FENCE_STORAGE_BYTES = 672
#: AC_PolyFence_loader stores a polygon's vertex count in a uint8.
MAX_POLYGON_VERTICES = 255
#: The largest BRD_SD_FENCE that still grows the storage (attach_file caps it at 0xFFFF bytes).
SD_FENCE_MAX_KB = 64
#: AP_Rally: StorageRally / 15 bytes per point: 750 / 15 on Rover and Plane at 16 KB or more.
RALLY_MAX_POINTS = 50
_HEADER_BYTES = 4
_POLYGON_BYTES = 2
_VERTEX_BYTES = 8
_CIRCLE_BYTES = 13
_END_BYTES = 1
_VERTEX = {
    True: MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    False: MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
}
_CIRCLE = {True: MavCmd.NAV_FENCE_CIRCLE_INCLUSION, False: MavCmd.NAV_FENCE_CIRCLE_EXCLUSION}


@dataclass(frozen=True)
class FenceZone:
    """One fence polygon (``vertices`` as (lat, lon) degrees, not closed) or one circle
    (``center`` and ``radius_m``); ``inclusion`` False keeps the vehicle out of it."""

    inclusion: bool
    vertices: tuple[tuple[float, float], ...] = ()
    center: tuple[float, float] | None = None
    radius_m: float = 0.0

    def __post_init__(self) -> None:
        if self.center is None and not 3 <= len(self.vertices) <= MAX_POLYGON_VERTICES:
            raise ValueError(
                f"a fence polygon has 3..{MAX_POLYGON_VERTICES} vertices, got {len(self.vertices)}"
            )
        if self.center is not None and not (math.isfinite(self.radius_m) and self.radius_m > 0):
            raise ValueError(f"a fence circle's radius must be > 0 m, got {self.radius_m}")

    @property
    def is_circle(self) -> bool:
        return self.center is not None

    @property
    def items(self) -> int:
        """How many fence items (vertices, or 1 for a circle) the zone takes."""
        return 1 if self.is_circle else len(self.vertices)


@dataclass(frozen=True)
class Geofence:
    """The zones one fence upload carries."""

    zones: tuple[FenceZone, ...]

    @property
    def item_count(self) -> int:
        return sum(z.items for z in self.zones)

    @property
    def storage_bytes(self) -> int:
        """What ArduPilot's fence storage needs for these zones, end marker included."""
        return fence_storage_bytes([None if z.is_circle else z.items for z in self.zones])

    def mission_items(self) -> list[MissionItem]:
        """The MISSION_TYPE_FENCE items, numbered from 0: every vertex carries its polygon's
        vertex count in param1, a circle its radius (MissionItemProtocol_Fence.cpp)."""
        items: list[MissionItem] = []
        for z in self.zones:
            if z.center is not None:
                lat, lon = z.center
                items.append(_fence_item(len(items), _CIRCLE[z.inclusion], z.radius_m, lat, lon))
                continue
            for lat, lon in z.vertices:
                count = float(len(z.vertices))
                items.append(_fence_item(len(items), _VERTEX[z.inclusion], count, lat, lon))
        return items


@dataclass(frozen=True)
class RallyPoint:
    """A place RTL may go instead of home (degrees; altitude in whole metres above home, as
    AP_Rally stores it in an int16)."""

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    def mission_item(self, seq: int) -> MissionItem:
        return MissionItem(
            seq,
            int(MavFrame.GLOBAL_RELATIVE_ALT),
            int(MavCmd.NAV_RALLY_POINT),
            x=self.lat_deg,
            y=self.lon_deg,
            z=float(math.trunc(self.alt_m)),
        )


def fence_storage_size(sd_fence_kb: int = 0) -> int:
    """The bytes a vehicle's fence storage holds: its internal 672, or with ``BRD_SD_FENCE``
    set, the microSD file's (see the module docstring)."""
    if sd_fence_kb <= 0:
        return FENCE_STORAGE_BYTES
    return min(0xFFFF, sd_fence_kb * 1024)


def sd_fence_kb_holding(storage_bytes: int) -> int:
    """The BRD_SD_FENCE (KB) whose microSD file holds a fence of ``storage_bytes`` (those bytes
    are at least 8 per item, so ``max_items()`` = size / 8 takes its count too)."""
    return max(1, math.ceil(storage_bytes / 1024))


def fence_storage_bytes(zones: Sequence[int | None]) -> int:
    """ArduPilot's fence storage for zones given as vertex counts (None: a circle)."""
    size = _HEADER_BYTES + _END_BYTES
    for n in zones:
        size += _CIRCLE_BYTES if n is None else _POLYGON_BYTES + _VERTEX_BYTES * n
    return size


def rally_items(points: Sequence[RallyPoint]) -> list[MissionItem]:
    """The MISSION_TYPE_RALLY items of ``points``, numbered from 0."""
    return [p.mission_item(k) for k, p in enumerate(points)]


def _fence_item(seq: int, command: int, param1: float, lat: float, lon: float) -> MissionItem:
    # ArduPilot reads a fence item's frame back as 0 (GLOBAL) whatever was sent.
    return MissionItem(seq, int(MavFrame.GLOBAL), int(command), param1=param1, x=lat, y=lon)


def fence_from_items(items: Sequence[MissionItem], where: str = "fence") -> Geofence:
    """The zones of a fence item list (a file or a read-back), checked as ArduPilot checks an
    upload (``validate_fence``): every vertex of a polygon carries its count, at least 3."""
    zones: list[FenceZone] = []
    i = 0
    while i < len(items):
        it = items[i]
        if it.command in (MavCmd.NAV_FENCE_CIRCLE_INCLUSION, MavCmd.NAV_FENCE_CIRCLE_EXCLUSION):
            inclusion = it.command == MavCmd.NAV_FENCE_CIRCLE_INCLUSION
            zones.append(FenceZone(inclusion, center=(it.x, it.y), radius_m=it.param1))
            i += 1
            continue
        if it.command == MavCmd.NAV_FENCE_RETURN_POINT:
            i += 1
            continue
        if it.command not in _VERTEX.values():
            raise ValueError(f"{where}: item {it.seq} is command {it.command}, not a fence item")
        count = int(it.param1)
        run = items[i : i + count]
        if (
            count < 3
            or len(run) < count
            or any((r.command, int(r.param1)) != (it.command, count) for r in run)
        ):
            raise ValueError(
                f"{where}: the polygon from item {it.seq} says {count} vertices but its items "
                "do not follow (ArduPilot wants 3 or more, each with the count in param1)"
            )
        inclusion = it.command == MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION
        zones.append(FenceZone(inclusion, tuple((r.x, r.y) for r in run)))
        i += count
    return Geofence(tuple(zones))


def rally_from_items(items: Sequence[MissionItem], where: str = "rally") -> tuple[RallyPoint, ...]:
    """The rally points of a rally item list (a file or a read-back)."""
    bad = next((it for it in items if it.command != MavCmd.NAV_RALLY_POINT), None)
    if bad is not None:
        raise ValueError(f"{where}: item {bad.seq} is command {bad.command}, not a rally point")
    return tuple(RallyPoint(it.x, it.y, it.z) for it in items)
