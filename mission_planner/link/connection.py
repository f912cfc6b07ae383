"""Connection strings, parsed strictly: ``udpin:HOST:PORT``, ``udpout:HOST:PORT``, ``tcp:HOST:PORT``
or a serial device path (``/dev/ttyUSB0``, ``COM3``) with a baud rate.

Anything else is rejected here, with the valid forms in the message, instead of being guessed
into UDP or serial far from the typo (pymavlink's ``mavlink_connection`` does that).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from mission_planner.errors import InvalidOption

__all__ = ["BAUD_RATES", "CONNECTION_FORMS", "Endpoint", "parse_connection"]

CONNECTION_FORMS = (
    "udpin:HOST:PORT (listen, e.g. udpin:0.0.0.0:14550)",
    "udpout:HOST:PORT (send to, e.g. udpout:127.0.0.1:14550)",
    "tcp:HOST:PORT (connect to, e.g. tcp:127.0.0.1:5760)",
    "a serial device (/dev/ttyUSB0, /dev/serial/by-id/..., COM3) with --baud",
)
BAUD_RATES = (9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1500000)

_HOST = r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.\-]*[A-Za-z0-9])?)"
_NET = re.compile(rf"^(?P<kind>udpin|udpout|tcp):{_HOST}:(?P<port>[0-9]{{1,5}})$")
_SERIAL = re.compile(r"^(?P<dev>/dev/[^\s,:]+|COM[0-9]{1,3})(?:,(?P<baud>[0-9]+))?$")


@dataclass(frozen=True)
class Endpoint:
    """A parsed connection: network (host, port) or serial (device, baud)."""

    kind: Literal["udpin", "udpout", "tcp", "serial"]
    host: str = ""
    port: int = 0
    device: str = ""
    baud: int = 0

    def __str__(self) -> str:
        if self.kind == "serial":
            return f"{self.device},{self.baud}"
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{self.kind}:{host}:{self.port}"

    @property
    def mavsdk_url(self) -> str:
        """The same endpoint in MAVSDK's URL syntax."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        if self.kind == "udpin":
            return f"udpin://{host}:{self.port}"
        if self.kind == "udpout":
            return f"udpout://{host}:{self.port}"
        if self.kind == "tcp":
            return f"tcpout://{host}:{self.port}"
        return f"serial://{self.device}:{self.baud}"


def _invalid(text: str, why: str) -> InvalidOption:
    forms = "; ".join(CONNECTION_FORMS)
    return InvalidOption(f"bad --connection {text!r}: {why}. Use one of: {forms}")


def parse_connection(text: str, *, baud: int | None = None) -> Endpoint:
    """Parse ``text`` into an :class:`Endpoint`; ``baud`` applies to serial devices only."""
    s = text.strip()
    m = _NET.match(s)
    if m:
        port = int(m["port"])
        if not 1 <= port <= 65535:
            raise _invalid(text, f"port {port} is not 1..65535")
        if baud is not None:
            raise _invalid(text, "--baud applies to serial devices only")
        host = m["host"].strip("[]")
        return Endpoint(kind=m["kind"], host=host, port=port)  # type: ignore[arg-type]
    m = _SERIAL.match(s)
    if m:
        rate = int(m["baud"]) if m["baud"] else None
        if rate is not None and baud is not None and rate != baud:
            raise _invalid(text, f"baud {rate} in the device string and --baud {baud} disagree")
        rate = rate or baud or 57600
        if rate not in BAUD_RATES:
            raise _invalid(
                text, f"baud {rate} is not one of {', '.join(str(b) for b in BAUD_RATES)}"
            )
        return Endpoint(kind="serial", device=m["dev"], baud=rate)
    prefix = s.split(":", 1)[0] if ":" in s else ""
    if prefix in ("udp", "udpbcast", "tcpin", "tcpout", "serial", "udpin", "udpout", "tcp"):
        raise _invalid(text, f"'{prefix}:' needs the form shown below (HOST:PORT, no '//')")
    raise _invalid(text, "not a recognised connection")
