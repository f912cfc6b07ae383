"""The mock autopilot's parameters: a few ArduPilot defaults, read and set over MAVLink.

It answers PARAM_REQUEST_READ (by name, or by index) and PARAM_SET with PARAM_VALUE, as
ArduPilot's ``GCS_MAVLINK::handle_param_request_read`` / ``handle_param_set`` do; an unknown
name gets no answer (ArduPilot stays silent too). Only the parameters our missions rely on
(``mission.params``) and the mock's behaviour reads are kept, each with ArduPilot's default.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

__all__ = ["DEFAULT_PARAMS", "MockParams"]

# ArduPilot's defaults for what the mock models:
# - RTL_AUTOLAND 0 (ArduPlane/Parameters.cpp: "0:Disable");
# - WP_RADIUS: Rover 2 m (AR_WPNAV_RADIUS_DEFAULT, libraries/AR_WPNav/AR_WPNav.cpp),
#   Plane 90 m (WP_RADIUS_DEFAULT, ArduPlane/config.h);
# - WP_SPEED: Rover 2 m/s (AR_WPNAV_SPEED_DEFAULT);
# - FENCE_ENABLE 0 and FENCE_ACTION 1 (libraries/AC_Fence/AC_Fence.cpp, var_info);
# - BRD_SD_FENCE 0: the fence in internal storage (libraries/AP_BoardConfig, read at boot by
#   AC_PolyFence_loader::init).
_FENCE = {"FENCE_ENABLE": 0.0, "FENCE_ACTION": 1.0, "BRD_SD_FENCE": 0.0}
DEFAULT_PARAMS: dict[str, dict[str, float]] = {
    "boat": {"WP_RADIUS": 2.0, "WP_SPEED": 2.0, **_FENCE},
    "plane": {"RTL_AUTOLAND": 0.0, "WP_RADIUS": 90.0, **_FENCE},
}
_REAL32 = mavlink2.MAV_PARAM_TYPE_REAL32


class MockParams:
    """The parameter table of one mock vehicle (names upper case, values float32)."""

    def __init__(self, vehicle: str, overrides: Mapping[str, float] | None = None) -> None:
        self.values: dict[str, float] = dict(DEFAULT_PARAMS.get(vehicle, {}))
        for name, value in (overrides or {}).items():
            self.values[name.upper()] = float(value)

    def get(self, name: str, default: float = math.nan) -> float:
        return self.values.get(name, default)

    def handle(self, msg: Any) -> Any | None:
        """The PARAM_VALUE answering a PARAM_REQUEST_READ or PARAM_SET (None: no answer)."""
        kind = msg.get_type()
        if kind == "PARAM_REQUEST_READ":
            name = _name(msg.param_id)
            if int(msg.param_index) >= 0:
                names = sorted(self.values)
                index = int(msg.param_index)
                name = names[index] if index < len(names) else ""
            return self._value(name) if name in self.values else None
        if kind == "PARAM_SET":
            name = _name(msg.param_id)
            if name not in self.values or not math.isfinite(msg.param_value):
                return None
            self.values[name] = float(msg.param_value)
            return self._value(name)
        return None

    def _value(self, name: str) -> Any:
        names = sorted(self.values)
        return mavlink2.MAVLink_param_value_message(
            name.encode(), self.values[name], _REAL32, len(names), names.index(name)
        )


def _name(raw: Any) -> str:
    text = raw.decode(errors="replace") if isinstance(raw, bytes) else str(raw)
    return text.rstrip("\x00").upper()
