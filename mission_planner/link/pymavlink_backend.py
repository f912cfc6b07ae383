"""The GCS side of the MAVLink mission protocol over pymavlink's MAVLink 2 ``ardupilotmega`` codec.

Only the generated codec is used (``pymavlink.dialects.v20.ardupilotmega``), never ``mavutil``:
mavutil picks a dialect through ``os.environ`` at import and flips every connection to
MAVLink 2 through ``os.environ['MAVLINK20']`` when one link sees a v2 frame. Here the dialect
and the protocol version are fixed per client, and the bytes travel over our own transports.

The protocol follows the MAVLink spec and ArduPilot's behaviour: MISSION_COUNT is resent on
silence (1.5 s, 5 tries); once the vehicle asks, every MISSION_REQUEST or legacy MISSION_REQUEST
(which ArduPilot sends) is answered with MISSION_ITEM_INT, re-requests included; an
INVALID_SEQUENCE ack does not end the transfer (ArduPilot sends one for a duplicate item);
any other non-accepted ack fails it, reported with the vehicle's STATUSTEXT. If the final ack
is lost, the last item is resent; ArduPilot, no longer receiving, then answers ERROR, and the
read-back decides.
"""

from __future__ import annotations

import contextlib
import math
import re
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission_planner.errors import LinkError, UploadTimeout, VehicleRejected
from mission_planner.link.connection import Endpoint, parse_connection
from mission_planner.link.telemetry import (
    ItemReached,
    MissionCurrent,
    Position,
    StatusText,
    Telemetry,
    VehicleState,
)
from mission_planner.link.transport import Transport, open_transport
from mission_planner.link.types import (
    Progress,
    ProtocolTiming,
    UploadReport,
    VehicleInfo,
    item_from_wire,
)
from mission_planner.link.verify import (
    check_vehicle_type,
    kept_read_back_report,
    read_back_report,
)
from mission_planner.mission.files import vehicle_name_for_mav_type
from mission_planner.mission.geofence import fence_from_items, sd_fence_kb_holding
from mission_planner.mission.mavlink_enums import (
    INT_FRAME_OF,
    NON_INT_FRAME_OF,
    MavAutopilot,
    MavMissionResult,
    MavMissionType,
    MavType,
    decode_xy,
    encode_xy,
    mission_result_name,
)
from mission_planner.mission.types import Mission, MissionItem

__all__ = ["PymavlinkClient", "connect"]

_POLL_S = 0.02
# ArduPilot announces itself after boot, e.g. "ArduRover V4.5.7 (abc123)".
_BOOT_BANNER = re.compile(r"^Ardu\w+ V\d")


class _TransportWriter:
    """The ``file`` pymavlink's MAVLink object writes packed frames to."""

    def __init__(self, transport: Transport) -> None:
        self._transport = transport

    def write(self, data: bytes) -> None:
        self._transport.send(bytes(data))


@dataclass
class _Transfer:
    """An upload in flight: what was asked and sent, resends, and the final answer."""

    items: Sequence[MissionItem]
    count_msg: Any
    t0: float
    count_sends: int = 1
    last_count: float = 0.0
    started: bool = False
    highest: int = -1  # highest seq requested: items below it are acknowledged
    retransmissions: int = 0
    last_activity: float = 0.0
    final_sent: float | None = None
    final_resends: int = 0
    ack: str = "none"  # the vehicle's final MISSION_ACK ("none": it never came)
    done: bool = False
    sent: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.sent = [0] * len(self.items)

    @property
    def n(self) -> int:
        return len(self.items)


