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


def _loader(module: str, package: str, extra: str | None) -> Callable[..., MissionClient]:
    """A connect function that imports ``module`` when called; only the absence of the MAVLink
    ``package`` it wraps is "not installed" (a bug inside the backend raises as it is)."""

    def connect_with(
        connection: str | Endpoint,
        *,
        baud: int | None = None,
        timing: ProtocolTiming | None = None,
        target_system: int | None = None,
    ) -> MissionClient:
        try:
            mod = import_module(f"mission_planner.link.{module}")
        except ModuleNotFoundError as err:
            if (err.name or "").split(".")[0] != package:
                raise
            how = f"pip install 'mission-planner[{extra}]'" if extra else f"pip install {package}"
            raise InvalidOption(
                f"backend {module.removesuffix('_backend')!r} needs the {package} package, "
                f"which is not installed; install it with: {how}"
            ) from None
        return mod.connect(connection, baud=baud, timing=timing, target_system=target_system)

    connect_with.__doc__ = f"Open a client with ``mission_planner.link.{module}``."
    return connect_with


BACKENDS: dict[str, Callable[..., MissionClient]] = {
    "pymavlink": _loader("pymavlink_backend", "pymavlink", None),
    "mavsdk": _loader("mavsdk_backend", "mavsdk", "mavsdk"),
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
