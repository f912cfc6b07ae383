"""A mock ArduPilot autopilot: a real MAVLink 2 endpoint on loopback UDP and TCP, for tests.

It sends HEARTBEATs as an ArduRover boat or an ArduPlane and answers the vehicle side of the
mission protocol the way ArduPilot's ``MissionItemProtocol`` and ``AP_Mission`` do:

* MISSION_COUNT over the item limit: MISSION_ACK NO_SPACE and STATUSTEXT "Only N items are
  supported"; otherwise the stored mission is truncated to the count and items are requested
  one by one with the legacy MISSION_REQUEST (MISSION_REQUEST_INT as an option);
* a silent GCS is re-requested after ``rerequest_s`` (ArduPilot: 1 s) and given up on after
  ``upload_timeout_s`` (8 s: STATUSTEXT "Mission upload timeout", ack OPERATION_CANCELLED);
* an item out of sequence gets an INVALID_SEQUENCE ack and the transfer goes on; an item that
  cannot be stored (unknown command, bad frame, NaN, bad lat/lon) ends it with that error;
  an item when no upload is running gets an ERROR ack;
* items are stored as ArduPilot stores them (lat/lon as 1e-7 degree integers, altitude as
  centimetres truncated, command params packed into ArduPilot's small fields, Rover and Plane
  differently) and read back from that storage, item 0 being the vehicle's home; checked item
  by item against real ArduRover and ArduPlane read-backs (tests/link/test_sitl_records.py);
* a few parameters (``sim.mock_params``), read and set with PARAM_REQUEST_READ/PARAM_SET;
* the fence and rally points (MISSION_TYPE 1 and 2) kept and read back as ArduPilot does
  (``sim.mock_safety_storage``), written only once the whole upload has arrived;
* start-up as SITL does it (``MockTiming.boot_s``): initialising heartbeats, and NO_SPACE
  "Only 0 items are supported" to an upload meanwhile.

Faults can be injected: packet drop each way, duplication, delay and jitter, reordering, and a
reboot in the middle of an upload. With ``flight=FlightSim(...)`` it also flies: it accepts ARM,
mode AUTO and MISSION_START, flies the stored mission with the simulated vehicle and streams
GLOBAL_POSITION_INT, MISSION_CURRENT and MISSION_ITEM_REACHED (see ``sim.mock_flight``).
Use it as a context manager (it runs in a thread on OS-chosen ports) or from the command line:
``python -m mission_planner.sim.mock_autopilot --port 14550 --vehicle boat --drop 0.2``
(``--fly --speedup 50`` to fly).
"""

from __future__ import annotations

import heapq
import itertools
import random
import selectors
import socket
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission_planner.mission.geofence import fence_storage_size
from mission_planner.mission.mavlink_enums import (
    ArduMode,
    MavAutopilot,
    MavCmd,
    MavFrame,
    MavMissionResult,
    MavMissionType,
    MavType,
)
from mission_planner.mission.types import MissionItem
from mission_planner.sim.mock_flight import FlightSim, MockFlight
from mission_planner.sim.mock_params import MockParams
from mission_planner.sim.mock_safety_storage import (
    FENCE_TYPE,
    RALLY_TYPE,
    capacity,
    fence_refusal,
    store_fence_item,
    store_rally_item,
)
from mission_planner.sim.mock_storage import (
    STORED_GLOBAL_FRAMES,
    e7,
    legacy_xy,
    store_item,
    stored_alt_m,
)

__all__ = ["VEHICLES", "Faults", "FlightSim", "MockAutopilot", "MockTiming"]

_R = MavMissionResult
VEHICLES = {  # name: (MAV_TYPE, firmware)
    "boat": (MavType.SURFACE_BOAT, "ArduRover"),
    "plane": (MavType.FIXED_WING, "ArduPlane"),
}


@dataclass(frozen=True)
class Faults:
    """What goes wrong on the link. Rates are probabilities per packet, times in seconds."""

    drop_in: float = 0.0
    drop_out: float = 0.0
    duplicate: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    reorder: float = 0.0
    reboot_after_items: int | None = None
    reboot_s: float = 1.0

    @classmethod
    def lossy(cls, rate: float, **more: Any) -> Faults:
        """Drop ``rate`` of the packets each way."""
        return cls(drop_in=rate, drop_out=rate, **more)


