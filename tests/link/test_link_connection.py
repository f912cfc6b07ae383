"""Connection strings are parsed strictly; anything else is refused with the valid forms."""

from __future__ import annotations

import pytest

from mission_planner.errors import InvalidOption
from mission_planner.link import Endpoint, parse_connection


@pytest.mark.parametrize(
    ("text", "expected", "mavsdk"),
    [
        ("udpin:0.0.0.0:14550", Endpoint("udpin", "0.0.0.0", 14550), "udpin://0.0.0.0:14550"),
        (
            "udpout:127.0.0.1:14550",
            Endpoint("udpout", "127.0.0.1", 14550),
            "udpout://127.0.0.1:14550",
        ),
        ("tcp:localhost:5760", Endpoint("tcp", "localhost", 5760), "tcpout://localhost:5760"),
        ("tcp:[::1]:5760", Endpoint("tcp", "::1", 5760), "tcpout://[::1]:5760"),
        (
            "/dev/ttyUSB0",
            Endpoint("serial", device="/dev/ttyUSB0", baud=57600),
            "serial:///dev/ttyUSB0:57600",
        ),
        ("/dev/ttyACM0,115200", Endpoint("serial", device="/dev/ttyACM0", baud=115200), None),
        ("COM3", Endpoint("serial", device="COM3", baud=57600), None),
    ],
)
def test_valid_forms(text, expected, mavsdk):
    ep = parse_connection(text)
    assert ep == expected
    if mavsdk is not None:
        assert ep.mavsdk_url == mavsdk
    assert parse_connection(str(ep)) == ep  # str() writes a form parse accepts


def test_serial_baud_from_option_and_conflicts():
    assert parse_connection("/dev/ttyUSB0", baud=921600).baud == 921600
    with pytest.raises(InvalidOption, match="disagree"):
        parse_connection("/dev/ttyUSB0,57600", baud=115200)
    with pytest.raises(InvalidOption, match="baud 12345"):
        parse_connection("/dev/ttyUSB0", baud=12345)
    with pytest.raises(InvalidOption, match="serial devices only"):
        parse_connection("udpin:0.0.0.0:14550", baud=57600)


@pytest.mark.parametrize(
    "text",
    [
        "udp:127.0.0.1:14550",  # ambiguous: listen or send?
        "udpin://0.0.0.0:14550",  # MAVSDK's syntax
        "udpout:127.0.0.1",
        "tcp:127.0.0.1:0",
        "tcp:127.0.0.1:70000",
        "tcpin:0.0.0.0:5760",
        "127.0.0.1:14550",
        "ttyUSB0",
        "udpbcast:255.255.255.255:14550",
        "",
    ],
)
def test_everything_else_is_refused_listing_the_valid_forms(text):
    with pytest.raises(InvalidOption) as err:
        parse_connection(text)
    message = str(err.value)
    assert repr(text) in message
    for form in ("udpin:HOST:PORT", "udpout:HOST:PORT", "tcp:HOST:PORT", "serial device"):
        assert form in message


def test_serial_transport_moves_bytes_both_ways_on_a_pty():
    """A pseudo-terminal stands in for a telemetry radio: raw mode, the baud rate, both ways."""
    import os
    import sys

    if sys.platform == "win32":
        pytest.skip("pseudo-terminals are POSIX")
    from mission_planner.link.transport import open_transport

    master, slave = os.openpty()
    try:
        port = open_transport(parse_connection(os.ttyname(slave), baud=115200))
        try:
            port.send(b"\xfd\x09\x00MAVLINK")
            assert os.read(master, 64) == b"\xfd\x09\x00MAVLINK"
            os.write(master, b"\xfe\x00\x01")
            got = b""
            for _ in range(10):
                got += port.recv(0.1)
                if len(got) >= 3:
                    break
            assert got == b"\xfe\x00\x01"
            assert port.recv(0.05) == b""  # timeout: empty, never None
        finally:
            port.close()
    finally:
        os.close(master)
        os.close(slave)


def test_a_missing_mavsdk_says_how_to_install_it_but_a_broken_backend_raises_as_it_is(
    monkeypatch,
):
    import sys
    import types

    from mission_planner.link import connect

    monkeypatch.delitem(sys.modules, "mission_planner.link.mavsdk_backend", raising=False)
    monkeypatch.setitem(sys.modules, "mavsdk", None)  # as if not installed
    with pytest.raises(InvalidOption, match=r"needs the mavsdk package.*mission-planner\[mavsdk\]"):
        connect("udpin:127.0.0.1:0", backend="mavsdk")
    monkeypatch.delitem(sys.modules, "mission_planner.link.mavsdk_backend", raising=False)
    monkeypatch.setitem(sys.modules, "mavsdk", types.ModuleType("mavsdk"))  # installed, broken
    with pytest.raises(ImportError) as err:
        connect("udpin:127.0.0.1:0", backend="mavsdk")
    assert not isinstance(err.value, InvalidOption)
