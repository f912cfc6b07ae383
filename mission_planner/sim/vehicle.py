"""A simulated ArduPilot boat or plane that flies a mission the way the autopilot does.

Kinematics: constant speed through the water or air, a turn rate bounded by speed / minimum
turning radius and reached through a first-order lag (steering or roll takes time), and a
steady current or wind added to the velocity. A boat holds its commanded *ground* speed
(ArduRover's speed controller uses GPS speed; DO_CHANGE_SPEED type 1), a plane its airspeed.

Guidance follows ArduPilot closely enough to matter for coverage:

* mission items run as AP_Mission runs them: NAV commands in order, the DO commands after a
  NAV command once it completes (``AP_Mission::advance_current_nav_cmd``; markers do nothing);
* DO_CHANGE_SPEED: a plane takes it anywhere; a boat starts AUTO at WP_SPEED in Loiter
  (``ModeAuto::_enter`` calls ``wp_nav.init()``, then ``start_loiter()`` for boats) and refuses
  a speed while loitering (``ModeAuto::set_desired_speed`` passes it to ModeLoiter, whose
  ``set_desired_speed`` is ``Mode``'s ``return false``): before its first waypoint, or during
  a waypoint's hold time. Taken in the WP submode, it lasts for every later leg
  (``AR_WPNav::set_speed_max``);
* a waypoint is reached inside its acceptance radius or once the vehicle has crossed the line
  through it square to the leg (``location_passed_point``): boats use WP_RADIUS, planes the
  item's own radius (param2) or ``turn_distance(WP_RADIUS, next turn)`` (``Plane::verify_nav_wp``);
* a plane tracks the leg from the previous target to the next with the L1 controller
  (``AP_L1_Control::update_waypoint``: L1 = damping * period * ground speed / pi, capture angle
  limited to 45 degrees, lateral acceleration 4 damping² V² / L1 sin(Nu), fly-to-A behind the
  leg, fly-to-B well past it); the first leg after a plane's takeoff is flown without
  cross-track, as ArduPlane does;
* a boat follows a target moving along the leg, as ArduRover 4.2+ does (``AR_WPNav``, S-curve
  legs, ``AR_PosControl``): the target advances at the commanded speed, its clock slowed when
  the boat lags (``AR_WPNav::advance_wp_target_along_track``: scale = 0.05 + (track speed -
  PSC_POS_P * track error) / speed, in 0..1); the boat steers for target velocity + PSC_POS_P *
  position error (``AR_PosControl::update``), turning at lateral acceleration / speed
  (PSC_VEL_P 1, ``get_turn_rate_from_lat_accel``), its speed changing at ATC_ACCEL_MAX; a
  waypoint with a next one (a "fast waypoint") completes when the target reaches it, the last
  one once the boat is also within WP_RADIUS or past it. Calibrated against ArduRover SITL's
  track of the same mission (``../shared/sitl_records/rover_pond_flight``);
* the vehicle starts facing its first leg, past a launch waypoint on the spot, as SITL does
  (``../shared/sitl_records/README.md``);
* NAV_TAKEOFF climbs straight ahead (plane), RTL goes home, NAV_LAND flies to the landing point
  and ends the flight, NAV_LOITER_UNLIM ends it on arrival (ArduPilot would circle there).

Approximate: no airframe or hull dynamics beyond the lag, no L1 integrator (it trims sensor
bias, absent here), no jerk-limited S-curve profile nor corner blending (the boat's target
turns at the waypoint, the boat rounds it at its turn limit), altitude is a rate-limited
value only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from mission_planner.errors import InvalidOption
from mission_planner.flown.legs import LegErrors, is_nav, mission_geometry
from mission_planner.flown.track import FlownTrack
from mission_planner.mission.mavlink_enums import MavCmd
from mission_planner.mission.profiles import (
    ARDUPLANE_L1_DAMPING,
    ARDUPLANE_L1_PERIOD_S,
    get_profile,
)
from mission_planner.mission.types import Mission, MissionItem
from mission_planner.sim.fence_guard import CHECK_PERIOD_S, FenceGuard, fence_action_name

__all__ = ["SimParams", "SimResult", "SimVehicle", "simulate"]

ToXY = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

# Per vehicle: (L1 period s, turn-rate lag s). Plane: AP_L1_Control's default period (boats
# steer by the position controller below, not L1); a boat's steering answers faster.
_GUIDANCE = {"boat": (8.0, 0.5), "plane": (17.0, 1.0)}
# ArduRover defaults: PSC_POS_P (AR_PosControl.cpp), ATC_ACCEL_MAX (AR_AttitudeControl.cpp).
_PSC_POS_P = 0.2
_ACCEL_MAX_M_S2 = 1.0
_WAYPOINT_LIKE = frozenset(
    {
        MavCmd.NAV_WAYPOINT,
        MavCmd.NAV_SPLINE_WAYPOINT,  # flown as a straight leg here
        MavCmd.NAV_LOITER_TURNS,  # the loiter itself is not simulated
        MavCmd.NAV_LOITER_TIME,
        MavCmd.NAV_LOITER_TO_ALT,
        MavCmd.NAV_CONTINUE_AND_CHANGE_ALT,
    }
)


@dataclass(frozen=True)
class SimParams:
    """How the simulated vehicle behaves (SI units; headings inside are CCW from east).

    ``speed_m_s`` forces one speed (the mission's DO_CHANGE_SPEED is then ignored);
    otherwise the vehicle starts at ``cruise_speed_m_s``, its own parameter (Rover WP_SPEED,
    Plane AIRSPEED_CRUISE), and follows the DO_CHANGE_SPEEDs the autopilot accepts.
    ``current_m_s`` is the velocity (east, north) of the water for a boat, the air for a plane.
    ``dt_s`` None picks a step of about a metre (less on tight turns). ``time_limit_s`` None
    allows four times the mission's length at cruise speed, plus ten minutes.
    """

    vehicle: str
    turn_radius_m: float
    wp_radius_m: float
    cruise_speed_m_s: float
    speed_m_s: float | None = None
    current_m_s: tuple[float, float] = (0.0, 0.0)
    l1_period_s: float = ARDUPLANE_L1_PERIOD_S
    l1_damping: float = ARDUPLANE_L1_DAMPING
    turn_lag_s: float = 1.0
    climb_rate_m_s: float = 5.0
    dt_s: float | None = None
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        if self.vehicle not in _GUIDANCE:
            raise InvalidOption(
                f"unknown vehicle {self.vehicle!r} for the simulator; choose one of "
                f"{', '.join(sorted(_GUIDANCE))}"
            )
        positive = {
            "turn radius": self.turn_radius_m,
            "WP_RADIUS": self.wp_radius_m,
            "cruise speed": self.cruise_speed_m_s,
            "L1 period": self.l1_period_s,
            "L1 damping": self.l1_damping,
            "climb rate": self.climb_rate_m_s,
        }
        if self.speed_m_s is not None:
            positive["speed"] = self.speed_m_s
        if self.dt_s is not None:
            positive["time step"] = self.dt_s
        if self.time_limit_s is not None:
            positive["time limit"] = self.time_limit_s
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0):
                raise InvalidOption(f"simulated {name} must be > 0, got {value}")
        if not (math.isfinite(self.turn_lag_s) and self.turn_lag_s >= 0):
            raise InvalidOption(f"turn lag must be >= 0 s, got {self.turn_lag_s}")
        if len(self.current_m_s) != 2 or not all(math.isfinite(v) for v in self.current_m_s):
            raise InvalidOption(f"current/wind must be two finite numbers, got {self.current_m_s}")

    @classmethod
    def for_vehicle(cls, vehicle: str, **overrides: object) -> SimParams:
        """Defaults of the named vehicle profile (speed, turning radius, acceptance radius)
        and its guidance constants, with ``overrides`` (None values are ignored)."""
        profile = get_profile(vehicle)
        if vehicle not in _GUIDANCE:
            raise InvalidOption(f"the simulator flies boats and planes, not {vehicle!r}")
        period, lag = _GUIDANCE[vehicle]
        base = cls(
            vehicle=vehicle,
            turn_radius_m=profile.turn_radius_m,
            wp_radius_m=profile.acceptance_radius_m,
            cruise_speed_m_s=profile.speed_m_s,
            l1_period_s=period,
            turn_lag_s=lag,
        )
        return replace(base, **{k: v for k, v in overrides.items() if v is not None})

    def step_s(self) -> float:
        """The integration step: about a metre, a twentieth of the turning radius, a quarter
        of the L1 distance, whichever is least, at the fastest speed in play."""
        if self.dt_s is not None:
            return self.dt_s
        speed = self.speed_m_s or self.cruise_speed_m_s
        speed += math.hypot(*self.current_m_s)
        l1 = self.l1_damping * self.l1_period_s * speed / math.pi
        step_m = min(1.0, 0.05 * self.turn_radius_m, 0.25 * l1)
        return min(0.5, max(0.02, step_m / speed))


@dataclass
class _Nav:
    """The NAV command being flown."""

    kind: str  # "goto", "takeoff", "land", "loiter", "hold"
    seq: int
    target: tuple[float, float] = (0.0, 0.0)
    origin: tuple[float, float] = (0.0, 0.0)
    crosstrack: bool = True
    acceptance_m: float = 0.0
    alt_m: float = 0.0
    hold_s: float = 0.0
    target_s_m: float = 0.0  # a boat's target: distance along the leg
    fast: bool = False  # a positioned NAV follows: the waypoint completes when the target does
    leg_speed: float = math.inf  # a boat's target: the fastest it runs along this leg
    end_speed: float = 0.0  # and its speed at the waypoint
    before: tuple[float, float] | None = None  # where the previous leg began (blending)
    after: tuple[float, float] | None = None  # where the next leg goes (a fast waypoint)


@dataclass(frozen=True, eq=False)
class SimResult:
    """A simulated flight: the track (every step), how it ended, and per-leg cross-track."""

    track: FlownTrack
    leg_errors: LegErrors
    notes: tuple[str, ...] = field(default=())
    #: with a fence: the first breach (time s, x, y, NAV seq, zone), and the track's least
    #: distance to a fence edge (metres)
    fence_breach: tuple[float, float, float, int, str] | None = None
    fence_clearance_m: float | None = None

    @property
    def time_s(self) -> float:
        """Time to complete (or to the time limit)."""
        return self.track.duration_s

    @property
    def completed(self) -> bool:
        return self.track.completed


class SimVehicle:
    """The vehicle and its mission executor, stepped in simulated time.

    ``step(dt)`` advances by ``dt`` seconds; ``events`` collects ("reached", seq) as NAV
    items complete (what MISSION_ITEM_REACHED reports) in order. ``seq`` is the current NAV
    item (MISSION_CURRENT). Positions are metres in the frame of ``to_xy``.
    """

    def __init__(
        self,
        mission: Mission,
        params: SimParams,
        to_xy: ToXY,
        *,
        start_xy: tuple[float, float] | None = None,
        start_heading_rad: float | None = None,
        start_alt_m: float = 0.0,
        fence: FenceGuard | None = None,
        fence_action: int = 2,
    ) -> None:
        if any(it.command == MavCmd.DO_JUMP for it in mission.items):
            raise InvalidOption("the simulator does not follow DO_JUMP; fly missions without it")
        self.params = params
        self.items: tuple[MissionItem, ...] = mission.items
        lon = np.array([it.y for it in self.items], dtype=float)
        lat = np.array([it.x for it in self.items], dtype=float)
        xs, ys = to_xy(lon, lat)
        self._xy = [
            (float(a), float(b)) for a, b in zip(np.asarray(xs), np.asarray(ys), strict=True)
        ]
        self.home = self._xy[0]
        self.x, self.y = start_xy if start_xy is not None else self.home
        self.z = start_alt_m
        self.t = 0.0
        self.rate = 0.0
        self.speed_cmd = params.speed_m_s or params.cruise_speed_m_s
        self.ground_speed_cmd = 0.0  # a boat starts at rest and speeds up at ATC_ACCEL_MAX
        self._target_carry_m = 0.0
        self._target_speed = 0.0
        self._last_origin: tuple[float, float] | None = None
        self._target_velocity = (0.0, 0.0)
        self.vx = self.vy = 0.0
        self.seq = 0
        self.done = False
        self.completed = False
        self.end_reason = ""
        self.events: list[tuple[str, int]] = []
        self.notes: list[str] = []
        self._last_target: tuple[float, float] | None = None
        self._no_crosstrack_next = False
        self._nav: _Nav | None = None
        self._loitering = params.vehicle == "boat"  # ArduRover's AUTO starts in Loiter
        #: the fence the vehicle enforces (``sim.fence_guard``), FENCE_ACTION, and the first
        #: breach: (time, x, y, NAV seq, which zone)
        self.fence = fence
        self.fence_action = fence_action
        self.fence_breach: tuple[float, float, float, int, str] | None = None
        self._next_fence_check = 0.0
        self._returning: str | None = None  # RTL after a breach: where to
        first = self._first_leg_target()
        if start_heading_rad is not None:
            self.heading = start_heading_rad
        elif first is not None:
            self.heading = math.atan2(first[1] - self.y, first[0] - self.x)
        else:
            self.heading = 0.0
        self._start_from(1)

    # ------------------------------------------------------------------ mission executor

    def _position(self, item: MissionItem) -> tuple[float, float] | None:
        if item.command == MavCmd.NAV_RETURN_TO_LAUNCH:
            return self.home
        if item.is_global and (item.x != 0.0 or item.y != 0.0):
            return self._xy[item.seq]
        return None

    def _first_leg_target(self) -> tuple[float, float] | None:
        """The first target away from the start: the vehicle starts facing its first leg, as
        SITL does, not a launch waypoint on the spot (a boat's sortie begins at its site)."""
        here = (self.x, self.y)
        return next((p for p in self._targets(1) if math.dist(p, here) > 0.5), None)

    def _first_target(self, start: int) -> tuple[float, float] | None:
        return next(self._targets(start), None)

    def _targets(self, start: int) -> Iterator[tuple[float, float]]:
        """The positioned NAV targets from item ``start`` on (take-offs have none)."""
        for it in self.items[start:]:
            if is_nav(it) and it.command != MavCmd.NAV_TAKEOFF:
                pos = self._position(it)
                if pos is not None:
                    yield pos

    def _start_from(self, index: int) -> None:
        """Run DO commands from ``index`` up to the next NAV command, and start that one."""
        for it in self.items[index:]:
            if not is_nav(it):
                self._do(it)
                continue
            if self._start_nav(it):
                return
        self._finish("mission complete", completed=True)

    def _do(self, item: MissionItem) -> None:
        if item.command != MavCmd.DO_CHANGE_SPEED or item.param2 <= 0:
            return
        if self._loitering:
            self.notes.append(
                f"item {item.seq}: DO_CHANGE_SPEED {item.param2:g} m/s refused (ArduRover is in "
                f"AUTO's Loiter there: before the first waypoint or during a hold); the boat "
                f"keeps {self.speed_cmd:g} m/s"
            )
            return
        if self.params.speed_m_s is None:
            self.speed_cmd = item.param2

    def _start_nav(self, item: MissionItem) -> bool:
        """Set up a NAV command; False if it completes at once (nothing to fly)."""
        p = self.params
        here = (self.x, self.y)
        self.seq = item.seq
        cmd = item.command
        if cmd == MavCmd.NAV_TAKEOFF:
            if p.vehicle != "plane":
                self.notes.append(f"item {item.seq}: NAV_TAKEOFF skipped (boats do not take off)")
                return False
            self._nav = _Nav("takeoff", item.seq, alt_m=item.z)
            return True
        target = self._position(item)
        if cmd == MavCmd.NAV_LAND and p.vehicle == "plane":
            kind = "land"
        elif cmd == MavCmd.NAV_LOITER_UNLIM:
            kind = "loiter"
        elif cmd in _WAYPOINT_LIKE or cmd in (MavCmd.NAV_RETURN_TO_LAUNCH, MavCmd.NAV_LAND):
            kind = "goto"
        else:
            self.notes.append(f"item {item.seq}: NAV command {cmd} is not simulated; skipped")
            return False
        if target is None:
            target = here  # ArduPilot: a waypoint without a location is "here"
        crosstrack = not self._no_crosstrack_next  # first leg: the line from the start point
        self._no_crosstrack_next = False
        origin = self._last_target if self._last_target is not None else here
        alt = 0.0 if kind == "land" else (item.z if p.vehicle == "plane" else 0.0)
        if cmd == MavCmd.NAV_RETURN_TO_LAUNCH and p.vehicle == "plane":
            alt = self.z
        nav = _Nav(kind, item.seq, target, origin, crosstrack, alt_m=alt)
        nav.acceptance_m = self._acceptance(item, nav)
        following = self._first_target(item.seq + 1)
        nav.fast = kind == "goto" and following is not None
        nav.target_s_m, self._target_carry_m = self._target_carry_m, 0.0
        nav.before, nav.after = self._last_origin, following if nav.fast else None
        self._last_origin = origin
        if p.vehicle == "boat":
            nav.leg_speed = _leg_speed(origin, target, self.speed_cmd)
            if nav.fast:
                assert following is not None
                after = _leg_speed(target, following, self.speed_cmd)
                nav.end_speed = min(nav.leg_speed, after) * _corner_share(origin, target, following)
        if cmd == MavCmd.NAV_WAYPOINT and p.vehicle == "boat":
            nav.hold_s = max(0.0, float(int(item.param1)))
        self._nav = nav
        self._loitering = False  # the WP submode
        return True

    def _acceptance(self, item: MissionItem, nav: _Nav) -> float:
        """Distance at which ArduPilot counts this target reached."""
        p = self.params
        if p.vehicle == "boat":
            return p.wp_radius_m
        if nav.kind in ("loiter",) or item.command == MavCmd.NAV_RETURN_TO_LAUNCH:
            return max(p.wp_radius_m, p.turn_radius_m)
        own = int(item.param2) & 0xFF if item.command == MavCmd.NAV_WAYPOINT else 0
        if own > 0:
            return float(own)
        speed = self.speed_cmd
        l1 = p.l1_damping * p.l1_period_s * speed / math.pi
        turn = self._next_turn_deg(item.seq, nav)
        return min(p.wp_radius_m, l1) * min(abs(turn), 90.0) / 90.0

    def _next_turn_deg(self, seq: int, nav: _Nav) -> float:
        nxt = None
        for it in self.items[seq + 1 :]:
            if is_nav(it):
                nxt = self._position(it)
                break
        if nxt is None:
            return 90.0
        a = math.atan2(nav.target[1] - nav.origin[1], nav.target[0] - nav.origin[0])
        b = math.atan2(nxt[1] - nav.target[1], nxt[0] - nav.target[0])
        return math.degrees(abs(_wrap(b - a)))

    def _complete(self, nav: _Nav) -> None:
        self.events.append(("reached", nav.seq))
        if nav.kind == "takeoff":
            self._last_target = (self.x, self.y)
            self._no_crosstrack_next = True
        else:
            self._last_target = nav.target
        self._nav = None
        self._start_from(nav.seq + 1)

    def _finish(self, reason: str, *, completed: bool) -> None:
        self.done = True
        self.completed = completed
        self.end_reason = reason
        self._nav = None
        self.vx = self.vy = 0.0

    def stop(self, reason: str) -> None:
        """End the flight from outside (time limit, disarm)."""
        if not self.done:
            self._finish(reason, completed=False)

    # ------------------------------------------------------------------ dynamics

    def step(self, dt: float) -> None:
        """Advance ``dt`` seconds."""
        self.t += dt
        nav = self._nav
        if self.done or nav is None:
            return
        p = self.params
        if nav.kind == "hold":
            nav.hold_s -= dt
            if nav.hold_s <= 0:
                self._complete(nav)
            return
        wx, wy = p.current_m_s
        h = self.heading
        ch, sh = math.cos(h), math.sin(h)
        boat = p.vehicle == "boat"
        if boat:
            wanted, rate_wanted = self._position_control(nav, dt)
            step = _ACCEL_MAX_M_S2 * dt
            self.ground_speed_cmd += max(-step, min(step, wanted - self.ground_speed_cmd))
            speed = max(self.ground_speed_cmd, 0.05)
            # Through-water speed that gives the commanded ground speed along the heading.
            along = ch * wx + sh * wy
            disc = along * along - (wx * wx + wy * wy) + speed * speed
            v = -along + math.sqrt(disc) if disc > 0 else speed + math.hypot(wx, wy)
            v = min(max(v, 0.05), speed + math.hypot(wx, wy))
        else:
            v = self.speed_cmd
        gx, gy = v * ch + wx, v * sh + wy
        gs = math.hypot(gx, gy)
        if gs < 0.1:
            gx, gy, gs = 0.1 * ch, 0.1 * sh, 0.1
        if boat:
            rate_cmd = rate_wanted
        else:
            rate_cmd = 0.0 if nav.kind == "takeoff" else self._l1_rate(nav, gx, gy, gs, v)
        limit = v / p.turn_radius_m
        rate_cmd = max(-limit, min(limit, rate_cmd))
        if p.turn_lag_s > 0:
            self.rate += (rate_cmd - self.rate) * (1.0 - math.exp(-dt / p.turn_lag_s))
        else:
            self.rate = rate_cmd
        mid = h + 0.5 * self.rate * dt
        self.vx = v * math.cos(mid) + wx
        self.vy = v * math.sin(mid) + wy
        self.x += self.vx * dt
        self.y += self.vy * dt
        self.heading = _wrap(h + self.rate * dt)
        climb = p.climb_rate_m_s * dt
        self.z += max(-climb, min(climb, nav.alt_m - self.z))
        if (
            self.fence is not None
            and self.fence_breach is None
            and self.t >= self._next_fence_check
        ):
            self._next_fence_check = self.t + CHECK_PERIOD_S
            where = self.fence.breach(self.x, self.y)
            if where is not None:
                self._on_breach(where)
                return
        if nav.kind == "takeoff":
            if self.z >= nav.alt_m - 0.01:
                self._complete(nav)
            return
        if self._arrived(nav):
            if self._returning is not None:
                self._finish(self._returning, completed=False)
            elif nav.kind == "land":
                self.events.append(("landed", nav.seq))
                self.z = 0.0
                self._finish("landed", completed=True)
            elif nav.kind == "loiter":
                self._finish(f"holding at item {nav.seq} (unlimited loiter)", completed=True)
            elif nav.hold_s > 0:
                nav.kind = "hold"
                self._loitering = True  # ModeAuto::do_nav_wp: a delay is spent in Loiter
                self.vx = self.vy = 0.0
            else:
                self._complete(nav)

    def _on_breach(self, where: str) -> None:
        """FENCE_ACTION on the first breach (``sim.fence_guard``): go on, stop, or RTL."""
        assert self.fence is not None
        self.fence_breach = (self.t, self.x, self.y, self.seq, where)
        self.events.append(("fence", self.seq))
        action = fence_action_name(self.fence_action)
        said = f"fence breach at item {self.seq} ({where})"
        if action == "report":
            self.notes.append(f"{said}: FENCE_ACTION {self.fence_action} only reports it")
        elif action in ("hold", "disarm"):
            self._finish(f"{said}: {action} (FENCE_ACTION {self.fence_action})", completed=False)
        else:
            target = self.fence.return_point(self.x, self.y, self.home)
            here = (self.x, self.y)
            nav = _Nav("goto", self.seq, target, here, True, alt_m=self.z)
            nav.acceptance_m = self.params.wp_radius_m
            nav.leg_speed = _leg_speed(here, target, self.speed_cmd)
            self._nav = nav
            self._returning = f"{said}: RTL to ({target[0]:.0f}, {target[1]:.0f}) m, reached"

    def _position_control(self, nav: _Nav, dt: float) -> tuple[float, float]:
        """A boat's (ground speed, turn rate) wanted: move its target along the leg and steer
        for it (see the module docstring: AR_WPNav's target, AR_PosControl's law)."""
        ox, oy = nav.origin
        tx, ty = nav.target
        length = math.hypot(tx - ox, ty - oy)
        ux, uy = ((tx - ox) / length, (ty - oy) / length) if length > 1e-6 else (0.0, 0.0)
        speed = self.speed_cmd
        if length > 1e-6:
            left = max(0.0, length - nav.target_s_m)
            self._target_speed = min(
                nav.leg_speed,
                math.sqrt(nav.end_speed**2 + 2.0 * _ACCEL_MAX_M_S2 * left),
                self._target_speed + _ACCEL_MAX_M_S2 * dt,
            )
            track_error = nav.target_s_m - ((self.x - ox) * ux + (self.y - oy) * uy)
            track_speed = self.vx * ux + self.vy * uy
            scale = 0.05 + (track_speed - _PSC_POS_P * track_error) / max(self._target_speed, 0.05)
            advance = self._target_speed * min(1.0, max(0.0, scale)) * dt
            if nav.target_s_m + advance > length and nav.fast:
                self._target_carry_m = nav.target_s_m + advance - length
            nav.target_s_m = min(length, nav.target_s_m + advance)
            target_v = advance / dt if nav.target_s_m < length or nav.fast else 0.0
        else:
            target_v = 0.0
        (px, py), (dx, dy) = self._blended_target(nav, length, ux, uy)
        vtx, vty = target_v * dx, target_v * dy
        last_x, last_y = self._target_velocity
        self._target_velocity = (vtx, vty)
        ax, ay = (vtx - last_x) / dt, (vty - last_y) / dt  # the target's acceleration
        want_x = vtx + _PSC_POS_P * (px - self.x)
        want_y = vty + _PSC_POS_P * (py - self.y)
        wanted = math.hypot(want_x, want_y)
        # Lateral acceleration PSC_VEL_P * (wanted - actual velocity) + the target's own
        # (AR_PosControl::update: des_accel = pid_vel(des_vel, vel) + accel_target), across
        # the hull.
        ch, sh = math.cos(self.heading), math.sin(self.heading)
        lateral = -sh * (want_x - self.vx + ax) + ch * (want_y - self.vy + ay)
        rate = lateral / max(math.hypot(self.vx, self.vy), 1.0)
        return min(wanted, speed), rate

    def _blended_target(
        self, nav: _Nav, length: float, ux: float, uy: float
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """The target's position and direction (a vector of length <= 1) with the corners
        blended: ArduRover's S-curve adds the end of one leg to the start of the next within
        max(WP_RADIUS, TURN_RADIUS) of the waypoint (``SCurve::advance_target_along_track``), so
        the target rounds the corner inside it; here, the middle of the path points half a
        blend window behind and ahead, a window of WP_RADIUS either side, at most half of
        each leg at the corner (a leg's S-curve overlaps only its neighbours')."""
        s = nav.target_s_m
        ox, oy = nav.origin
        tx, ty = nav.target
        corner = nav.after if s > 0.5 * length else nav.before
        near = nav.target if s > 0.5 * length else nav.origin
        other = math.dist(corner, near) if corner is not None else 0.0
        window = min(self.params.wp_radius_m, 0.5 * length, 0.5 * other) if other else 0.0
        if window <= 1e-6:
            return (ox + ux * s, oy + uy * s), (ux, uy)

        def along(d: float) -> tuple[float, float]:
            if d <= 0.0:
                if nav.before is None:
                    return ox, oy
                bx, by = nav.before
                back = math.hypot(ox - bx, oy - by)
                f = min(-d, back) / back if back > 1e-9 else 0.0
                return ox + (bx - ox) * f, oy + (by - oy) * f
            if d >= length:
                if nav.after is None:
                    return tx, ty
                ax, ay = nav.after
                ahead = math.hypot(ax - tx, ay - ty)
                f = min(d - length, ahead) / ahead if ahead > 1e-9 else 0.0
                return tx + (ax - tx) * f, ty + (ay - ty) * f
            return ox + ux * d, oy + uy * d

        bx, by = along(s - window)
        ax, ay = along(s + window)
        span = 2.0 * window
        return ((ax + bx) / 2.0, (ay + by) / 2.0), ((ax - bx) / span, (ay - by) / span)

    def _arrived(self, nav: _Nav) -> bool:
        tx, ty = nav.target
        dx, dy = tx - self.x, ty - self.y
        if self.params.vehicle == "boat" and nav.kind == "goto":
            length = math.hypot(tx - nav.origin[0], ty - nav.origin[1])
            if nav.target_s_m < length - 1e-9:
                return False  # AR_WPNav: the S-curve target has not finished the leg
            if nav.fast:
                return True
        if dx * dx + dy * dy <= nav.acceptance_m * nav.acceptance_m:
            return True
        ox, oy = nav.origin
        ax, ay = tx - ox, ty - oy
        leg2 = ax * ax + ay * ay
        if leg2 < 0.001:
            return True  # Location::line_path_proportion: points this close count as passed
        # Past the line through the target square to the leg.
        return (self.x - ox) * ax + (self.y - oy) * ay >= leg2

    def _l1_rate(self, nav: _Nav, gx: float, gy: float, gs: float, v: float) -> float:
        """Turn rate the L1 controller asks for (rad/s, + counter-clockwise)."""
        p = self.params
        l1 = max(p.l1_damping * p.l1_period_s * gs / math.pi, 0.1)
        px, py = self.x, self.y
        tx, ty = nav.target
        ox, oy = nav.origin if nav.crosstrack else (px, py)
        abx, aby = tx - ox, ty - oy
        ab_len = math.hypot(abx, aby)
        if ab_len < 1e-6:
            abx, aby = tx - px, ty - py
            ab_len = math.hypot(abx, aby)
            if ab_len < 1e-6:
                abx, aby, ab_len = gx, gy, gs
        ux, uy = abx / ab_len, aby / ab_len
        ax, ay = px - ox, py - oy
        dist_a = math.hypot(ax, ay)
        along = ax * ux + ay * uy
        if dist_a > l1 and along / max(dist_a, 1.0) < -0.7071:
            nu = math.atan2(gx * (-ay) - gy * (-ax), gx * (-ax) + gy * (-ay))  # fly to A
        elif along > ab_len + 3.0 * gs:
            bx, by = tx - px, ty - py
            nu = math.atan2(gx * by - gy * bx, gx * bx + gy * by)  # well past B: fly to B
        else:
            nu2 = math.atan2(gx * uy - gy * ux, gx * ux + gy * uy)
            xtrack = ux * ay - uy * ax  # + left of the leg
            sine_nu1 = max(-0.7071, min(0.7071, xtrack / l1))
            nu = nu2 - math.asin(sine_nu1)
        nu = max(-1.5708, min(1.5708, nu))
        k_l1 = 4.0 * p.l1_damping * p.l1_damping
        lat_acc = k_l1 * gs * gs / l1 * math.sin(nu)
        return lat_acc / max(v, 0.1)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _leg_speed(a: tuple[float, float], b: tuple[float, float], speed: float) -> float:
    """The fastest a boat's target runs along the leg a-b: each ArduRover leg is its own speed
    profile from and to rest at ATC_ACCEL_MAX, overlapping its neighbours' (SCurve), so a short
    leg (an arc's chord) peaks near sqrt(accel * length)."""
    return min(speed, math.sqrt(_ACCEL_MAX_M_S2 * math.hypot(b[0] - a[0], b[1] - a[1])))


def _corner_share(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
    """The share of speed kept through the corner at b: two overlapping legs' velocities add
    to cos(turn / 2) of it (SCurve::advance_target_along_track blends them)."""
    turn = _wrap(math.atan2(c[1] - b[1], c[0] - b[0]) - math.atan2(b[1] - a[1], b[0] - a[0]))
    return max(0.0, math.cos(0.5 * turn))


def simulate(
    mission: Mission,
    params: SimParams,
    to_xy: ToXY,
    *,
    record_every_s: float | None = None,
    start_xy: tuple[float, float] | None = None,
    fence: FenceGuard | None = None,
    fence_action: int = 2,
) -> SimResult:
    """Fly ``mission`` with the simulated vehicle, from home (or ``start_xy``: a boat that
    drifted before it was armed), until it ends or times out.

    The track keeps every step (or one sample per ``record_every_s``). Positions are metres in
    the frame of ``to_xy`` (lon, lat -> x, y), e.g. the lake's ``Area.from_lonlat_xy``.
    """
    vehicle = SimVehicle(
        mission, params, to_xy, start_xy=start_xy, fence=fence, fence_action=fence_action
    )
    dt = params.step_s()
    limit = params.time_limit_s
    if limit is None:
        speed = params.speed_m_s or params.cruise_speed_m_s
        limit = 4.0 * _mission_length_m(vehicle) / speed + 600.0
    every = record_every_s or 0.0
    t_rec, x_rec, y_rec, h_rec, s_rec, z_rec = [], [], [], [], [], []
    next_rec = 0.0

    def record() -> None:
        t_rec.append(vehicle.t)
        x_rec.append(vehicle.x)
        y_rec.append(vehicle.y)
        h_rec.append(vehicle.heading)
        s_rec.append(vehicle.seq)
        z_rec.append(vehicle.z)

    record()
    while not vehicle.done:
        if vehicle.t >= limit:
            vehicle.stop(f"time limit of {limit:.0f} s reached")
            break
        vehicle.step(dt)
        if vehicle.t >= next_rec or vehicle.done:
            record()
            next_rec = vehicle.t + every
    track = FlownTrack(
        t_s=np.array(t_rec),
        x_m=np.array(x_rec),
        y_m=np.array(y_rec),
        heading_rad=np.array(h_rec),
        seq=np.array(s_rec),
        alt_m=np.array(z_rec),
        completed=vehicle.completed,
        end_reason=vehicle.end_reason,
        reached=tuple(s for kind, s in vehicle.events if kind == "reached"),
    )
    geometry = mission_geometry(mission, to_xy, require_passes=False)
    _, legs = geometry.cross_track(track)
    clearance = None
    if fence is not None:
        clearance = fence.closest_approach_m(np.column_stack([track.x_m, track.y_m]))
    return SimResult(
        track=track,
        leg_errors=legs,
        notes=tuple(vehicle.notes),
        fence_breach=vehicle.fence_breach,
        fence_clearance_m=clearance,
    )


def _mission_length_m(vehicle: SimVehicle) -> float:
    """Length of the mission's legs from home (metres), to size the default time limit."""
    total, last = 0.0, vehicle.home
    for it in vehicle.items[1:]:
        if is_nav(it):
            pos = vehicle._position(it)
            if pos is not None:
                total += math.hypot(pos[0] - last[0], pos[1] - last[1])
                last = pos
    return max(total, 1.0)
