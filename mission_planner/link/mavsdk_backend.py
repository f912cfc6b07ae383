"""The same mission operations over MAVSDK's ``mission_raw`` plugin (``mavsdk`` 4.x wheel).

mavsdk 4.x calls the MAVSDK C++ library in-process through ctypes; there is no
``mavsdk_server`` to start. Its blocking calls have no deadline of their own, so every
operation here runs the async variant and waits on an event with our timeout, cancelling the
transfer when it expires. MAVSDK prints its log to stdout; while a client is open its log is
routed into the client instead (MAVSDK's log hook is process-wide, so open one MAVSDK client
at a time).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk import logging as mavsdk_logging
from mavsdk.autopilot import Autopilot
from mavsdk.plugins.mission_raw.mission_raw import (
    MissionItem as RawItem,
)
from mavsdk.plugins.mission_raw.mission_raw import (
    MissionPlan,
    MissionRaw,
    MissionRawResult,
)
from mavsdk.plugins.telemetry import Telemetry
from mavsdk.vehicle import Vehicle

from mission_planner.errors import LinkError, UploadTimeout, VehicleRejected
from mission_planner.link.connection import Endpoint, parse_connection
from mission_planner.link.types import (
    Progress,
    ProtocolTiming,
    UploadReport,
    VehicleInfo,
    item_from_wire,
)
from mission_planner.link.verify import check_vehicle_type, read_back_report
from mission_planner.mission.files import vehicle_name_for_mav_type
from mission_planner.mission.mavlink_enums import (
    INT_FRAME_OF,
    NON_INT_FRAME_OF,
    MavAutopilot,
    MavType,
    decode_xy,
    encode_xy,
)
from mission_planner.mission.types import Mission, MissionItem

__all__ = ["MavsdkClient", "connect"]

# MAVSDK reports a coarse vehicle class (an ArduPilot boat shows as GENERIC), so only these
# are known; the rest stay MAV_TYPE_GENERIC, which the vehicle-type check lets pass.
_MAV_TYPE_OF = {
    Vehicle.FIXED_WING: MavType.FIXED_WING,
    Vehicle.ROVER: MavType.GROUND_ROVER,
    Vehicle.MULTICOPTER: MavType.QUADROTOR,
}
_AUTOPILOT_OF = {Autopilot.ARDUPILOT: MavAutopilot.ARDUPILOTMEGA, Autopilot.PX4: MavAutopilot.PX4}
_TIMEOUT_RESULTS = {MissionRawResult.TIMEOUT, MissionRawResult.NO_SYSTEM}


def _to_raw(item: MissionItem) -> RawItem:
    frame = INT_FRAME_OF.get(item.frame, item.frame)
    xi, yi = encode_xy(frame, item.x, item.y)
    return RawItem(
        item.seq,
        frame,
        item.command,
        item.current,
        item.autocontinue,
        item.param1,
        item.param2,
        item.param3,
        item.param4,
        xi,
        yi,
        item.z,
        0,
    )


def _from_raw(raw: Any) -> MissionItem:
    frame = NON_INT_FRAME_OF.get(int(raw.frame), int(raw.frame))
    x, y = decode_xy(frame, int(raw.x), int(raw.y))
    return item_from_wire(raw, frame, x, y)


class _Waiter:
    """A one-shot result set from MAVSDK's callback thread and awaited with a deadline."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self.value: Any = None

    def set(self, value: Any) -> None:
        self.value = value
        self._event.set()

    def wait(self, timeout_s: float) -> bool:
        return self._event.wait(max(0.0, timeout_s))