class PymavlinkClient:
    """One MAVLink 2 link to one autopilot; mission operations are blocking, with deadlines."""

    backend = "pymavlink"

    def __init__(
        self,
        transport: Transport,
        *,
        name: str,
        timing: ProtocolTiming | None = None,
        source_system: int = 255,
        source_component: int = 190,
    ) -> None:
        self._transport = transport
        self._name = name
        self.timing = timing or ProtocolTiming()
        self._mav = mavlink2.MAVLink(
            _TransportWriter(transport), srcSystem=source_system, srcComponent=source_component
        )
        self._mav.robust_parsing = True
        self._inbox: deque[Any] = deque()
        self._telemetry: deque[Telemetry] = deque()
        self._statustexts: deque[tuple[float, str]] = deque(maxlen=64)
        self._last_gcs_heartbeat = -1e9
        self._last_vehicle_heartbeat = 0.0
        self._max_heartbeat_gap = 0.0
        self._heartbeat_gaps: deque[float] = deque(maxlen=16)
        self._op_start = 0.0
        self._closed = False
        self.vehicle = VehicleInfo(0, 0, MavType.GENERIC, MavAutopilot.INVALID)
        #: the MISSION_TYPE the mission protocol messages carry (0 mission, 1 fence, 2 rally)
        self._mission_type = MavMissionType.MISSION

    # ------------------------------------------------------------------ connection

    @classmethod
    def connect(
        cls,
        connection: str | Endpoint,
        *,
        baud: int | None = None,
        timing: ProtocolTiming | None = None,
        target_system: int | None = None,
        source_system: int = 255,
        source_component: int = 190,
    ) -> PymavlinkClient:
        """Open ``connection`` and wait for an autopilot's HEARTBEAT (``timing`` says how long)."""
        endpoint = (
            parse_connection(connection, baud=baud) if isinstance(connection, str) else connection
        )
        transport = open_transport(endpoint)
        client = cls(
            transport,
            name=str(endpoint),
            timing=timing,
            source_system=source_system,
            source_component=source_component,
        )
        try:
            client._wait_for_autopilot(target_system)
        except BaseException:
            client.close()
            raise
        return client

    def _wait_for_autopilot(self, target_system: int | None) -> None:
        deadline = time.monotonic() + self.timing.heartbeat_timeout_s
        while time.monotonic() < deadline:
            msg = self._next(_POLL_S, any_source=True)
            if msg is None or msg.get_type() != "HEARTBEAT":
                continue
            if msg.autopilot == MavAutopilot.INVALID or msg.type == MavType.GCS:
                continue  # another GCS, a radio, a camera...
            if target_system is not None and msg.get_srcSystem() != target_system:
                continue
            self.vehicle = VehicleInfo(
                msg.get_srcSystem(), msg.get_srcComponent(), int(msg.type), int(msg.autopilot)
            )
            self._last_vehicle_heartbeat = time.monotonic()
            return
        raise LinkError(
            f"no autopilot heartbeat on {self._name} within {self.timing.heartbeat_timeout_s:g} s;"
            " check the connection string (udpin listens, udpout sends), that the vehicle is on,"
            " and the baud rate"
        )

    def close(self) -> None:
        """Close the transport; idempotent."""
        if not self._closed:
            self._closed = True
            self._transport.close()

    def __enter__(self) -> PymavlinkClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ message pump

    def _send(self, msg: Any) -> None:
        self._mav.send(msg)

    def _gcs_heartbeat(self, now: float) -> None:
        if now - self._last_gcs_heartbeat >= self.timing.gcs_heartbeat_s:
            self._last_gcs_heartbeat = now
            self._send(
                mavlink2.MAVLink_heartbeat_message(
                    MavType.GCS, MavAutopilot.INVALID, 0, 0, mavlink2.MAV_STATE_ACTIVE, 3
                )
            )

    def _next(self, timeout_s: float, *, any_source: bool = False) -> Any | None:
        """The next message from the vehicle, or None after ``timeout_s`` without one."""
        if self._closed:
            raise LinkError(f"{self._name}: the connection is closed")
        end = time.monotonic() + timeout_s
        while True:
            now = time.monotonic()
            self._gcs_heartbeat(now)
            while self._inbox:
                msg = self._inbox.popleft()
                if any_source or self._from_vehicle(msg):
                    return msg
            if now >= end:
                return None
            data = self._transport.recv(min(end - now, self.timing.gcs_heartbeat_s))
            if data:
                self._ingest(data)

    def _ingest(self, data: bytes) -> None:
        try:
            msgs = self._mav.parse_buffer(data) or []
        except mavlink2.MAVError:
            return  # a corrupt frame is a lost frame; the protocol's retries cover it
        now = time.monotonic()
        for msg in msgs:
            kind = msg.get_type()
            if kind == "BAD_DATA":
                continue
            if self._from_vehicle(msg):
                if kind == "HEARTBEAT":
                    if self._last_vehicle_heartbeat:
                        gap = now - self._last_vehicle_heartbeat
                        self._max_heartbeat_gap = max(self._max_heartbeat_gap, gap)
                        self._heartbeat_gaps.append(gap)
                    self._last_vehicle_heartbeat = now
                elif kind == "STATUSTEXT":
                    self._statustexts.append((now, str(msg.text).rstrip("\x00")))
            self._inbox.append(msg)

    def _from_vehicle(self, msg: Any) -> bool:
        return (
            msg.get_srcSystem() == self.vehicle.system_id
            and msg.get_srcComponent() == self.vehicle.component_id
        )

    def _for_us(self, msg: Any) -> bool:
        target = getattr(msg, "target_system", 0)
        return target in (0, self._mav.srcSystem) and (
            getattr(msg, "mission_type", 0) == self._mission_type
        )

    def _drain(self) -> None:
        """Forget queued messages, so an old ACK cannot answer a new request."""
        while self._next(0.0) is not None:
            pass

    def _settle(self) -> None:
        """Let late and duplicated answers arrive and drop them, before asking again."""
        end = time.monotonic() + min(0.1, self.timing.retry_s / 4)
        while time.monotonic() < end:
            self._next(_POLL_S)

    def _texts_since(self, t0: float) -> list[str]:
        return [text for t, text in self._statustexts if t >= t0]

    def _linger_for_text(self, t0: float) -> list[str]:
        """ArduPilot sends the STATUSTEXT explaining a NACK just after it; wait briefly for it."""
        end = time.monotonic() + self.timing.statustext_linger_s
        while time.monotonic() < end and not self._texts_since(t0):
            self._next(_POLL_S)
        return self._texts_since(t0)

    # ------------------------------------------------------------------ messages out

    def _item_int(self, item: MissionItem) -> Any:
        frame = INT_FRAME_OF.get(item.frame, item.frame)
        xi, yi = encode_xy(frame, item.x, item.y)
        v = self.vehicle
        return mavlink2.MAVLink_mission_item_int_message(
            v.system_id,
            v.component_id,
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
            self._mission_type,
        )

    # ------------------------------------------------------------------ operations

    def upload(
        self,
        mission: Mission,
        *,
        timeout_s: float = 120.0,
        progress: Progress | None = None,
        verify: bool = True,
        check_vehicle: bool = True,
    ) -> UploadReport:
        """Send ``mission`` (MISSION_COUNT, then each item as asked), then read back and compare.

        Raises UploadTimeout (silence; the message names the last item acknowledged),
        VehicleRejected (a non-accepted MISSION_ACK, with the vehicle's STATUSTEXT) or
        VerificationFailed (the read-back differs; its ``report`` lists how).
        """
        if check_vehicle:
            check_vehicle_type(mission, self.vehicle, self._name)
        t0 = time.monotonic()
        deadline = t0 + timeout_s
        self._drain()
        self._max_heartbeat_gap = 0.0
        self._op_start = t0
        up = self._transfer(mission.items, deadline, timeout_s, progress)
        n = up.n
        if not verify and up.ack == "none":
            raise UploadTimeout(
                f"the vehicle on {self._name} never confirmed the mission (its MISSION_ACK was "
                "lost) and --no-verify skips the read-back that would; upload again with it"
            )
        if progress is not None:
            progress("upload", n, n)
        report = self._transfer_report(up, t0)
        if not verify:
            return report
        t1 = time.monotonic()
        got = self._download_items(max(1.0, deadline - t1), progress)
        return read_back_report(
            report,
            mission.items,
            got,
            self.vehicle,
            where=self._name,
            verify_s=time.monotonic() - t1,
            statustexts=tuple(self._texts_since(t0)),
        )

    def _transfer_report(self, up: _Transfer, t0: float) -> UploadReport:
        """What the transfer did, before any read-back."""
        return UploadReport(
            backend=self.backend,
            items=up.n,
            ack=up.ack,
            transfer_s=time.monotonic() - t0,
            verify_s=0.0,
            verified=False,
            retransmissions=up.retransmissions,
            count_resends=up.count_sends - 1,
            statustexts=tuple(self._texts_since(t0)),
        )

    def _transfer(
        self,
        items: Sequence[MissionItem],
        deadline: float,
        timeout_s: float,
        progress: Progress | None,
    ) -> _Transfer:
        """MISSION_COUNT, then every item the vehicle asks for, until its final MISSION_ACK."""
        v = self.vehicle
        up = _Transfer(
            items=items,
            count_msg=mavlink2.MAVLink_mission_count_message(
                v.system_id, v.component_id, len(items), self._mission_type
            ),
            t0=time.monotonic(),
        )
        self._send(up.count_msg)
        up.last_count = up.last_activity = time.monotonic()
        while not up.done:
            if time.monotonic() > deadline:
                raise UploadTimeout(
                    f"upload to {self._name} did not finish within {timeout_s:g} s: "
                    f"{self._acked_text(up.highest, up.n)}. {self._reboot_hint()}"
                )
            msg = self._next(_POLL_S)
            if msg is None:
                self._on_silence(up, time.monotonic())
            elif msg.get_type() in ("MISSION_REQUEST", "MISSION_REQUEST_INT") and self._for_us(msg):
                self._on_request(up, msg, progress)
            elif msg.get_type() == "MISSION_ACK" and self._for_us(msg):
                self._on_ack(up, msg)
        return up

    def _on_silence(self, up: _Transfer, now: float) -> None:
        """Resend what the protocol resends on silence, or give up naming how far it got."""
        timing = self.timing
        if not up.started:
            if now - up.last_count < timing.retry_s:
                return
            if up.count_sends >= timing.retries:
                raise UploadTimeout(
                    f"the vehicle on {self._name} did not answer MISSION_COUNT "
                    f"({up.count_sends} tries, {timing.retry_s:g} s apart); nothing "
                    "was uploaded. Check the link and that no other GCS is uploading"
                )
            self._send(up.count_msg)
            up.count_sends, up.last_count = up.count_sends + 1, now
        elif up.final_sent is not None:
            if now - up.final_sent < timing.retry_s:
                return
            if up.final_resends >= timing.retries:
                raise UploadTimeout(
                    f"no MISSION_ACK from the vehicle on {self._name} after the last "
                    f"item ({up.final_resends} resends). {self._reboot_hint()}"
                )
            self._send(self._item_int(up.items[up.n - 1]))
            up.final_resends, up.final_sent = up.final_resends + 1, now
            up.retransmissions += 1
        elif now - up.last_activity >= timing.idle_timeout_s:
            raise UploadTimeout(
                f"the vehicle on {self._name} stopped requesting items for "
                f"{timing.idle_timeout_s:g} s: {self._acked_text(up.highest, up.n)}. "
                f"{self._reboot_hint()} The mission on the vehicle is incomplete; "
                "upload again"
            )

    def _on_request(self, up: _Transfer, msg: Any, progress: Progress | None) -> None:
        """Send the item asked for (a re-request is a retransmission)."""
        seq = int(msg.seq)
        if not 0 <= seq < up.n:
            return
        now = time.monotonic()
        up.started, up.last_activity = True, now
        if up.sent[seq]:
            up.retransmissions += 1
        up.highest = max(up.highest, seq)
        self._send(self._item_int(up.items[seq]))
        up.sent[seq] += 1
        if progress is not None:
            progress("upload", seq, up.n)
        if seq == up.n - 1:
            up.final_sent, up.final_resends = now, 0

    def _on_ack(self, up: _Transfer, msg: Any) -> None:
        """The vehicle's MISSION_ACK: the end of the transfer, a stale one, or a refusal."""
        result = int(msg.type)
        if result == MavMissionResult.MAV_MISSION_ACCEPTED:
            if up.n == 0 or up.highest == up.n - 1:
                up.ack, up.done = mission_result_name(result), True
            return  # otherwise a stale ACCEPTED from an earlier exchange
        if result == MavMissionResult.MAV_MISSION_INVALID_SEQUENCE:
            return  # a duplicate item arrived late; the vehicle re-requests
        if result == MavMissionResult.MAV_MISSION_ERROR and up.final_sent is not None:
            # Once the last item is out, ERROR is what ArduPilot says to any item that
            # arrives after the transfer closed (a resend, or an answer to a late duplicate
            # request): its ACCEPTED was lost. Or the last item failed; the read-back tells.
            up.done = True
            return
        texts = self._linger_for_text(up.t0)
        said = f": {'; '.join(texts)}" if texts else ""
        what = self._mission_type.label
        remedy = _no_space_remedy(result, texts)
        room = _stated_capacity(texts)
        if self._mission_type == MavMissionType.FENCE and room:
            kb = sd_fence_kb_for(up.items)
            remedy = (
                f". This vehicle stores {room} fence points: give it a {kb} KB fence file on "
                f"its microSD card (BRD_SD_FENCE {kb}, then a reboot; fence.param says so for "
                f"a plan made with --fence-sd-kb), or re-plan with --fence-points {room}"
            )
        elif self._mission_type == MavMissionType.RALLY and room:
            remedy = (
                f". This vehicle stores {room} rally points: re-plan with --rally-points {room}"
            )
        raise VehicleRejected(
            f"the vehicle refused the {what} with {mission_result_name(result)}{said} "
            f"({self._acked_text(up.highest, up.n)}; {up.n} items offered)" + remedy,
            mission_result_name(result),
            _stated_capacity(texts),
        )

    def _acked_text(self, highest: int, n: int) -> str:
        if highest < 0:
            return f"no item acknowledged (0 of {n})"
        return f"{highest} of {n} items acknowledged (last acknowledged item {highest - 1})"

    def _reboot_hint(self) -> str:
        """Why the vehicle may have gone quiet: a heartbeat gap or a boot banner says reboot."""
        banners = [t for t in self._texts_since(self._op_start) if _BOOT_BANNER.match(t)]
        if banners:
            return f"The vehicle rebooted during the transfer (it announced {banners[-1]!r})."
        gaps = sorted(self._heartbeat_gaps)
        typical = gaps[len(gaps) // 2] if gaps else 1.0
        gap = max(self._max_heartbeat_gap, time.monotonic() - self._last_vehicle_heartbeat)
        if gap > max(3.0 * typical, 0.3):
            return f"Its heartbeat stopped for {gap:.1f} s: the vehicle may have rebooted."
        return "Its heartbeat kept coming: the link is lossy or the vehicle is busy."

    def download(self, *, timeout_s: float = 120.0, progress: Progress | None = None) -> Mission:
        """The vehicle's mission; item 0 is its home, as ArduPilot reports it."""
        items = self._download_items(timeout_s, progress)
        home = items[0] if items else MissionItem(0, 0, 16)
        return Mission(
            items=tuple(items),
            vehicle=vehicle_name_for_mav_type(self.vehicle.mav_type),
            home_lat_deg=home.x if home.is_global else 0.0,
            home_lon_deg=home.y if home.is_global else 0.0,
            home_alt_m=home.z,
        )

    def _download_items(self, timeout_s: float, progress: Progress | None) -> list[MissionItem]:
        timing = self.timing
        deadline = time.monotonic() + timeout_s
        v = self.vehicle
        self._drain()
        t0 = time.monotonic()
        request_list = mavlink2.MAVLink_mission_request_list_message(
            v.system_id, v.component_id, self._mission_type
        )
        count = self._request(
            request_list,
            lambda m: m.get_type() == "MISSION_COUNT" and self._for_us(m),
            what="MISSION_REQUEST_LIST",
            deadline=deadline,
            t0=t0,
            # ArduPilot refuses a download only while it receives an upload.
            refusals=frozenset(
                {MavMissionResult.MAV_MISSION_DENIED, MavMissionResult.MAV_MISSION_UNSUPPORTED}
            ),
            # Reading back is harmless to repeat: keep asking until the idle limit.
            attempts=max(timing.retries, math.ceil(timing.idle_timeout_s / timing.retry_s)),
        ).count
        items: list[MissionItem] = []
        refused: tuple[int, int] | None = None
        last_progress = time.monotonic()
        while len(items) < count:
            seq = len(items)
            req = mavlink2.MAVLink_mission_request_int_message(
                v.system_id, v.component_id, seq, self._mission_type
            )
            self._send(req)
            sent_at = time.monotonic()
            while True:
                now = time.monotonic()
                if now > deadline or now - last_progress > timing.idle_timeout_s:
                    raise UploadTimeout(
                        f"reading the mission back from {self._name} stalled at item {seq} of "
                        f"{count} (no answer for {now - last_progress:.1f} s)"
                    )
                if now - sent_at >= timing.item_retry_s:
                    break  # re-request
                msg = self._next(min(_POLL_S, timing.item_retry_s))
                if msg is None:
                    continue
                kind = msg.get_type()
                if kind in ("MISSION_ITEM_INT", "MISSION_ITEM") and self._for_us(msg):
                    if int(msg.seq) != seq:
                        continue  # an answer to an earlier, repeated request
                    items.append(_item_from_msg(msg, kind == "MISSION_ITEM_INT"))
                    last_progress = time.monotonic()
                    if progress is not None:
                        progress("download", len(items), count)
                    break
                if kind == "MISSION_ACK" and self._for_us(msg):
                    result = int(msg.type)
                    if result == MavMissionResult.MAV_MISSION_ACCEPTED:
                        continue
                    if refused != (seq, result):
                        refused = (seq, result)  # maybe late; a real refusal repeats
                        self._settle()
                        break
                    texts = self._linger_for_text(t0)
                    said = f": {'; '.join(texts)}" if texts else ""
                    raise VehicleRejected(
                        f"the vehicle refused to send item {seq} of {count} with "
                        f"{mission_result_name(result)}{said}",
                        mission_result_name(result),
                    )
        self._send(
            mavlink2.MAVLink_mission_ack_message(
                v.system_id,
                v.component_id,
                MavMissionResult.MAV_MISSION_ACCEPTED,
                self._mission_type,
            )
        )
        return items

    @contextlib.contextmanager
    def _of_type(self, mission_type: int) -> Iterator[None]:
        """The mission protocol for a fence (1) or rally points (2) instead of the mission."""
        before, self._mission_type = self._mission_type, MavMissionType(mission_type)
        try:
            yield
        finally:
            self._mission_type = before

    def upload_items(
        self,
        items: Sequence[MissionItem],
        mission_type: int,
        *,
        timeout_s: float = 60.0,
        progress: Progress | None = None,
        verify: bool = True,
    ) -> UploadReport:
        """Send a fence's or rally's items (numbered from 0) and verify them by read-back."""
        with self._of_type(mission_type):
            t0 = time.monotonic()
            deadline = t0 + timeout_s
            self._drain()
            self._op_start = t0
            up = self._transfer(items, deadline, timeout_s, progress)
            if up.ack == "none":  # ERROR after the last item: a refusal of the whole, or late
                refused = [t for t in self._linger_for_text(t0) if t.startswith("Fence")]
                if refused:
                    raise VehicleRejected(
                        f"the vehicle refused the fence: {'; '.join(refused)} ({up.n} items "
                        "offered); its fence is unchanged",
                        "MAV_MISSION_ERROR",
                    )
            report = self._transfer_report(up, t0)
            if not verify:
                return report
            t1 = time.monotonic()
            got = self._download_items(max(1.0, deadline - t1), progress)
            return kept_read_back_report(
                report,
                items,
                got,
                mission_type,
                where=self._name,
                verify_s=time.monotonic() - t1,
            )

    def download_items(self, mission_type: int, *, timeout_s: float = 60.0) -> list[MissionItem]:
        """The vehicle's fence (1) or rally points (2), numbered from 0."""
        with self._of_type(mission_type):
            return self._download_items(timeout_s, None)

    def clear(self, *, timeout_s: float = 15.0, mission_type: int = 0) -> None:
        """Delete the vehicle's mission, fence (1), rally points (2) or all (255)
        (MISSION_CLEAR_ALL, answered by MISSION_ACK)."""
        with self._of_type(mission_type):
            self._clear(timeout_s)

    def _clear(self, timeout_s: float) -> None:
        v = self.vehicle
        self._drain()
        t0 = time.monotonic()
        self._request(
            mavlink2.MAVLink_mission_clear_all_message(
                v.system_id, v.component_id, self._mission_type
            ),
            lambda m: (
                m.get_type() == "MISSION_ACK"
                and self._for_us(m)
                and int(m.type) == MavMissionResult.MAV_MISSION_ACCEPTED
            ),
            what="MISSION_CLEAR_ALL",
            deadline=t0 + timeout_s,
            t0=t0,
        )

    def _request(
        self,
        request: Any,
        answered: Callable[[Any], bool],
        *,
        what: str,
        deadline: float,
        t0: float,
        refusals: frozenset[int] | None = None,
        attempts: int | None = None,
    ) -> Any:
        """Send ``request`` until a message satisfying ``answered`` arrives (spec retries).

        A refusing MISSION_ACK counts only when the vehicle repeats it to the resent request:
        a single one may be a late answer to something else (ArduPilot acks a duplicated last
        item with ERROR after the upload it belonged to has ended).
        """
        timing = self.timing
        refused: int | None = None
        tries, limit = 0, attempts or timing.retries
        while tries < limit and time.monotonic() < deadline:
            tries += 1
            self._send(request)
            end = min(deadline, time.monotonic() + timing.retry_s)
            while time.monotonic() < end:
                msg = self._next(_POLL_S)
                if msg is None:
                    continue
                if answered(msg):
                    return msg
                if msg.get_type() != "MISSION_ACK" or not self._for_us(msg):
                    continue
                result = int(msg.type)
                if result == MavMissionResult.MAV_MISSION_ACCEPTED:
                    continue
                if refusals is not None and result not in refusals:
                    continue  # not an answer this request can get: a late one to another
                if result == refused:
                    texts = self._linger_for_text(t0)
                    said = f": {'; '.join(texts)}" if texts else ""
                    name = mission_result_name(result)
                    raise VehicleRejected(f"the vehicle answered {what} with {name}{said}", name)
                refused = result
                self._settle()
                break  # ask again; a real refusal will repeat
        raise UploadTimeout(
            f"the vehicle on {self._name} did not answer {what} "
            f"({tries} tries, {timing.retry_s:g} s apart)"
        )

    # ------------------------------------------------------------------ flying (flown/fly.py)

    def command(
        self, command: int, params: Sequence[float] = (), *, timeout_s: float | None = None
    ) -> int:
        """Send COMMAND_LONG until its COMMAND_ACK arrives; return the MAV_RESULT.

        Resent every ``retry_s`` (confirmation counting up, as the command protocol asks) up to
        ``retries`` times; IN_PROGRESS answers keep the wait open. Telemetry that arrives in
        the meantime is kept for :meth:`poll_telemetry`. Raises LinkError on silence.
        """
        p = [float(v) for v in params][:7]
        p += [0.0] * (7 - len(p))
        timing = self.timing
        v = self.vehicle
        deadline = time.monotonic() + (
            timeout_s if timeout_s is not None else timing.retry_s * timing.retries
        )
        confirmation = 0
        while time.monotonic() < deadline:
            self._send(
                mavlink2.MAVLink_command_long_message(
                    v.system_id, v.component_id, command, min(confirmation, 255), *p
                )
            )
            confirmation += 1
            end = min(deadline, time.monotonic() + timing.retry_s)
            while time.monotonic() < end:
                msg = self._next(_POLL_S)
                if msg is None:
                    continue
                if msg.get_type() == "COMMAND_ACK" and int(msg.command) == command:
                    if getattr(msg, "target_system", 0) not in (0, self._mav.srcSystem):
                        continue
                    if int(msg.result) == mavlink2.MAV_RESULT_IN_PROGRESS:
                        end = min(deadline, time.monotonic() + timing.retry_s)
                        continue
                    return int(msg.result)
                event = _telemetry_from(msg)
                if event is not None:
                    self._telemetry.append(event)
        raise LinkError(
            f"the vehicle on {self._name} did not acknowledge command {command} "
            f"({confirmation} tries, {timing.retry_s:g} s apart)"
        )

    def read_param(self, name: str) -> float | None:
        """The vehicle's value of parameter ``name`` (PARAM_REQUEST_READ), None if unanswered.

        ArduPilot does not answer a name it does not have, so silence after the retries is
        "no such parameter (or no parameters on this link)".
        """
        return self._param_exchange(
            name,
            mavlink2.MAVLink_param_request_read_message(
                self.vehicle.system_id, self.vehicle.component_id, name.encode(), -1
            ),
        )

    def set_param(self, name: str, value: float) -> float | None:
        """Set ``name`` (PARAM_SET); the value the vehicle echoes back, None if unanswered."""
        return self._param_exchange(
            name,
            mavlink2.MAVLink_param_set_message(
                self.vehicle.system_id,
                self.vehicle.component_id,
                name.encode(),
                float(value),
                mavlink2.MAV_PARAM_TYPE_REAL32,
            ),
        )

    def _param_exchange(self, name: str, request: Any) -> float | None:
        def answered(msg: Any) -> bool:
            return msg.get_type() == "PARAM_VALUE" and _param_name(msg.param_id) == name

        self._drain()
        now = time.monotonic()
        try:
            msg = self._request(
                request,
                answered,
                what=f"the request for parameter {name}",
                deadline=now + self.timing.retry_s * self.timing.retries,
                t0=now,
            )
        except UploadTimeout:
            return None
        return float(msg.param_value)

    def poll_telemetry(self, timeout_s: float) -> Telemetry | None:
        """The next telemetry event from the vehicle, or None after ``timeout_s`` of none."""
        if self._telemetry:
            return self._telemetry.popleft()
        end = time.monotonic() + timeout_s
        while True:
            msg = self._next(max(0.0, min(_POLL_S, end - time.monotonic())))
            if msg is not None:
                event = _telemetry_from(msg)
                if event is not None:
                    return event
            if time.monotonic() >= end:
                return None


def sd_fence_kb_for(items: Sequence[MissionItem]) -> int:
    """The BRD_SD_FENCE (KB) whose microSD file holds these fence items, as AC_PolyFence_loader
    stores them."""
    try:
        need = fence_from_items(items).storage_bytes
    except ValueError:  # not a fence ArduPilot would take; its count is all there is
        need = 8 * len(items)
    return sd_fence_kb_holding(need)


# MissionItemProtocol::handle_mission_count: NO_SPACE comes with "Only %u items are supported".
_CAPACITY_TEXT = re.compile(r"Only (\d+) items are supported")


def _stated_capacity(texts: Sequence[str]) -> int | None:
    """How many items the vehicle said it stores (its NO_SPACE STATUSTEXT), if it said."""
    for text in reversed(texts):
        found = _CAPACITY_TEXT.search(text)
        if found:
            return int(found.group(1))
    return None


def _no_space_remedy(result: int, texts: Sequence[str]) -> str:
    if result != MavMissionResult.MAV_MISSION_NO_SPACE:
        return ""
    room = _stated_capacity(texts)
    if room is None:
        return ". Re-plan with fewer items (--max-items N: the survey is flown as more sorties)"
    if room == 0:
        return ". The vehicle is still starting up (0 items while it initialises); try again"
    return (
        f". This vehicle stores {room} items, home included; re-plan with --max-items {room} "
        "(the survey is flown as sorties within it)"
    )


def _param_name(raw: Any) -> str:
    text = raw.decode(errors="replace") if isinstance(raw, bytes) else str(raw)
    return text.rstrip("\x00")


def _telemetry_from(msg: Any) -> Telemetry | None:
    """Our value for a telemetry message, None for anything else."""
    kind = msg.get_type()
    if kind == "GLOBAL_POSITION_INT":
        hdg = int(msg.hdg)
        return Position(
            time_s=int(msg.time_boot_ms) / 1000.0,
            lat_deg=int(msg.lat) / 1e7,
            lon_deg=int(msg.lon) / 1e7,
            alt_rel_m=int(msg.relative_alt) / 1000.0,
            heading_deg=None if hdg == 65535 else hdg / 100.0,
            north_m_s=int(msg.vx) / 100.0,
            east_m_s=int(msg.vy) / 100.0,
        )
    if kind == "MISSION_CURRENT":
        state = getattr(msg, "mission_state", 0)
        return MissionCurrent(int(msg.seq), int(state) if state else None)
    if kind == "MISSION_ITEM_REACHED":
        return ItemReached(int(msg.seq))
    if kind == "HEARTBEAT":
        armed = bool(int(msg.base_mode) & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED)
        return VehicleState(armed, int(msg.custom_mode), int(msg.system_status))
    if kind == "STATUSTEXT":
        return StatusText(int(msg.severity), str(msg.text).rstrip("\x00"))
    return None


def _item_from_msg(msg: Any, is_int: bool) -> MissionItem:
    """A MissionItem from MISSION_ITEM_INT (x/y integers) or MISSION_ITEM (x/y floats)."""
    frame = NON_INT_FRAME_OF.get(int(msg.frame), int(msg.frame))
    if is_int:
        x, y = decode_xy(frame, int(msg.x), int(msg.y))
    else:
        x, y = float(msg.x), float(msg.y)
    return item_from_wire(msg, frame, x, y)


def connect(
    connection: str | Endpoint,
    *,
    baud: int | None = None,
    timing: ProtocolTiming | None = None,
    target_system: int | None = None,
) -> PymavlinkClient:
    """Open a pymavlink-backed client (see :meth:`PymavlinkClient.connect`)."""
    return PymavlinkClient.connect(
        connection, baud=baud, timing=timing, target_system=target_system
    )
