"""Fly a mission on a vehicle over MAVLink and record what it did.

The sequence is what a GCS does with ArduPilot, with its start-up races handled as ArduPilot
SITL showed them (issue 20): wait for a heartbeat that no longer says "initialising"
(system_status BOOT or CALIBRATING, custom mode 16), upload (a NO_SPACE "Only 0 items are
supported" while it still initialises is retried, within a bound), read the parameters the
mission relies on (``mission.params``: a plane with DO_LAND_START and RTL_AUTOLAND 0 would
refuse to arm forever, so that is an error at once), ask for the position stream
(MAV_CMD_SET_MESSAGE_INTERVAL), switch to AUTO (MAV_CMD_DO_SET_MODE, custom mode 10 on Rover
and Plane) *before* arming, retried while refused: ArduRover arms in MANUAL without a position
but refuses AUTO until its EKF has one (``Rover/mode.cpp``, ``Mode::enter``); then arm
(MAV_CMD_COMPONENT_ARM_DISARM, retried while the prearm checks fail) and send
MAV_CMD_MISSION_START. Then GLOBAL_POSITION_INT samples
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

from mission_planner.errors import InvalidOption, LinkError, VehicleRejected
from mission_planner.flown.legs import is_nav
from mission_planner.flown.track import FlownTrack, ToXY
from mission_planner.link.params import check_parameters, parameter_lines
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
from mission_planner.mission.mavlink_enums import ArduMode, MavCmd
from mission_planner.mission.params import vehicle_parameters
from mission_planner.mission.types import Mission, MissionItem

AUTO_MODE = int(ArduMode.AUTO)
#: Modes a failsafe (a fence breach, FENCE_ACTION) switches to from AUTO (Rover and Plane
#: ``Mode::Number``): the flight is over there.
FAILSAFE_MODES = {4: "HOLD", 5: "LOITER", 11: "RTL", 12: "SMART_RTL (Rover) / LOITER (Plane)"}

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
    """Wall-clock patience of the flight sequence (seconds).

    ``arm_timeout_s`` bounds each wait of the start: for the vehicle to finish initialising,
    to take the mission, to accept AUTO and to arm; ``arm_retry_s`` is the pause between tries.
    """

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
    _until_accepted(
        client,
        MAV_CMD_DO_SET_MODE,
        (MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, ArduMode.AUTO),
        "AUTO (ArduRover refuses it until its EKF has a position)",
        timing,
        texts,
        say,
    )
    say("in AUTO")
    _until_accepted(
        client,
        MAV_CMD_COMPONENT_ARM_DISARM,
        (1,),
        "arming (the prearm checks)",
        timing,
        texts,
        say,
    )
    say("armed")
    started = client.command(MAV_CMD_MISSION_START, (0, 0))
    say(
        "mission started"
        if started == MAV_RESULT_ACCEPTED
        else f"in AUTO (MISSION_START answered {_RESULTS.get(started, started)})"
    )
    return _record(client, mission, time_limit_s, timing, texts, say)


def _until_accepted(
    client: FlightClient,
    command: int,
    params: Sequence[float],
    what: str,
    timing: FlightTiming,
    texts: list[str],
    say: Progress,
) -> None:
    """Send ``command`` until the vehicle accepts it, within ``timing.arm_timeout_s``."""
    deadline = time.monotonic() + timing.arm_timeout_s
    since = len(texts)
    tries = 0
    while True:
        result = client.command(command, params)
        tries += 1
        if result == MAV_RESULT_ACCEPTED:
            return
        if tries == 1:
            say(f"waiting for the vehicle to accept {what}")
        while True:  # keep the vehicle's reasons ("PreArm: ...") for the error
            event = client.poll_telemetry(0.0)
            if event is None:
                break
            if isinstance(event, StatusText):
                texts.append(event.text)
        if time.monotonic() > deadline:
            said = list(dict.fromkeys(texts[since:]))[-3:]
            why = f": {'; '.join(said)}" if said else ""
            raise LinkError(
                f"the vehicle did not accept {what} within {timing.arm_timeout_s:g} s "
                f"({tries} tries, last answer {_RESULTS.get(result, result)}){why}"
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
    armed_seen = in_auto = False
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
            if event.armed and event.custom_mode == AUTO_MODE:
                in_auto = True
            elif event.armed and in_auto and event.custom_mode in FAILSAFE_MODES:
                # a fence breach (or another failsafe) switched the vehicle out of AUTO
                end_reason = f"left AUTO for {FAILSAFE_MODES[event.custom_mode]}" + (
                    f" ({texts[-1]})" if texts else ""
                )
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
    set_params: bool = False,
) -> tuple[UploadReport, FlightLog]:
    """Connect (pymavlink), wait out start-up, upload and verify ``mission``, check the
    parameters it relies on (setting them with ``set_params``), fly it; return both reports.

    Raises LinkError when a parameter would stop the flight (e.g. RTL_AUTOLAND 0 with
    DO_LAND_START: ArduPlane never arms), naming the parameter and how to set it.
    """
    from mission_planner.link import ProtocolTiming, connect

    say = progress or (lambda _text: None)
    timing = timing or FlightTiming()
    with connect(connection, timing=ProtocolTiming(heartbeat_timeout_s=heartbeat_timeout_s)) as c:
        say(f"connected to {connection}")
        flight_client: FlightClient = c  # type: ignore[assignment]  # pymavlink has telemetry
        _wait_until_initialised(flight_client, timing, say)
        report = _upload_once_ready(flight_client, mission, timing, say)
        say(f"uploaded {report.items} items, verified")
        _require_parameters(c, mission, set_params, say)
        log = fly(
            flight_client,
            mission,
            time_limit_s=time_limit_s,
            position_hz=position_hz,
            timing=timing,
            progress=say,
        )
    return report, log


_STATES_INITIALISING = frozenset({0, 1, 2})  # MAV_STATE UNINIT, BOOT, CALIBRATING


def _wait_until_initialised(client: FlightClient, timing: FlightTiming, say: Progress) -> None:
    """Wait for a heartbeat that no longer says the vehicle is initialising."""
    deadline = time.monotonic() + timing.arm_timeout_s
    told = False
    while time.monotonic() < deadline:
        event = client.poll_telemetry(0.5)
        if not isinstance(event, VehicleState):
            continue
        if (
            event.system_status not in _STATES_INITIALISING
            and event.custom_mode != ArduMode.INITIALISING
        ):
            return
        if not told:
            say("waiting for the vehicle to finish initialising")
            told = True
    raise LinkError(
        f"the vehicle was still initialising after {timing.arm_timeout_s:g} s (its heartbeat "
        "says system_status BOOT/CALIBRATING or mode INITIALISING)"
    )


def _upload_once_ready(
    client: FlightClient, mission: Mission, timing: FlightTiming, say: Progress
) -> UploadReport:
    """Upload; a NO_SPACE that says 0 items (ArduPilot still starting) is retried."""
    deadline = time.monotonic() + timing.arm_timeout_s
    while True:
        try:
            return client.upload(mission)
        except VehicleRejected as err:
            if err.capacity != 0 or time.monotonic() > deadline:
                raise
            say("the vehicle stores 0 items while it starts up; uploading again shortly")
            time.sleep(timing.arm_retry_s)


def _require_parameters(client: object, mission: Mission, set_params: bool, say: Progress) -> None:
    """Read the parameters the mission relies on; a wrong one that blocks the flight raises."""
    checks = check_parameters(client, vehicle_parameters(mission), set_params=set_params)
    for line in parameter_lines(checks):
        say(line)
    blocking = [c for c in checks if c.value is not None and not c.ok and c.requirement.blocks]
    if blocking:
        raise LinkError(
            "the vehicle would not fly this mission: "
            + "; ".join(c.text.removeprefix("WARNING: ") for c in blocking)
            + " (or pass --set-params)"
        )
