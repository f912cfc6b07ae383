"""The flying part of the mock autopilot: arming, modes, mission start and the telemetry stream.

It answers what a GCS sends to make an ArduPilot boat or plane fly its mission, the way
ArduPilot answers it: MAV_CMD_COMPONENT_ARM_DISARM, MAV_CMD_DO_SET_MODE (and the legacy
SET_MODE message) with ArduPilot's custom mode numbers (AUTO is 10 on Rover and Plane),
MAV_CMD_MISSION_START (switches to AUTO, which starts or resumes the mission) and
MAV_CMD_SET_MESSAGE_INTERVAL. Armed in AUTO, the simulated vehicle
(:mod:`mission_planner.sim.vehicle`) flies the stored mission in simulated time running
``speedup`` times faster than the wall clock, and the mock streams GLOBAL_POSITION_INT and
MISSION_CURRENT at rates in simulated time (as SITL does), MISSION_ITEM_REACHED as each NAV
item completes, "Mission Complete" at the end; a plane disarms once landed (as ArduPlane's
auto-disarm does). Simulated time gives way when the CPU or the message budget cannot keep up,
so a large speed-up never floods the link: the flight just takes longer.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission_planner.errors import MissionPlannerError
from mission_planner.mission.geofence import fence_from_items, rally_from_items
from mission_planner.mission.mavlink_enums import ArduMode, MavCmd
from mission_planner.mission.types import Mission, MissionItem
from mission_planner.sim.fence_guard import FenceGuard, fence_action_name
from mission_planner.sim.local_frame import LocalProjection
from mission_planner.sim.mock_params import MockParams
from mission_planner.sim.vehicle import SimParams, SimVehicle

__all__ = ["AUTO", "FlightSim", "MockFlight"]

AUTO = ArduMode.AUTO
_MODES = {
    "boat": {0: "MANUAL", 4: "HOLD", 10: "AUTO", 11: "RTL", 15: "GUIDED"},
    "plane": {0: "MANUAL", 10: "AUTO", 11: "RTL", 12: "LOITER", 15: "GUIDED"},
}
_R = mavlink2
_HOLD, _RTL, _LOITER = 4, 11, 12
_MSG_GLOBAL_POSITION_INT = 33
_MSG_MISSION_CURRENT = 42
_CPU_PER_TICK_S = 0.02
_IDLE_POSITION_HZ = 5.0  # wall-clock rate while parked: a parked vehicle need not flood a GCS


@dataclass(frozen=True)
class FlightSim:
    """How the mock's simulated vehicle flies and how its time runs.

    ``params`` None takes the vehicle's defaults (``SimParams.for_vehicle``). Rates are per
    simulated second; a GCS may change them with MAV_CMD_SET_MESSAGE_INTERVAL.
    ``max_messages_per_s`` caps the stream in wall-clock time.
    """

    params: SimParams | None = None
    speedup: float = 1.0
    position_hz: float = 4.0
    mission_current_hz: float = 0.5
    max_messages_per_s: float = 5000.0
    # Simulated seconds after start before the EKF has a position: until then a boat refuses
    # AUTO (Rover/mode.cpp, Mode::enter: requires_position() && !position_ok -> false) but
    # arms in MANUAL, as ArduRover SITL did (issue 20).
    position_after_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("speedup", "max_messages_per_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"FlightSim.{name} must be > 0, got {v}")
        for name in ("position_hz", "mission_current_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"FlightSim.{name} must be >= 0, got {v}")


class MockFlight:
    """Vehicle state behind the mock; the mock feeds it commands and sends what it returns."""

    def __init__(
        self,
        vehicle: str,
        home: tuple[float, float, float],
        config: FlightSim,
        parameters: MockParams | None = None,
    ) -> None:
        self.vehicle = vehicle
        self.config = config
        self.parameters = parameters or MockParams(vehicle)
        self.params = config.params or SimParams.for_vehicle(vehicle)
        self.home = home
        self._proj = LocalProjection(lon0=home[1], lat0=home[0])
        self.armed = False
        self.mode = 0
        self.position_hz = config.position_hz
        self.mission_current_hz = config.mission_current_hz
        self.clock_s = 0.0
        self._wall_last: float | None = None
        self._sim: SimVehicle | None = None
        self._events_seen = 0
        self._state = (0.0, 0.0, None, 0.0)  # x, y, heading (None: not yet moved), alt
        self._next_position = 0.0
        self._next_current = 0.0
        self._last_current: int | None = None
        self._last_idle = -1e9
        self._last_idle_current = -1e9
        self._budget = 0.0
        self._mission: Mission | None = None
        self._fence: tuple[MissionItem, ...] = ()
        self._rally: tuple[MissionItem, ...] = ()

    # ------------------------------------------------------------------ what the GCS sends

    def mission_changed(self, items: tuple[MissionItem, ...]) -> None:
        """A new mission was stored (or cleared): forget the flight in progress."""
        self._mission = None
        if len(items) > 1:
            lat, lon, alt = self.home
            self._mission = Mission(items, self.vehicle, lat, lon, alt)
        self._sim = None
        self._last_current = None

    def safety_changed(
        self, fence: tuple[MissionItem, ...], rally: tuple[MissionItem, ...]
    ) -> None:
        """A fence or rally upload (or clear) completed: enforced from the next flight on."""
        self._fence, self._rally = fence, rally

    def _guard(self) -> FenceGuard | None:
        """The stored fence, when FENCE_ENABLE is set (``sim.fence_guard``)."""
        if not self._fence or self.parameters.get("FENCE_ENABLE", 0.0) != 1.0:
            return None
        zones = fence_from_items(self._fence, "the stored fence").zones
        return FenceGuard.from_zones(zones, rally_from_items(self._rally), self._proj.to_xy)

    def command(self, command: int, p: tuple[float, ...]) -> tuple[int, list[Any]]:
        """COMMAND_LONG/INT: (MAV_RESULT, messages to broadcast)."""
        out: list[Any] = []
        if command == _R.MAV_CMD_COMPONENT_ARM_DISARM:
            if p[0] == 1.0:
                refused = None if self.armed else self._prearm_failure()
                if refused:
                    out.append(_text(3, f"PreArm: {refused}"))
                    return _R.MAV_RESULT_FAILED, out
                if not self.armed:
                    self.armed = True
                    out.append(_text(6, "Arming motors"))
            elif p[0] == 0.0:
                self.armed = False
            else:
                return _R.MAV_RESULT_DENIED, out
            return _R.MAV_RESULT_ACCEPTED, out
        if command == _R.MAV_CMD_DO_SET_MODE:
            if not int(p[0]) & _R.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
                return _R.MAV_RESULT_UNSUPPORTED, out
            result = self.set_mode(int(p[1]))
            if result != _R.MAV_RESULT_ACCEPTED:
                out.append(_text(4, "Flight mode change failed"))
            return result, out
        if command == _R.MAV_CMD_MISSION_START:
            if self._mission is None:
                out.append(_text(4, "Mission start failed: no mission"))
                return _R.MAV_RESULT_FAILED, out
            # As ArduPilot: switch to AUTO (refused as a mode change is); a running mission
            # goes on.
            if self.set_mode(AUTO) != _R.MAV_RESULT_ACCEPTED:
                out.append(_text(4, "Flight mode change failed"))
                return _R.MAV_RESULT_FAILED, out
            refused = self._begin()
            if refused:
                out.append(_text(4, refused))
                return _R.MAV_RESULT_FAILED, out
            return _R.MAV_RESULT_ACCEPTED, out
        if command == _R.MAV_CMD_SET_MESSAGE_INTERVAL:
            msg_id, interval_us = int(p[0]), p[1]
            if interval_us < 0:
                hz = 0.0
            elif interval_us == 0:
                hz = -1.0
            else:
                hz = 1e6 / interval_us
            if msg_id == _MSG_GLOBAL_POSITION_INT:
                self.position_hz = self.config.position_hz if hz < 0 else hz
            elif msg_id == _MSG_MISSION_CURRENT:
                self.mission_current_hz = self.config.mission_current_hz if hz < 0 else hz
            return _R.MAV_RESULT_ACCEPTED, out
        return _R.MAV_RESULT_UNSUPPORTED, out

    def _prearm_failure(self) -> str | None:
        """Why ArduPilot would refuse to arm now (None: it arms)."""
        if self.vehicle != "plane" or self._mission is None:
            return None
        # ArduPlane/AP_Arming_Plane.cpp, mission_checks()
        lands = any(it.command == MavCmd.DO_LAND_START for it in self._mission.items)
        if lands and self.parameters.get("RTL_AUTOLAND", 0.0) == 0.0:
            return "DO_LAND_START set and RTL_AUTOLAND disabled"
        return None

    def set_mode(self, custom_mode: int) -> int:
        """Change mode; entering AUTO starts or resumes the mission (MIS_RESTART 0)."""
        if custom_mode not in _MODES[self.vehicle]:
            return _R.MAV_RESULT_FAILED
        no_position = self.clock_s < self.config.position_after_s
        if custom_mode == AUTO and self.vehicle == "boat" and no_position:
            return _R.MAV_RESULT_FAILED
        self.mode = custom_mode
        if custom_mode == AUTO:
            self._begin()
        return _R.MAV_RESULT_ACCEPTED

    def _begin(self) -> str | None:
        """Start (or go on with) the flight; the reason if the simulator cannot fly it."""
        if self._mission is None:
            return None
        if self._sim is None or self._sim.done:
            x, y, heading, alt = self._state
            try:
                self._sim = SimVehicle(
                    self._mission,
                    self.params,
                    self._proj.to_xy,
                    start_xy=(x, y),
                    start_heading_rad=heading,
                    start_alt_m=alt,
                    fence=self._guard(),
                    fence_action=int(self.parameters.get("FENCE_ACTION", 1.0)),
                )
            except MissionPlannerError as err:
                self._sim = None
                return f"mock cannot fly this mission: {err}"
            self._events_seen = 0
            self._last_current = None
        return None

    # ------------------------------------------------------------------ what the mock sends

    def heartbeat_fields(self) -> tuple[int, int, int]:
        """(base_mode, custom_mode, system_status) for the HEARTBEAT."""
        base = _R.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if self.armed:
            base |= _R.MAV_MODE_FLAG_SAFETY_ARMED
        status = _R.MAV_STATE_ACTIVE if self.armed else _R.MAV_STATE_STANDBY
        return base, self.mode, status

    @property
    def flying(self) -> bool:
        sim = self._sim
        if not self.armed or sim is None or sim.done:
            return False
        # after a fence breach with FENCE_ACTION RTL the simulator drives the way back
        return self.mode == AUTO or (self.mode == _RTL and sim.fence_breach is not None)

    def tick(self, now: float) -> list[Any]:
        """Advance simulated time to ``now`` (wall) and return the messages it produced."""
        out: list[Any] = []
        if self._wall_last is None:
            self._wall_last = now
            return out
        wall_dt, self._wall_last = now - self._wall_last, now
        cfg = self.config
        if not self.flying:
            self.clock_s += wall_dt * cfg.speedup
            hz = min(self.position_hz, _IDLE_POSITION_HZ)
            if hz > 0 and now - self._last_idle >= 1.0 / hz:
                self._last_idle = now
                out.append(self._position())
            # MISSION_CURRENT is in every vehicle's STREAM_EXTENDED_STATUS (MSG_CURRENT_WAYPOINT,
            # e.g. Rover/GCS_Mavlink.cpp), streamed whatever the mode, with the mission state
            # (GCS_MAVLINK::send_mission_current): a parked or paused vehicle says where its
            # mission stands too, which is what `resume --connection` reads.
            hz = min(self.mission_current_hz, _IDLE_POSITION_HZ)
            if hz > 0 and now - self._last_idle_current >= 1.0 / hz:
                self._last_idle_current = now
                out.append(self._current(follow=False))
            self._budget = 0.0
            return out
        assert self._sim is not None
        sim = self._sim
        # A bucket of 20 ms worth of messages: after a stall the stream resumes at its rate
        # instead of bursting, which would overflow a GCS's UDP receive buffer.
        burst = max(1.0, 0.02 * cfg.max_messages_per_s)
        self._budget = min(self._budget + wall_dt * cfg.max_messages_per_s, burst)
        target = self.clock_s + wall_dt * cfg.speedup
        dt = self.params.step_s()
        cpu_end = time.monotonic() + _CPU_PER_TICK_S
        if self._last_current is None:
            out.append(self._current())
            self._next_position = self._next_current = self.clock_s
        while self.clock_s < target and not sim.done:
            if self._budget < 1.0 or time.monotonic() > cpu_end:
                break  # simulated time gives way; no catching up later
            before = len(out)
            sim.step(dt)
            self.clock_s += dt
            self._state = (sim.x, sim.y, sim.heading, sim.z)
            out += self._events(sim)
            if sim.seq != self._last_current:
                out.append(self._current())
            if self.position_hz > 0 and self.clock_s >= self._next_position:
                out.append(self._position())
                self._next_position = max(
                    self._next_position + 1.0 / self.position_hz, self.clock_s
                )
            if self.mission_current_hz > 0 and self.clock_s >= self._next_current:
                out.append(self._current())
                self._next_current = max(
                    self._next_current + 1.0 / self.mission_current_hz, self.clock_s
                )
            self._budget -= len(out) - before
        if sim.done:
            out += self._events(sim)
            out.append(self._current())
            out.append(self._position())
            if sim.end_reason == "mission complete":
                out.append(_text(6, "Mission Complete"))
        return out

    def _events(self, sim: SimVehicle) -> list[Any]:
        out: list[Any] = []
        for kind, seq in sim.events[self._events_seen :]:
            if kind == "reached":
                out.append(mavlink2.MAVLink_mission_item_reached_message(seq))
            elif kind == "fence" and sim.fence_breach is not None:
                out += self._breached(sim)
            elif kind == "landed" and self.vehicle == "plane":
                self.armed = False
                out.append(_text(6, "Auto disarmed"))
        self._events_seen = len(sim.events)
        return out

    def _breached(self, sim: SimVehicle) -> list[Any]:
        """The breach said, and the mode FENCE_ACTION switched to (``Rover::fence_check``)."""
        action = fence_action_name(sim.fence_action)
        if action == "hold":
            self.mode = _HOLD if self.vehicle == "boat" else _LOITER
        elif action == "rtl":
            self.mode = _RTL
        elif action == "disarm":
            self.armed = False
        where = sim.fence_breach[4] if sim.fence_breach is not None else ""
        return [_text(2, f"Fence breached ({where}): {action}")]

    def _current(self, *, follow: bool = True) -> Any:
        """MISSION_CURRENT now; ``follow`` marks its seq as sent (the flight sends it again
        whenever the seq changes)."""
        sim = self._sim
        seq = sim.seq if sim is not None else 0
        if follow:
            self._last_current = seq
        if self._mission is None:
            state = _R.MISSION_STATE_NO_MISSION
        elif sim is None:
            state = _R.MISSION_STATE_NOT_STARTED
        elif sim.done and sim.fence_breach is not None:
            state = _R.MISSION_STATE_PAUSED  # stopped by the fence: out of AUTO, not complete
        elif sim.done:
            state = _R.MISSION_STATE_COMPLETE
        elif self.flying:
            state = _R.MISSION_STATE_ACTIVE
        else:
            state = _R.MISSION_STATE_PAUSED
        total = len(self._mission.items) - 1 if self._mission is not None else 0
        return mavlink2.MAVLink_mission_current_message(
            seq, total, state, 1 if self.mode == AUTO else 0
        )

    def _position(self) -> Any:
        x, y, heading, alt = self._state
        sim = self._sim
        vx = sim.vx if sim is not None and self.flying else 0.0
        vy = sim.vy if sim is not None and self.flying else 0.0
        lon, lat = self._proj.to_lonlat(x, y)
        hdg = 65535 if heading is None else round((90.0 - math.degrees(heading)) * 100) % 36000
        return mavlink2.MAVLink_global_position_int_message(
            int(self.clock_s * 1000) & 0xFFFFFFFF,
            round(float(lat) * 1e7),
            round(float(lon) * 1e7),
            round((self.home[2] + alt) * 1000),
            round(alt * 1000),
            round(vy * 100),  # north
            round(vx * 100),  # east
            0,
            hdg,
        )


def _text(severity: int, text: str) -> Any:
    return mavlink2.MAVLink_statustext_message(severity, text.encode()[:50])