@dataclass(frozen=True)
class MockTiming:
    """Vehicle-side timers (ArduPilot's defaults); shorten them to make tests fast."""

    rerequest_s: float = 1.0
    upload_timeout_s: float = 8.0
    heartbeat_s: float = 1.0
    # Start-up, as ArduPilot SITL was recorded doing (../shared/sitl_records, issue 20): for
    # this long after start the heartbeat says system_status CALIBRATING and custom mode 16
    # (INITIALISING), and MISSION_COUNT gets NO_SPACE "Only 0 items are supported".
    boot_s: float = 0.0


@dataclass
class _Stats:
    packets_in: int = 0
    packets_out: int = 0
    dropped_in: int = 0
    dropped_out: int = 0
    duplicated: int = 0
    reordered: int = 0
    requests: int = 0
    rerequests: int = 0
    items_stored: int = 0
    uploads_started: int = 0
    uploads_accepted: int = 0
    uploads_failed: int = 0
    reboots: int = 0
    counts_received: int = 0


@dataclass
class _Link:
    """One GCS connection: a UDP peer address or a TCP socket, with its own parser."""

    name: str
    parser: Any
    udp_addr: tuple | None = None
    sock: socket.socket | None = None
    held: bytes | None = None
    held_at: float = 0.0


@dataclass
class _Upload:
    link: _Link
    sysid: int
    compid: int
    request_i: int
    request_last: int
    last_receive: float
    last_request: float
    warned_item: bool = False
    mission_type: int = MavMissionType.MISSION
    #: a fence's or rally's items, written only once the last has arrived
    pending: list[MissionItem] = field(default_factory=list)


