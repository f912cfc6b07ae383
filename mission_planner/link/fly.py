"""Fly a mission on a vehicle over MAVLink and record what it did.

The sequence is what a GCS does with ArduPilot: ask for the position stream
(MAV_CMD_SET_MESSAGE_INTERVAL), arm (MAV_CMD_COMPONENT_ARM_DISARM, retried while the vehicle
is not ready: SITL's EKF needs a few seconds), switch to AUTO (MAV_CMD_DO_SET_MODE, custom
mode 10 on Rover and Plane) and send MAV_CMD_MISSION_START. Then GLOBAL_POSITION_INT samples
are recorded, each tagged with the NAV item being flown to (MISSION_CURRENT, and the item after
each MISSION_ITEM_REACHED), until the mission ends: the last NAV item reached, MISSION_CURRENT
saying COMPLETE, a plane disarming after its landing, or the vehicle arriving at a final
unlimited loiter. A simulated-time limit (the vehicle's own clock) ends a flight that does not.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from mission_planner.errors import InvalidOption, LinkError
from mission_planner.flown.legs import is_nav
from mission_planner.flown.track import FlownTrack, ToXY
from mission_planner.link.telemetry import (
    ItemReached,
    MissionCurrent,
    Position,
    StatusText,
    Telemetry,
    VehicleState,
)
from mission_planner.link.types import UploadReport, VehicleInfo
from mission_planner.mission.build import mission_length_m
from mission_planner.mission.mavlink_enums import MavCmd
from mission_planner.mission.types import Mission, MissionItem

__all__ = [
    "FlightClient",
    "FlightLog",
    "FlightTiming",
    "default_time_limit_s",
    "fly",
    "position_rate_hz",
    "upload_and_fly",
]

MAV_CMD_DO_SET_MODE = 176
MAV_CMD_MISSION_START = 300
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_CMD_SET_MESSAGE_INTERVAL = 511
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_RESULT_ACCEPTED = 0
MISSION_STATE_COMPLETE = 5
AUTO_MODE = 10  # ArduRover and ArduPlane
_MSG_GLOBAL_POSITION_INT = 33
_RESULTS = {
    0: "ACCEPTED",
    1: "TEMPORARILY_REJECTED",
    2: "DENIED",
    3: "UNSUPPORTED",
    4: "FAILED",
    5: "IN_PROGRESS",
    6: "CANCELLED",
}

Progress = Callable[[str], None]


class FlightClient(Protocol):
    """What flying needs from a link client (the pymavlink backend provides it)."""

    vehicle: VehicleInfo

    def upload(self, mission: Mission, **kw: object) -> UploadReport: ...

    def command(
        self, command: int, params: Sequence[float] = (), *, timeout_s: float | None = None
    ) -> int: ...

    def poll_telemetry(self, timeout_s: float) -> Telemetry | None: ...


@dataclass(frozen=True)
class FlightTiming:
    """Wall-clock patience of the flight sequence (seconds)."""

    arm_timeout_s: float = 180.0
    arm_retry_s: float = 2.0
    silence_timeout_s: float = 30.0


@dataclass(frozen=True, eq=False)
class FlightLog:
    """The recorded flight: one row per GLOBAL_POSITION_INT after the mission started."""

    t_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    alt_m: np.ndarray
    heading_deg: np.ndarray
    seq: np.ndarray
    reached: tuple[int, ...]
    completed: bool
    end_reason: str
    statustexts: tuple[str, ...] = field(default=())

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    def track(self, to_xy: ToXY) -> FlownTrack:
        """The log as a :class:`FlownTrack` in metres (``to_xy``: lon, lat -> x, y)."""
        return FlownTrack.from_lonlat(
            self.t_s,
            self.lon_deg,
            self.lat_deg,
            to_xy,
            heading_deg=self.heading_deg,
            seq=self.seq,
            alt_m=self.alt_m,
            completed=self.completed,
            end_reason=self.end_reason,
            reached=self.reached,
        )


def position_rate_hz(speed_m_s: float, spacing_m: float = 2.0) -> float:
    """A GLOBAL_POSITION_INT rate giving a sample every ``spacing_m`` or so (1..10 Hz)."""
    return min(10.0, max(1.0, speed_m_s / spacing_m))


def _check(client: FlightClient, command: int, params: Sequence[float], what: str) -> None:
    result = client.command(command, params)
    if result != MAV_RESULT_ACCEPTED:
        name = _RESULTS.get(result, str(result))
        raise LinkError(f"the vehicle refused {what} ({name})")


def fly(
    client: FlightClient,
    mission: Mission,
    *,
    time_limit_s: float,
    position_hz: float,
    timing: FlightTiming | None = None,
    progress: Progress | None = None,
) -> FlightLog:
    """Arm, fly ``mission`` (already on the vehicle) in AUTO, and record until it ends.

    ``time_limit_s`` is in the vehicle's time (GLOBAL_POSITION_INT ``time_boot_ms``), so it
    means the same at any SITL speed-up. Raises LinkError when the vehicle refuses to arm or
    to change mode, or falls silent.
    """
    if not hasattr(client, "poll_telemetry"):
        raise InvalidOption("flying a mission needs the pymavlink backend (--backend pymavlink)")
    if not (math.isfinite(time_limit_s) and time_limit_s > 0):
        raise InvalidOption(f"the flight time limit must be > 0 s, got {time_limit_s}")
    timing = timing or FlightTiming()
    say = progress or (lambda _text: None)
    texts: list[str] = []
    # Old firmware may refuse; MISSION_CURRENT keeps the vehicle's own rate (it also follows
    # from MISSION_ITEM_REACHED), so a fast SITL is not asked for more than it needs.
    client.command(MAV_CMD_SET_MESSAGE_INTERVAL, (_MSG_GLOBAL_POSITION_INT, 1e6 / position_hz))
    _arm(client, timing, texts, say)
    _check(client, MAV_CMD_DO_SET_MODE, (MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, AUTO_MODE), "AUTO")
    started = client.command(MAV_CMD_MISSION_START, (0, 0))
    say(
        "mission started"
        if started == MAV_RESULT_ACCEPTED
        else f"in AUTO (MISSION_START answered {_RESULTS.get(started, started)})"
    )
    return _record(client, mission, time_limit_s, timing, texts, say)


def _arm(client: FlightClient, timing: FlightTiming, texts: list[str], say: Progress) -> None:
    deadline = time.monotonic() + timing.arm_timeout_s
    while True:
        result = client.command(MAV_CMD_COMPONENT_ARM_DISARM, (1,))
        if result == MAV_RESULT_ACCEPTED:
            say("armed")
            return
        while True:  # keep the vehicle's reasons ("PreArm: ...") for the error
            event = client.poll_telemetry(0.0)
            if event is None:
                break
            if isinstance(event, StatusText):
                texts.append(event.text)
        if time.monotonic() > deadline:
            said = [t for t in texts if "arm" in t.lower()][-3:]
            why = f": {'; '.join(said)}" if said else ""
            raise LinkError(
                f"the vehicle did not arm within {timing.arm_timeout_s:g} s "
                f"(last answer {_RESULTS.get(result, result)}){why}"
            )
        end = time.monotonic() + timing.arm_retry_s
        while time.monotonic() < end:
            event = client.poll_telemetry(end - time.monotonic())
            if isinstance(event, StatusText):
                texts.append(event.text)


def _record(
    client: FlightClient,
    mission: Mission,
    time_limit_s: float,
    timing: FlightTiming,
    texts: list[str],
    say: Progress,
) -> FlightLog:
    items = mission.items
    navs = [it.seq for it in items[1:] if is_nav(it)]
    last_nav = navs[-1] if navs else 0
    next_nav = {s: n for s, n in zip(navs, [*navs[1:], last_nav], strict=True)}
    final = items[last_nav] if last_nav else None
    rows: list[tuple[float, float, float, float, float, int]] = []
    reached: list[int] = []
    current = navs[0] if navs else 0
    armed_seen = False
    t0: float | None = None
    last_heard = time.monotonic()
    end_reason, completed = "", False
    shown = 0
    while not end_reason:
        event = client.poll_telemetry(0.5)
        now = time.monotonic()
        if event is None:
            if now - last_heard > timing.silence_timeout_s:
                raise LinkError(
                    f"no telemetry from the vehicle for {timing.silence_timeout_s:g} s "
                    f"({len(rows)} positions recorded)"
                )
            continue
        if isinstance(event, Position):
            last_heard = now
            if t0 is None:
                t0 = event.time_s
            heading = math.nan if event.heading_deg is None else event.heading_deg
            rows.append(
                (event.time_s, event.lat_deg, event.lon_deg, event.alt_rel_m, heading, current)
            )
            if event.time_s - t0 > time_limit_s:
                end_reason = f"time limit of {time_limit_s:.0f} s reached"
            elif final is not None and _holding_at(final, current, event):
                end_reason, completed = f"holding at item {final.seq} (unlimited loiter)", True
        elif isinstance(event, MissionCurrent):
            if event.seq in next_nav:
                current = event.seq
            if event.state == MISSION_STATE_COMPLETE and rows:
                end_reason, completed = "mission complete", True
        elif isinstance(event, ItemReached):
            reached.append(event.seq)
            if event.seq in next_nav:
                current = next_nav[event.seq]
            if event.seq >= last_nav:
                end_reason, completed = "mission complete", True
            if len(reached) >= shown + max(1, len(navs) // 10):
                shown = len(reached)
                say(f"reached item {event.seq} of {last_nav}")
        elif isinstance(event, VehicleState):
            if event.armed:
                armed_seen = True
            elif armed_seen:
                landed = final is not None and final.command == MavCmd.NAV_LAND
                on_final = current == last_nav
                completed = landed and on_final
                end_reason = "landed" if completed else "disarmed before the end of the mission"
        elif isinstance(event, StatusText):
            texts.append(event.text)
    arr = np.array(rows, dtype=float).reshape(-1, 6)
    return FlightLog(
        t_s=arr[:, 0],
        lat_deg=arr[:, 1],
        lon_deg=arr[:, 2],
        alt_m=arr[:, 3],
        heading_deg=arr[:, 4],
        seq=arr[:, 5].astype(np.int64),
        reached=tuple(reached),
        completed=completed,
        end_reason=end_reason,
        statustexts=tuple(texts),
    )


def _holding_at(final: MissionItem, current: int, pos: Position) -> bool:
    """At the final NAV_LOITER_UNLIM's point: ArduPilot circles there and reports nothing."""
    if final.command != MavCmd.NAV_LOITER_UNLIM or current != final.seq:
        return False
    radius = max(abs(final.param3), 5.0)
    return _distance_m(pos.lat_deg, pos.lon_deg, final.x, final.y) <= radius + 5.0


