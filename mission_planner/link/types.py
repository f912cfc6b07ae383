"""Value types of the link stage: who is on the other end, protocol timers, and upload reports.

Every backend (pymavlink, MAVSDK) satisfies :class:`MissionClient`; its operations are whole
operations with deadlines that return a value or raise from the package's error family.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from mission_planner.errors import InvalidOption, LinkError
from mission_planner.mission.types import Mission, MissionItem

__all__ = [
    "MissionClient",
    "Progress",
    "ProtocolTiming",
    "UploadReport",
    "VehicleInfo",
    "VerificationFailed",
    "item_from_wire",
]

Progress = Callable[[str, int, int], None]
"""Progress callback: ``progress(phase, done, total)``, phase "upload" or "download"."""


@dataclass(frozen=True)
class VehicleInfo:
    """The autopilot a client talks to, as its HEARTBEAT describes it."""

    system_id: int
    component_id: int
    mav_type: int
    autopilot: int

    @property
    def is_ardupilot(self) -> bool:
        """ArduPilot firmware (MAV_AUTOPILOT_ARDUPILOTMEGA)."""
        return self.autopilot == 3


@dataclass(frozen=True)
class ProtocolTiming:
    """Timers of the GCS side of the mission protocol (seconds).

    Defaults follow the MAVLink mission protocol (1.5 s, 5 retries for COUNT and other
    requests) and ArduPilot's own limits (it gives up on a silent GCS after 8 s, so the idle
    limit waits a little longer). Tests and benchmarks shorten them against the fast mock.
    """

    heartbeat_timeout_s: float = 10.0
    retry_s: float = 1.5
    retries: int = 5
    item_retry_s: float = 0.5
    idle_timeout_s: float = 10.0
    statustext_linger_s: float = 0.3
    gcs_heartbeat_s: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "heartbeat_timeout_s",
            "retry_s",
            "item_retry_s",
            "idle_timeout_s",
            "statustext_linger_s",
            "gcs_heartbeat_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                flag = "--" + name.removesuffix("_s").replace("_", "-")
                raise InvalidOption(f"{flag} ({name}) must be > 0 s, got {value}")
        if self.retries < 1:
            raise InvalidOption(f"--retries must be >= 1, got {self.retries}")


@dataclass(frozen=True)
class UploadReport:
    """What an upload did: counts, times, the vehicle's answer and the read-back comparison.

    ``ack`` is the enum name of the final MISSION_ACK ("MAV_MISSION_ACCEPTED"), or "none" when
    the acknowledgement was lost and the read-back alone confirmed the mission.
    ``retransmissions`` counts items sent more than once (vehicle re-requests and our resends).
    ``differences`` lists real mismatches found on read-back (empty when ``verified``);
    ``notes`` lists fields the vehicle is known to drop or round that were tolerated.
    """

    backend: str
    items: int
    ack: str
    transfer_s: float
    verify_s: float
    verified: bool
    retransmissions: int = 0
    count_resends: int = 0
    differences: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    statustexts: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        """Accepted (or confirmed by read-back) and verified."""
        return self.verified and not self.differences


class VerificationFailed(LinkError):
    """The mission read back from the vehicle differs from the one sent; ``report`` says how."""

    def __init__(self, message: str, report: UploadReport) -> None:
        super().__init__(message)
        self.report = report


@runtime_checkable
class MissionClient(Protocol):
    """One connection to one autopilot, offering whole mission operations."""

    backend: str
    vehicle: VehicleInfo

    def upload(
        self,
        mission: Mission,
        *,
        timeout_s: float = 120.0,
        progress: Progress | None = None,
        verify: bool = True,
        check_vehicle: bool = True,
    ) -> UploadReport:
        """Send ``mission``, then read it back and compare; raise on any failure.

        ``check_vehicle`` refuses a mission planned for another kind of vehicle.
        """
        ...

    def download(self, *, timeout_s: float = 120.0, progress: Progress | None = None) -> Mission:
        """Read the vehicle's mission (item 0 is the vehicle's home)."""
        ...

    def clear(self, *, timeout_s: float = 15.0) -> None:
        """Delete the vehicle's mission."""
        ...

    def close(self) -> None:
        """Release the connection; idempotent."""
        ...

    def __enter__(self) -> MissionClient: ...

    def __exit__(self, *exc: object) -> None: ...


def item_from_wire(msg: Any, frame: int, x: float, y: float) -> MissionItem:
    """A MissionItem from any mission-item-shaped message (pymavlink or MAVSDK), once the
    backend has decoded its frame and x/y (integer 1e7 degrees or floats)."""
    return MissionItem(
        seq=int(msg.seq),
        frame=frame,
        command=int(msg.command),
        current=1 if msg.current else 0,
        autocontinue=1 if msg.autocontinue else 0,
        param1=float(msg.param1),
        param2=float(msg.param2),
        param3=float(msg.param3),
        param4=float(msg.param4),
        x=x,
        y=y,
        z=float(msg.z),
    )