class MavsdkClient:
    """One MAVSDK connection to one autopilot; same operations as the pymavlink client."""

    backend = "mavsdk"

    def __init__(
        self,
        sdk: Mavsdk,
        system: Any,
        *,
        name: str,
        timing: ProtocolTiming,
        logs: list[str],
    ) -> None:
        self._sdk = sdk
        self._system = system
        self._name = name
        self.timing = timing
        self.native_log = logs
        self._mission = MissionRaw(system)
        self._telemetry = Telemetry(system)
        self._texts: list[tuple[float, str]] = []
        self._texts_lock = threading.Lock()
        self._text_sub = self._telemetry.subscribe_status_text(self._on_text)
        self._closed = False
        self.download_attempts = 0
        ids = system.component_ids() or [1]
        self.vehicle = VehicleInfo(
            system_id=int(system.get_system_id()),
            component_id=int(ids[0]),
            mav_type=int(_MAV_TYPE_OF.get(system.vehicle_type(), MavType.GENERIC)),
            autopilot=int(_AUTOPILOT_OF.get(system.autopilot_type(), MavAutopilot.GENERIC)),
        )

    @classmethod
    def connect(
        cls,
        connection: str | Endpoint,
        *,
        baud: int | None = None,
        timing: ProtocolTiming | None = None,
        target_system: int | None = None,
    ) -> MavsdkClient:
        """Open ``connection`` through MAVSDK and wait for its first autopilot."""
        endpoint = (
            parse_connection(connection, baud=baud) if isinstance(connection, str) else connection
        )
        timing = timing or ProtocolTiming()
        logs: list[str] = []

        def keep_log(level: Any, message: str, file: str | None, line: int) -> bool:
            logs.append(f"{level.name}: {message}")
            del logs[:-200]
            return True  # handled: MAVSDK prints nothing

        mavsdk_logging.log_subscribe(keep_log)
        sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        try:
            result = sdk.add_any_connection(endpoint.mavsdk_url)
            if int(result) != 0:
                raise LinkError(f"MAVSDK cannot open {endpoint}: {getattr(result, 'name', result)}")
            system = _first_autopilot(sdk, timing.heartbeat_timeout_s, target_system)
            if system is None:
                raise LinkError(
                    f"no autopilot heartbeat on {endpoint} within {timing.heartbeat_timeout_s:g} s"
                    " (MAVSDK); check the connection string and that the vehicle is on"
                )
            return cls(sdk, system, name=str(endpoint), timing=timing, logs=logs)
        except BaseException:
            sdk.destroy()
            mavsdk_logging.log_unsubscribe()
            raise

    def _on_text(self, status: Any, _user: Any = None) -> None:
        with self._texts_lock:
            self._texts.append((time.monotonic(), str(status.text)))

    def _texts_since(self, t0: float) -> list[str]:
        with self._texts_lock:
            return [text for t, text in self._texts if t >= t0]

    def close(self) -> None:
        """Stop MAVSDK and give its log back to stdout; idempotent."""
        if self._closed:
            return
        self._closed = True
        self._sdk.destroy()
        mavsdk_logging.log_unsubscribe()

    def __enter__(self) -> MavsdkClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ operations

    def _fail(self, result: MissionRawResult, what: str, t0: float) -> LinkError:
        time.sleep(self.timing.statustext_linger_s)
        texts = self._texts_since(t0)
        said = f": {'; '.join(texts)}" if texts else ""
        if result in _TIMEOUT_RESULTS:
            return UploadTimeout(f"MAVSDK {what} on {self._name} timed out ({result.name}){said}")
        return VehicleRejected(
            f"MAVSDK {what} on {self._name} failed: {result.name}{said}", result.name
        )

    def upload(
        self,
        mission: Mission,
        *,
        timeout_s: float = 120.0,
        progress: Progress | None = None,
        verify: bool = True,
        check_vehicle: bool = True,
    ) -> UploadReport:
        """Upload through ``mission_raw``, then read back and compare like the pymavlink client."""
        if check_vehicle:
            check_vehicle_type(mission, self.vehicle, self._name)
        n = len(mission.items)
        t0 = time.monotonic()
        deadline = t0 + timeout_s
        plan = MissionPlan([_to_raw(it) for it in mission.items])
        attempts = 0
        while True:
            attempts += 1
            result = self._upload_once(plan, n, deadline, progress)
            # ArduPilot answers a duplicated item with INVALID_SEQUENCE and carries on, but
            # MAVSDK gives up on it (QGC learned to ignore it, qgroundcontrol#6718); a new
            # MISSION_COUNT restarts the transfer on the vehicle, so start over.
            if result != MissionRawResult.INVALID_SEQUENCE:
                break
            if attempts >= self.timing.retries or time.monotonic() >= deadline:
                raise self._fail(result, f"upload ({attempts} attempts)", t0)
        # MAVSDK reports TIMEOUT also when only the vehicle's final ACK was lost; with a
        # read-back to follow, that decides whether the mission arrived.
        if result != MissionRawResult.SUCCESS and not (verify and result in _TIMEOUT_RESULTS):
            raise self._fail(result, "upload", t0)
        ack = result.name
        transfer_s = time.monotonic() - t0
        if progress is not None:
            progress("upload", n, n)
        if not verify:
            return UploadReport(
                backend=self.backend,
                items=n,
                ack=ack,
                transfer_s=transfer_s,
                verify_s=0.0,
                verified=False,
                statustexts=tuple(self._texts_since(t0)),
            )
        t1 = time.monotonic()
        got = self._download_items(max(1.0, timeout_s - transfer_s), progress)
        notes = []
        if result != MissionRawResult.SUCCESS:
            notes.append(f"MAVSDK reported {ack}; the read-back decided")
        if attempts > 1:
            notes.append(f"the upload took {attempts} MAVSDK attempts")
        if self.download_attempts > 1:
            notes.append(f"the read-back took {self.download_attempts} MAVSDK downloads")
        report = UploadReport(
            backend=self.backend,
            items=n,
            ack=ack,
            transfer_s=transfer_s,
            verify_s=0.0,
            verified=False,
        )
        return read_back_report(
            report,
            mission.items,
            got,
            self.vehicle,
            where=self._name,
            verify_s=time.monotonic() - t1,
            statustexts=tuple(self._texts_since(t0)),
            notes=notes,
            why=f" (MAVSDK's upload ended with {ack})" if ack != "SUCCESS" else "",
        )

    def _upload_once(
        self, plan: MissionPlan, n: int, deadline: float, progress: Progress | None
    ) -> MissionRawResult:
        done = _Waiter()

        def on_progress(result: MissionRawResult, data: Any, _user: Any) -> None:
            if result == MissionRawResult.NEXT:
                if progress is not None and not math.isnan(data.progress):
                    progress("upload", round(data.progress * n), n)
                return
            done.set(result)

        self._mission.upload_mission_with_progress_async(plan, on_progress)
        if not done.wait(deadline - time.monotonic()):
            self._mission.cancel_mission_upload()
            raise UploadTimeout(f"MAVSDK upload to {self._name} did not finish in time")
        return done.value

    def _download_items(self, timeout_s: float, progress: Progress | None) -> list[MissionItem]:
        """Download, starting over when MAVSDK's own retries run out, until the deadline.

        MAVSDK gives up on an item after a fixed number of re-requests, which on a link losing
        one packet in five happens every few hundred items; the whole download is repeated
        then (``download_attempts`` counts them).
        """
        t0 = time.monotonic()
        deadline = t0 + timeout_s
        self.download_attempts = 0
        while True:
            self.download_attempts += 1
            done = _Waiter()

            def on_done(result: MissionRawResult, items: list[Any], _user: Any, w=done) -> None:
                w.set((result, items))

            self._mission.download_mission_async(on_done)
            if not done.wait(deadline - time.monotonic()):
                self._mission.cancel_mission_download()
                raise UploadTimeout(
                    f"MAVSDK download from {self._name} did not finish in {timeout_s:g} s "
                    f"({self.download_attempts} attempts)"
                )
            result, raw = done.value
            if result == MissionRawResult.SUCCESS:
                break
            if result not in _TIMEOUT_RESULTS or time.monotonic() >= deadline:
                raise self._fail(result, "download", t0)
        items = [_from_raw(r) for r in raw]
        if progress is not None:
            progress("download", len(items), len(items))
        return items

    def download(self, *, timeout_s: float = 120.0, progress: Progress | None = None) -> Mission:
        """The vehicle's mission; item 0 is its home."""
        items = self._download_items(timeout_s, progress)
        home = items[0] if items else MissionItem(0, 0, 16)
        return Mission(
            items=tuple(items),
            vehicle=vehicle_name_for_mav_type(self.vehicle.mav_type),
            home_lat_deg=home.x if home.is_global else 0.0,
            home_lon_deg=home.y if home.is_global else 0.0,
            home_alt_m=home.z,
        )

    def clear(self, *, timeout_s: float = 15.0) -> None:
        """Delete the vehicle's mission."""
        t0 = time.monotonic()
        done = _Waiter()
        self._mission.clear_mission_async(lambda result, _user: done.set(result))
        if not done.wait(timeout_s):
            raise UploadTimeout(f"MAVSDK clear on {self._name} did not finish in {timeout_s:g} s")
        if done.value != MissionRawResult.SUCCESS:
            raise self._fail(done.value, "clear", t0)


def _first_autopilot(sdk: Mavsdk, timeout_s: float, target_system: int | None) -> Any | None:
    """The first autopilot MAVSDK discovers (with ``target_system``'s id, if given)."""
    if target_system is None:
        return sdk.first_autopilot(timeout_s)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for system in sdk.get_systems():
            if system.has_autopilot() and system.get_system_id() == target_system:
                return system
        time.sleep(0.05)
    return None


def connect(
    connection: str | Endpoint,
    *,
    baud: int | None = None,
    timing: ProtocolTiming | None = None,
    target_system: int | None = None,
) -> MavsdkClient:
    """Open a MAVSDK-backed client (see :meth:`MavsdkClient.connect`)."""
    return MavsdkClient.connect(connection, baud=baud, timing=timing, target_system=target_system)
