"""Byte transports for a MAVLink link: UDP (listen or send-to), TCP client, serial (termios).

Plain sockets and file descriptors, no MAVLink knowledge and no global state: one object per
connection, ``send(bytes)``, ``recv(timeout_s) -> bytes`` (empty on timeout), ``close()``.
"""

from __future__ import annotations

import contextlib
import os
import select
import socket
import sys
from typing import Protocol

from mission_planner.errors import LinkError
from mission_planner.link.connection import Endpoint

__all__ = [
    "SerialTransport",
    "TcpTransport",
    "Transport",
    "UdpInTransport",
    "UdpOutTransport",
    "open_transport",
]

_MAX_DATAGRAM = 65535


class Transport(Protocol):
    """A byte pipe to the vehicle."""

    def send(self, data: bytes) -> None: ...

    def recv(self, timeout_s: float) -> bytes: ...

    def close(self) -> None: ...


def _resolve(host: str, port: int, kind: int) -> tuple[int, tuple]:
    try:
        infos = socket.getaddrinfo(host, port, type=kind)
    except socket.gaierror as err:
        raise LinkError(f"cannot resolve host {host!r}: {err.strerror}") from None
    family, _, _, _, addr = infos[0]
    return family, addr


class UdpInTransport:
    """Listen on HOST:PORT; answer whichever peer sent the last datagram (as a GCS on 14550)."""

    def __init__(self, host: str, port: int) -> None:
        family, addr = _resolve(host, port, socket.SOCK_DGRAM)
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            self._sock.bind(addr)
        except OSError as err:
            self._sock.close()
            raise LinkError(f"cannot listen on udpin:{host}:{port}: {err.strerror}") from None
        self._sock.setblocking(False)
        self._peer: tuple | None = None

    @property
    def local_address(self) -> tuple:
        """The bound (host, port), useful when port 0 let the OS choose."""
        return self._sock.getsockname()

    def send(self, data: bytes) -> None:
        if self._peer is None:
            return  # nobody has spoken yet; MAVLink over UDP learns its peer from traffic
        with contextlib.suppress(BlockingIOError, ConnectionRefusedError):
            self._sock.sendto(data, self._peer)

    def recv(self, timeout_s: float) -> bytes:
        ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        if not ready:
            return b""
        try:
            data, peer = self._sock.recvfrom(_MAX_DATAGRAM)
        except (BlockingIOError, ConnectionRefusedError):
            return b""
        self._peer = peer
        return data

    def close(self) -> None:
        self._sock.close()


class UdpOutTransport:
    """Send to HOST:PORT and read what comes back (as to a vehicle or MAVProxy listening)."""

    def __init__(self, host: str, port: int) -> None:
        family, addr = _resolve(host, port, socket.SOCK_DGRAM)
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        self._sock.setblocking(False)
        self._addr = addr

    def send(self, data: bytes) -> None:
        with contextlib.suppress(BlockingIOError, ConnectionRefusedError):
            self._sock.sendto(data, self._addr)

    def recv(self, timeout_s: float) -> bytes:
        ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        if not ready:
            return b""
        try:
            data, _peer = self._sock.recvfrom(_MAX_DATAGRAM)
        except (BlockingIOError, ConnectionRefusedError):
            return b""  # ICMP port unreachable: nobody listens yet; a silent vehicle
        return data

    def close(self) -> None:
        self._sock.close()


class TcpTransport:
    """A TCP client connection (ArduPilot SITL serves MAVLink on tcp:127.0.0.1:5760)."""

    def __init__(self, host: str, port: int, *, connect_timeout_s: float = 5.0) -> None:
        try:
            self._sock = socket.create_connection((host, port), timeout=connect_timeout_s)
        except OSError as err:
            why = err.strerror or str(err)
            raise LinkError(f"cannot connect to tcp:{host}:{port}: {why}") from None
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock.setblocking(False)
        self._name = f"tcp:{host}:{port}"

    def send(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            _, writable, _ = select.select([], [self._sock], [], 5.0)
            if not writable:
                raise LinkError(f"{self._name}: send blocked for 5 s")
            try:
                sent = self._sock.send(view)
            except BlockingIOError:
                continue
            except OSError as err:
                raise LinkError(f"{self._name}: connection lost ({err.strerror})") from None
            view = view[sent:]

    def recv(self, timeout_s: float) -> bytes:
        ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        if not ready:
            return b""
        try:
            data = self._sock.recv(_MAX_DATAGRAM)
        except BlockingIOError:
            return b""
        except OSError as err:
            raise LinkError(f"{self._name}: connection lost ({err.strerror})") from None
        if not data:
            raise LinkError(f"{self._name}: the vehicle closed the connection")
        return data

    def close(self) -> None:
        self._sock.close()


class SerialTransport:
    """A serial port in raw mode at ``baud`` (POSIX termios; telemetry radios, USB)."""

    def __init__(self, device: str, baud: int) -> None:
        if sys.platform == "win32":  # pragma: no cover - POSIX CI
            raise LinkError(f"serial {device}: serial ports are supported on POSIX systems only")
        import termios
        import tty

        try:
            self._fd = os.open(device, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        except OSError as err:
            raise LinkError(f"cannot open serial device {device}: {err.strerror}") from None
        try:
            tty.setraw(self._fd)
            attrs = termios.tcgetattr(self._fd)
            speed = getattr(termios, f"B{baud}", None)
            if speed is None:
                raise LinkError(f"serial {device}: baud {baud} is not supported by this system")
            attrs[4] = attrs[5] = speed
            termios.tcsetattr(self._fd, termios.TCSANOW, attrs)
        except (termios.error, OSError) as err:
            os.close(self._fd)
            raise LinkError(f"serial {device}: cannot configure the port ({err})") from None
        except LinkError:
            os.close(self._fd)
            raise
        self._name = device

    def send(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            _, writable, _ = select.select([], [self._fd], [], 5.0)
            if not writable:
                raise LinkError(f"serial {self._name}: send blocked for 5 s")
            try:
                view = view[os.write(self._fd, view) :]
            except BlockingIOError:
                continue
            except OSError as err:
                raise LinkError(f"serial {self._name}: write failed ({err.strerror})") from None

    def recv(self, timeout_s: float) -> bytes:
        ready, _, _ = select.select([self._fd], [], [], max(0.0, timeout_s))
        if not ready:
            return b""
        try:
            return os.read(self._fd, 4096)
        except BlockingIOError:
            return b""
        except OSError as err:
            raise LinkError(f"serial {self._name}: read failed ({err.strerror})") from None

    def close(self) -> None:
        with contextlib.suppress(OSError):
            os.close(self._fd)


def open_transport(endpoint: Endpoint) -> Transport:
    """The transport for a parsed connection string."""
    if endpoint.kind == "udpin":
        return UdpInTransport(endpoint.host, endpoint.port)
    if endpoint.kind == "udpout":
        return UdpOutTransport(endpoint.host, endpoint.port)
    if endpoint.kind == "tcp":
        return TcpTransport(endpoint.host, endpoint.port)
    return SerialTransport(endpoint.device, endpoint.baud)