class MockAutopilot:
    """An ArduPilot-like vehicle on loopback; see the module docstring for what it does."""

    def __init__(
        self,
        vehicle: str = "boat",
        *,
        host: str = "127.0.0.1",
        udp_port: int | None = 0,
        tcp_port: int | None = 0,
        udp_out: tuple[str, int] | None = None,
        max_items: int = 655,
        request_int: bool = False,
        home: tuple[float, float, float] = (45.0, 10.0, 200.0),
        system_id: int = 1,
        component_id: int = 1,
        faults: Faults | None = None,
        timing: MockTiming | None = None,
        seed: int = 0,
        flight: FlightSim | None = None,
        params: Mapping[str, float] | None = None,
    ) -> None:
        if vehicle not in VEHICLES:
            raise ValueError(f"vehicle must be one of {sorted(VEHICLES)}, got {vehicle!r}")
        self.vehicle = vehicle
        self.mav_type, self.firmware = VEHICLES[vehicle]
        self.max_items = max_items
        self.request_int = request_int
        self.home = home
        self.faults = faults or Faults()
        self.timing = timing or MockTiming()
        self.stats = _Stats()
        self._rng = random.Random(seed)
        self._mav = mavlink2.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self._sel = selectors.DefaultSelector()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._links: dict[Any, _Link] = {}
        self._queue: list[tuple[float, int, _Link | None, bytes]] = []
        self._tie = itertools.count()
        self._storage: list[MissionItem] = [self._home_item()]
        #: the fence and the rally points (MISSION_TYPE 1 and 2), numbered from 0
        self._kept: dict[int, list[MissionItem]] = {FENCE_TYPE: [], RALLY_TYPE: []}
        self._upload: _Upload | None = None
        self._rebooting_until = 0.0
        self._reboot_armed = self.faults.reboot_after_items is not None
        self._last_heartbeat = -1e9
        self._booted_at = time.monotonic() + self.timing.boot_s
        self.params = MockParams(vehicle, params)
        self._fence_bytes = self._fence_storage()
        self._flight = (
            MockFlight(vehicle, home, flight, self.params) if flight is not None else None
        )
        self._udp: socket.socket | None = None
        self._tcp: socket.socket | None = None
        if udp_port is not None:
            self._udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._udp.bind((host, udp_port))
            self._udp.setblocking(False)
            self._sel.register(self._udp, selectors.EVENT_READ, "udp")
            if udp_out is not None:
                self._link_for_udp(udp_out)
        if tcp_port is not None:
            self._tcp = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            self._tcp.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            self._tcp.bind((host, tcp_port))
            self._tcp.listen(4)
            self._tcp.setblocking(False)
            self._sel.register(self._tcp, selectors.EVENT_READ, "listen")
        self.host = host

    # ---------------------------------------------------------------- public API

    @property
    def udp_port(self) -> int:
        """The UDP port the mock listens on (OS-chosen when constructed with 0)."""
        if self._udp is None:
            raise RuntimeError("this mock has no UDP endpoint")
        return int(self._udp.getsockname()[1])

    @property
    def tcp_port(self) -> int:
        """The TCP port the mock accepts connections on."""
        if self._tcp is None:
            raise RuntimeError("this mock has no TCP endpoint")
        return int(self._tcp.getsockname()[1])

    @property
    def udp_connection(self) -> str:
        """What a GCS passes as ``--connection`` to reach the mock over UDP."""
        return f"udpout:{self.host}:{self.udp_port}"

    @property
    def tcp_connection(self) -> str:
        """What a GCS passes as ``--connection`` to reach the mock over TCP."""
        return f"tcp:{self.host}:{self.tcp_port}"

    def mission(self) -> tuple[MissionItem, ...]:
        """The stored mission as a GCS would read it back (item 0 is home)."""
        with self._lock:
            return (self._home_item(), *self._storage[1:])

    def fence(self) -> tuple[MissionItem, ...]:
        """The stored fence items, as a GCS would read them back."""
        with self._lock:
            return tuple(self._kept[FENCE_TYPE])

    def rally(self) -> tuple[MissionItem, ...]:
        """The stored rally points, as a GCS would read them back."""
        with self._lock:
            return tuple(self._kept[RALLY_TYPE])

    def set_faults(self, faults: Faults) -> None:
        """Change the injected faults while running (a reboot fault re-arms)."""
        with self._lock:
            self.faults = faults
            self._reboot_armed = faults.reboot_after_items is not None

    def start(self) -> MockAutopilot:
        """Serve in a background thread."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="mock-autopilot", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close every socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        for link in list(self._links.values()):
            if link.sock is not None:
                link.sock.close()
        for s in (self._udp, self._tcp):
            if s is not None:
                s.close()
        self._sel.close()

    def serve_forever(self) -> None:
        """Serve in the calling thread until interrupted."""
        self._run()

    def __enter__(self) -> MockAutopilot:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ---------------------------------------------------------------- event loop

    def _run(self) -> None:
        while not self._stop.is_set():
            now = time.monotonic()
            self._tick(now)
            wait = 0.005
            if self._queue:
                wait = max(0.0, min(wait, self._queue[0][0] - now))
            for key, _ in self._sel.select(timeout=wait):
                self._readable(key)

    def _tick(self, now: float) -> None:
        with self._lock:
            if self._rebooting_until and now >= self._rebooting_until:
                self._rebooting_until = 0.0
                self._broadcast_text(6, f"{self.firmware} V4.5.7 (mock)")
            if self._rebooting_until:
                return
            if now - self._last_heartbeat >= self.timing.heartbeat_s:
                self._last_heartbeat = now
                base, custom, status = (
                    self._flight.heartbeat_fields()
                    if self._flight is not None
                    else (mavlink2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 0, mavlink2.MAV_STATE_STANDBY)
                )
                if self.booting:
                    custom, status = ArduMode.INITIALISING, mavlink2.MAV_STATE_CALIBRATING
                hb = mavlink2.MAVLink_heartbeat_message(
                    self.mav_type, MavAutopilot.ARDUPILOTMEGA, base, custom, status, 3
                )
                self._broadcast(hb)
            if self._flight is not None:
                for msg in self._flight.tick(now):
                    self._broadcast(msg)
            self._update_upload(now)
            while self._queue and self._queue[0][0] <= now:
                _, _, link, data = heapq.heappop(self._queue)
                if link is not None:
                    self._write(link, data)
            for link in self._links.values():
                if link.held is not None and now - link.held_at > 0.05:
                    data, link.held = link.held, None
                    self._write(link, data)

    def _readable(self, key: selectors.SelectorKey) -> None:
        if key.data == "udp":
            assert self._udp is not None
            try:
                data, addr = self._udp.recvfrom(65535)
            except (BlockingIOError, ConnectionRefusedError):
                return
            self._received(self._link_for_udp(addr), data)
        elif key.data == "listen":
            assert self._tcp is not None
            try:
                sock, addr = self._tcp.accept()
            except BlockingIOError:
                return
            sock.setblocking(False)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            link = _Link(f"tcp:{addr[0]}:{addr[1]}", self._parser(), sock=sock)
            self._links[sock] = link
            self._sel.register(sock, selectors.EVENT_READ, "tcp")
        else:
            sock = key.fileobj
            link = self._links[sock]
            try:
                data = sock.recv(65535)  # type: ignore[union-attr]
            except BlockingIOError:
                return
            except OSError:
                data = b""
            if not data:
                self._sel.unregister(sock)
                del self._links[sock]
                sock.close()  # type: ignore[union-attr]
                return
            self._received(link, data)

    def _parser(self) -> Any:
        parser = mavlink2.MAVLink(None)
        parser.robust_parsing = True
        return parser

    def _link_for_udp(self, addr: tuple) -> _Link:
        link = self._links.get(addr)
        if link is None:
            link = _Link(f"udp:{addr[0]}:{addr[1]}", self._parser(), udp_addr=addr)
            self._links[addr] = link
            self._last_heartbeat = -1e9  # greet a new GCS now rather than at the next beat
        return link

    def _received(self, link: _Link, data: bytes) -> None:
        try:
            msgs = link.parser.parse_buffer(data) or []
        except mavlink2.MAVError:
            return
        with self._lock:
            for msg in msgs:
                if msg.get_type() == "BAD_DATA":
                    continue
                self.stats.packets_in += 1
                if self._rebooting_until:
                    continue
                if self._rng.random() < self.faults.drop_in:
                    self.stats.dropped_in += 1
                    continue
                self._handle(link, msg)

    # ---------------------------------------------------------------- sending, with faults

    def _pack(self, msg: Any) -> bytes:
        data = msg.pack(self._mav)
        self._mav.seq = (self._mav.seq + 1) % 256
        return bytes(data)

    def _broadcast(self, msg: Any) -> None:
        data = self._pack(msg)
        for link in list(self._links.values()):
            self._emit(link, data)

    def _broadcast_text(self, severity: int, text: str) -> None:
        self._broadcast(mavlink2.MAVLink_statustext_message(severity, text.encode()[:50]))

    def _reply(self, link: _Link, msg: Any) -> None:
        self._emit(link, self._pack(msg))

    def _emit(self, link: _Link, data: bytes) -> None:
        f = self.faults
        if self._rebooting_until:
            return
        if self._rng.random() < f.drop_out:
            self.stats.dropped_out += 1
            return
        copies = 2 if self._rng.random() < f.duplicate else 1
        self.stats.duplicated += copies - 1
        for _ in range(copies):
            delay = f.delay_s + (self._rng.random() * f.jitter_s if f.jitter_s else 0.0)
            if delay > 0:
                heapq.heappush(self._queue, (time.monotonic() + delay, next(self._tie), link, data))
            else:
                self._write(link, data)

    def _write(self, link: _Link, data: bytes) -> None:
        """Put bytes on the wire, holding one back now and then to reorder."""
        if self._rebooting_until:
            return
        if link.held is None and self._rng.random() < self.faults.reorder:
            link.held, link.held_at = data, time.monotonic()
            self.stats.reordered += 1
            return
        self._raw_write(link, data)
        if link.held is not None:
            held, link.held = link.held, None
            self._raw_write(link, held)

    def _raw_write(self, link: _Link, data: bytes) -> None:
        self.stats.packets_out += 1
        try:
            if link.udp_addr is not None and self._udp is not None:
                self._udp.sendto(data, link.udp_addr)
            elif link.sock is not None:
                link.sock.sendall(data)
        except OSError:
            pass  # the GCS went away; a real vehicle keeps talking into the void too

    # ---------------------------------------------------------------- mission protocol

    def _ack(self, link: _Link, msg: Any, result: int) -> None:
        self._reply(
            link,
            mavlink2.MAVLink_mission_ack_message(
                msg.get_srcSystem(), msg.get_srcComponent(), result, _type_of(msg)
            ),
        )

    @property
    def booting(self) -> bool:
        """Still initialising (``MockTiming.boot_s`` after start)."""
        return time.monotonic() < self._booted_at

    def _handle(self, link: _Link, msg: Any) -> None:
        kind = msg.get_type()
        if kind in ("PARAM_REQUEST_READ", "PARAM_SET"):
            if msg.target_system in (0, self._mav.srcSystem):
                answer = self.params.handle(msg)
                if answer is not None:
                    self._reply(link, answer)
            return
        if self._flight is not None and kind in ("COMMAND_LONG", "COMMAND_INT", "SET_MODE"):
            self._on_flight_command(link, msg)
            return
        mission_type = _type_of(msg)
        known = mission_type in (_MISSION, FENCE_TYPE, RALLY_TYPE)
        clear_all = kind == "MISSION_CLEAR_ALL" and mission_type == _TYPE_ALL
        if kind.startswith("MISSION_") and not (known or clear_all):
            self._ack(link, msg, _R.MAV_MISSION_UNSUPPORTED)
            return
        if kind == "MISSION_COUNT":
            self._on_count(link, msg)
        elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            self._on_item(link, msg, kind == "MISSION_ITEM_INT")
        elif kind == "MISSION_REQUEST_LIST":
            if self._upload is not None:
                self._ack(link, msg, _R.MAV_MISSION_DENIED)
                return
            self._reply(
                link,
                mavlink2.MAVLink_mission_count_message(
                    msg.get_srcSystem(),
                    msg.get_srcComponent(),
                    len(self._store(mission_type)),
                    mission_type,
                ),
            )
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            self._on_request(link, msg, kind == "MISSION_REQUEST_INT")
        elif kind == "MISSION_CLEAR_ALL":
            if self._upload is not None:
                self._ack(link, msg, _R.MAV_MISSION_ERROR)
                return
            if mission_type in (_MISSION, _TYPE_ALL):
                self._storage = [self._home_item()]
                self._mission_changed()
            for kept, items in self._kept.items():
                if mission_type in (kept, _TYPE_ALL):
                    items.clear()
            self._safety_changed()
            self._ack(link, msg, _R.MAV_MISSION_ACCEPTED)

    def _store(self, mission_type: int) -> list[MissionItem]:
        return self._storage if mission_type == _MISSION else self._kept[mission_type]

    def _safety_changed(self) -> None:
        if self._flight is not None:
            self._flight.safety_changed(
                tuple(self._kept[FENCE_TYPE]), tuple(self._kept[RALLY_TYPE])
            )

    def _mission_changed(self) -> None:
        if self._flight is not None:
            self._flight.mission_changed((self._home_item(), *self._storage[1:]))

    def _on_flight_command(self, link: _Link, msg: Any) -> None:
        """ARM, mode, MISSION_START, message intervals: answered with COMMAND_ACK."""
        assert self._flight is not None
        if msg.target_system not in (0, self._mav.srcSystem):
            return
        kind = msg.get_type()
        texts: list[Any] = []
        if kind == "SET_MODE":
            command = mavlink2.MAV_CMD_DO_SET_MODE  # ArduPilot acks SET_MODE as this command
            result = self._flight.set_mode(int(msg.custom_mode))
        else:
            command = int(msg.command)
            last = ("param5", "param6", "param7") if kind == "COMMAND_LONG" else ("x", "y", "z")
            names = ("param1", "param2", "param3", "param4", *last)
            p = tuple(float(getattr(msg, name)) for name in names)
            result, texts = self._flight.command(command, p)
        for text in texts:
            self._broadcast(text)
        self._reply(
            link,
            mavlink2.MAVLink_command_ack_message(
                command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            ),
        )
        self._last_heartbeat = -1e9  # show the new mode or arming state at once

    def _on_count(self, link: _Link, msg: Any) -> None:
        self.stats.counts_received += 1
        up = self._upload
        if up is not None and (msg.get_srcSystem(), msg.get_srcComponent()) != (
            up.sysid,
            up.compid,
        ):
            self._ack(link, msg, _R.MAV_MISSION_DENIED)
            return
        count = int(msg.count)
        mission_type = _type_of(msg)
        room = (
            self.max_items
            if mission_type == _MISSION
            else capacity(mission_type, self._fence_bytes)
        )
        room = 0 if self.booting else room
        if count > room:
            # MissionItemProtocol::handle_mission_count
            self._ack(link, msg, _R.MAV_MISSION_NO_SPACE)
            self._broadcast_text(4, f"Only {room} items are supported")
            self._upload = None
            return
        if mission_type == _MISSION:
            del self._storage[max(1, count) :]
        if count == 0:
            self._upload = None
            if mission_type == _MISSION:
                self._mission_changed()
            else:
                self._kept[mission_type].clear()
                self._safety_changed()
            self._ack(link, msg, _R.MAV_MISSION_ACCEPTED)
            return
        now = time.monotonic()
        self._upload = _Upload(
            link,
            msg.get_srcSystem(),
            msg.get_srcComponent(),
            0,
            count - 1,
            now,
            now,
            mission_type=mission_type,
        )
        self.stats.uploads_started += 1
        self._send_request(self._upload)

    def _send_request(self, up: _Upload) -> None:
        t = up.mission_type
        if self.request_int:
            req: Any = mavlink2.MAVLink_mission_request_int_message(
                up.sysid, up.compid, up.request_i, t
            )
        else:
            req = mavlink2.MAVLink_mission_request_message(up.sysid, up.compid, up.request_i, t)
        self.stats.requests += 1
        up.last_request = time.monotonic()
        self._reply(up.link, req)

    def _update_upload(self, now: float) -> None:
        up = self._upload
        if up is None:
            return
        if now - up.last_receive > self.timing.upload_timeout_s:
            self._upload = None
            self.stats.uploads_failed += 1
            self._broadcast_text(4, "Mission upload timeout")
            self._reply(
                up.link,
                mavlink2.MAVLink_mission_ack_message(
                    up.sysid, up.compid, _R.MAV_MISSION_OPERATION_CANCELLED, up.mission_type
                ),
            )
            return
        if now - up.last_request > self.timing.rerequest_s:
            self.stats.rerequests += 1
            self._send_request(up)

    def _on_item(self, link: _Link, msg: Any, is_int: bool) -> None:
        up = self._upload
        if up is None:
            self._ack(link, msg, _R.MAV_MISSION_ERROR)
            return
        if not is_int and not up.warned_item:
            up.warned_item = True
            self._broadcast_text(4, "got MISSION_ITEM; GCS should send MISSION_ITEM_INT")
        if int(msg.seq) != up.request_i:
            self._ack(link, msg, _R.MAV_MISSION_INVALID_SEQUENCE)
            return
        if (msg.get_srcSystem(), msg.get_srcComponent()) != (up.sysid, up.compid):
            self._ack(link, msg, _R.MAV_MISSION_DENIED)
            return
        if up.mission_type != _MISSION:
            self._on_kept_item(link, msg, is_int, up)
            return
        result, stored = store_item(msg, is_int, self.vehicle)
        if result != _R.MAV_MISSION_ACCEPTED or stored is None:
            self._end_upload(link, msg, result)
            return
        seq = up.request_i
        if seq < len(self._storage):
            if seq > 0:
                self._storage[seq] = stored
        else:
            self._storage.append(stored)
        self.stats.items_stored += 1
        up.last_receive = time.monotonic()
        up.request_i += 1
        after = self.faults.reboot_after_items
        if self._reboot_armed and after is not None and after <= up.request_i <= up.request_last:
            self._reboot()
            return
        if up.request_i > up.request_last:
            self._upload = None
            self.stats.uploads_accepted += 1
            self._mission_changed()
            self._broadcast_text(6, "Flight plan received")
            self._ack(link, msg, _R.MAV_MISSION_ACCEPTED)
            return
        self._send_request(up)

    def _end_upload(self, link: _Link, msg: Any, result: int) -> None:
        """An item that cannot be stored ends the upload with its MAV_MISSION result."""
        self._ack(link, msg, result)
        self._upload = None
        self.stats.uploads_failed += 1

    def _on_kept_item(self, link: _Link, msg: Any, is_int: bool, up: _Upload) -> None:
        """A fence or rally item: kept aside, written (fence: once valid) after the last."""
        if _type_of(msg) != up.mission_type:
            self._ack(link, msg, _R.MAV_MISSION_ERROR)
            return
        store = store_fence_item if up.mission_type == FENCE_TYPE else store_rally_item
        result, stored = store(msg, is_int, up.request_i)
        if result != _R.MAV_MISSION_ACCEPTED or stored is None:
            self._end_upload(link, msg, result)
            return
        up.pending.append(stored)
        up.last_receive = time.monotonic()
        up.request_i += 1
        if up.request_i <= up.request_last:
            self._send_request(up)
            return
        self._upload = None
        refusal = (
            fence_refusal(up.pending, self._fence_bytes) if up.mission_type == FENCE_TYPE else None
        )
        if refusal is not None:  # AC_PolyFence_loader::write_fence, then complete()
            self.stats.uploads_failed += 1
            self._broadcast_text(3, refusal)
            self._ack(link, msg, _R.MAV_MISSION_ERROR)
            return
        self._kept[up.mission_type][:] = up.pending
        self._safety_changed()
        self.stats.uploads_accepted += 1
        self._ack(link, msg, _R.MAV_MISSION_ACCEPTED)

    def _fence_storage(self) -> int:
        """The fence storage's bytes at boot: BRD_SD_FENCE is read once, when
        ``AC_PolyFence_loader::init`` attaches the microSD file (a change needs a reboot)."""
        return fence_storage_size(int(self.params.get("BRD_SD_FENCE", 0.0)))

    def _reboot(self) -> None:
        """Lose all transfer state and go silent for ``reboot_s``; storage keeps what it got
        (and a BRD_SD_FENCE set since boot takes effect)."""
        self._reboot_armed = False
        self._fence_bytes = self._fence_storage()
        self._upload = None
        self.stats.reboots += 1
        self._queue.clear()
        for link in self._links.values():
            link.held = None
        self._rebooting_until = time.monotonic() + self.faults.reboot_s

    def _on_request(self, link: _Link, msg: Any, is_int: bool) -> None:
        if self._upload is not None:
            self._ack(link, msg, _R.MAV_MISSION_DENIED)
            return
        seq = int(msg.seq)
        mission_type = _type_of(msg)
        store = self._store(mission_type)
        if (seq != 0 or mission_type != _MISSION) and seq >= len(store):
            self._reply(
                link,
                mavlink2.MAVLink_mission_count_message(
                    msg.get_srcSystem(), msg.get_srcComponent(), len(store), mission_type
                ),
            )
            self._ack(link, msg, _R.MAV_MISSION_ERROR)
            return
        item = self._home_item() if seq == 0 and mission_type == _MISSION else store[seq]
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        p = (item.param1, item.param2, item.param3, item.param4)
        if is_int:
            xi, yi = e7(item.x), e7(item.y)
            if item.frame not in STORED_GLOBAL_FRAMES:
                xi, yi = round(item.x), round(item.y)
            out: Any = mavlink2.MAVLink_mission_item_int_message(
                sysid, compid, seq, item.frame, item.command, 0, 1, *p, xi, yi, item.z, mission_type
            )
        else:
            # ArduPilot converts with single-precision floats: degrees * 1e-7f.
            x, y = legacy_xy(item)
            out = mavlink2.MAVLink_mission_item_message(
                sysid, compid, seq, item.frame, item.command, 0, 1, *p, x, y, item.z, mission_type
            )
        self._reply(link, out)

    def _home_item(self) -> MissionItem:
        lat, lon, alt = self.home
        return MissionItem(
            0,
            MavFrame.GLOBAL,
            MavCmd.NAV_WAYPOINT,
            0,
            1,
            x=e7(lat) / 1e7,
            y=e7(lon) / 1e7,
            z=stored_alt_m(alt),
        )


_MISSION = MavMissionType.MISSION
#: MAV_MISSION_TYPE_ALL: MISSION_CLEAR_ALL of every type.
_TYPE_ALL = MavMissionType.ALL


def _type_of(msg: Any) -> int:
    """A mission protocol message's MISSION_TYPE (0 mission, 1 fence, 2 rally, 255 all)."""
    return int(getattr(msg, "mission_type", 0) or 0)


if __name__ == "__main__":  # the documented command; the options live in sim/mock_cli.py
    from mission_planner.sim.mock_cli import main

    raise SystemExit(main())