def _distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    r = 6_371_008.8
    dlat = math.radians(lat2 - lat1)
    dlon = math.radians(lon2 - lon1) * math.cos(math.radians((lat1 + lat2) / 2))
    return r * math.hypot(dlat, dlon)


def default_time_limit_s(mission: Mission, speed_m_s: float) -> float:
    """Three times the mission's length at ``speed_m_s``, plus ten minutes (vehicle time)."""
    return 3.0 * mission_length_m(mission.items) / max(speed_m_s, 0.1) + 600.0


def upload_and_fly(
    connection: str,
    mission: Mission,
    *,
    time_limit_s: float,
    position_hz: float,
    heartbeat_timeout_s: float = 10.0,
    timing: FlightTiming | None = None,
    progress: Progress | None = None,
) -> tuple[UploadReport, FlightLog]:
    """Connect (pymavlink), upload and verify ``mission``, fly it and return both reports."""
    from mission_planner.link import ProtocolTiming, connect

    say = progress or (lambda _text: None)
    with connect(connection, timing=ProtocolTiming(heartbeat_timeout_s=heartbeat_timeout_s)) as c:
        say(f"connected to {connection}")
        report = c.upload(mission)
        say(f"uploaded {report.items} items, verified")
        log = fly(
            c,  # type: ignore[arg-type]  # the pymavlink client has command/poll_telemetry
            mission,
            time_limit_s=time_limit_s,
            position_hz=position_hz,
            timing=timing,
            progress=say,
        )
    return report, log
