"""Link stage: MAVLink clients that upload, download and clear missions, verified by read-back.

Backends are chosen by name (``--backend``); each module imports its MAVLink library only when
it is picked, so MAVSDK stays optional.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module

from mission_planner.errors import InvalidOption
from mission_planner.link.connection import CONNECTION_FORMS, Endpoint, parse_connection
from mission_planner.link.types import (
    MissionClient,
    Progress,
    ProtocolTiming,
    UploadReport,
    VehicleInfo,
    VerificationFailed,
)
from mission_planner.link.verify import Comparison, compare_items

__all__ = [
    "BACKENDS",
    "CONNECTION_FORMS",
    "Comparison",
    "Endpoint",
    "MissionClient",
    "Progress",
    "ProtocolTiming",
    "UploadReport",
    "VehicleInfo",
    "VerificationFailed",
    "compare_items",
    "connect",
    "parse_connection",
]


def _loader(module: str) -> Callable[..., MissionClient]:
    def connect_with(
        connection: str | Endpoint,
        *,
        baud: int | None = None,
        timing: ProtocolTiming | None = None,
        target_system: int | None = None,
    ) -> MissionClient:
        try:
            mod = import_module(f"mission_planner.link.{module}")
        except ImportError as err:
            raise InvalidOption(
                f"backend {module.removesuffix('_backend')!r} is not available ({err}); "
                "install it with: pip install 'mission-planner[mavsdk]'"
            ) from None
        return mod.connect(connection, baud=baud, timing=timing, target_system=target_system)

    connect_with.__doc__ = f"Open a client with ``mission_planner.link.{module}``."
    return connect_with


BACKENDS: dict[str, Callable[..., MissionClient]] = {
    "pymavlink": _loader("pymavlink_backend"),
    "mavsdk": _loader("mavsdk_backend"),
}


def connect(
    connection: str | Endpoint,
    *,
    backend: str = "pymavlink",
    baud: int | None = None,
    timing: ProtocolTiming | None = None,
    target_system: int | None = None,
) -> MissionClient:
    """Connect to an autopilot with the named backend and wait for its heartbeat."""
    try:
        opener = BACKENDS[backend]
    except KeyError:
        raise InvalidOption(
            f"unknown backend {backend!r}; choose one of {', '.join(sorted(BACKENDS))}"
        ) from None
    return opener(connection, baud=baud, timing=timing, target_system=target_system)
