"""Path -> mission items: straights to waypoints, arcs sampled within a chord tolerance.

The path is in metres; ``to_lonlat(x, y)`` (arrays in, arrays out) maps it to degrees only here,
at the MAVLink boundary. Each Dubins arc becomes the fewest equal chords whose sagitta stays
within ``arc_tolerance_m``; then, within one pass or one transit, vertices the polyline can skip
within half that tolerance go (collinear straights collapse into one leg, a shoreline pass's
many small arcs into a few chords), so the waypoints stay within 1.5x the tolerance.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mission_planner.coverage.types import COVERAGE, TRANSIT, Arc, Kind, Path, Straight
from mission_planner.errors import InvalidOption, TooManyItems
from mission_planner.mission.markers import pass_end_tag, pass_start_tag
from mission_planner.mission.mavlink_enums import MavCmd, MavFrame
from mission_planner.mission.profiles import VehicleProfile
from mission_planner.mission.types import Mission, MissionItem, home_item

__all__ = [
    "ToLonLat",
    "TrackPoints",
    "arc_steps",
    "build_items",
    "build_mission",
    "check_item_limit",
    "flown_positions",
    "mission_length_m",
    "track_points",
]

ToLonLat = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

# Largest angle one chord may span, even where the tolerance would allow more: beyond a quarter
# turn two points no longer tell the autopilot which way round the turn goes.
_MAX_CHORD_ANGLE_RAD = math.pi / 2
# Share of the arc tolerance that merging chords may add: a merged leg stays within
# (1 + _MERGE_SHARE) x the tolerance of the path (chord vertices are on it, within tolerance).
_MERGE_SHARE = 0.5
# Vertices closer than this to the line through their neighbours are collinear (metres).
_COLLINEAR_EPS_M = 1e-6


@dataclass(frozen=True)
class TrackPoints:
    """The path as a polyline of vertices (metres) the vehicle is sent to, in order.

    ``kind_in[i]`` is the kind of the piece ending at vertex ``i`` (None for the start) and
    ``kind_out[i]`` that of the piece leaving it (None for the end).
    """

    xy_m: np.ndarray  # (n, 2)
    kind_in: tuple[Kind | None, ...]
    kind_out: tuple[Kind | None, ...]

    def __len__(self) -> int:
        return int(self.xy_m.shape[0])

    @property
    def leg_lengths_m(self) -> np.ndarray:
        """Length of each chord between consecutive vertices, (n-1,)."""
        return np.hypot(*np.diff(self.xy_m, axis=0).T)

    def starts_pass(self, i: int) -> bool:
        """A coverage run begins at vertex ``i``."""
        return self.kind_out[i] == COVERAGE and self.kind_in[i] != COVERAGE

    def ends_pass(self, i: int) -> bool:
        """A coverage run ends at vertex ``i``."""
        return self.kind_in[i] == COVERAGE and self.kind_out[i] != COVERAGE


def arc_steps(radius_m: float, angle_rad: float, tolerance_m: float) -> int:
    """Fewest equal chords for an arc so that each chord's sagitta is <= ``tolerance_m``.

    A chord spanning ``t`` radians departs from the arc by ``r (1 - cos(t / 2))`` at most.
    """
    if tolerance_m <= 0:
        raise InvalidOption(f"arc tolerance must be > 0 m, got {tolerance_m}")
    if angle_rad <= 0:
        return 0
    cos_half = 1.0 - tolerance_m / radius_m
    max_step = 2.0 * math.acos(max(-1.0, cos_half))
    max_step = min(max_step, _MAX_CHORD_ANGLE_RAD)
    return max(1, math.ceil(angle_rad / max_step - 1e-12))


def track_points(path: Path, arc_tolerance_m: float) -> TrackPoints:
    """Vertices of the path's waypoint polyline: straight ends, arc chord ends, collinear merged.

    Before a lead-in (a plane's, see ``Straight.lead_in``) the transit from the last pass is
    not written: the vehicle is sent from that pass's end to the lead-in's start and turns
    there as the autopilot flies it, then aligns on the lead-in (``bench/plane_turns.py``).
    """
    if not path.segments:
        raise InvalidOption("cannot build a mission from an empty path")
    start = path.start
    pts: list[np.ndarray] = [np.array([start.x_m, start.y_m])]
    kinds: list[Kind] = []  # kind of the piece ending at pts[i + 1]
    covered = 1  # points up to the end of the last coverage piece (or the start)
    for seg in path.segments:
        if seg.length_m <= 1e-9:
            continue
        if isinstance(seg, Straight) and seg.lead_in:
            del pts[covered:], kinds[covered - 1 :]
            pts.append(np.array([seg.start.x_m, seg.start.y_m]))
            kinds.append(TRANSIT)
        if isinstance(seg, Straight):
            end = seg.pose_at(seg.length_m)
            pts.append(end[:2])
            kinds.append(seg.kind)
        elif isinstance(seg, Arc):
            n = arc_steps(seg.radius_m, seg.angle_rad, arc_tolerance_m)
            s = np.linspace(0.0, seg.length_m, n + 1)[1:]
            for pose in seg.pose_at(s):
                pts.append(pose[:2])
                kinds.append(seg.kind)
        else:  # pragma: no cover - Segment is a closed union
            raise TypeError(f"unknown path segment {type(seg).__name__}")
        if seg.kind == COVERAGE:
            covered = len(pts)
    xy = np.array(pts, dtype=float)
    keep = _non_collinear(xy, kinds, max(arc_tolerance_m * _MERGE_SHARE, _COLLINEAR_EPS_M))
    xy = xy[keep]
    kept_kinds = [kinds[i - 1] for i in np.flatnonzero(keep)[1:]]
    kind_in: tuple[Kind | None, ...] = (None, *kept_kinds)
    kind_out: tuple[Kind | None, ...] = (*kept_kinds, None)
    return TrackPoints(xy, kind_in, kind_out)


def _non_collinear(xy: np.ndarray, kinds: Sequence[Kind], tolerance_m: float) -> np.ndarray:
    """Mask of vertices to keep: drop those the polyline can skip within ``tolerance_m``.

    A vertex where the kind changes (a pass starts or ends) is always kept. Removal is greedy
    from the last kept vertex: a vertex goes if the leg from the anchor to the next vertex stays
    within the tolerance of every vertex dropped since the anchor. A long run of collinear
    pieces collapses into one leg, and a shoreline pass's many small arcs into a few chords.
    """
    n = xy.shape[0]
    keep = np.ones(n, dtype=bool)
    anchor = 0
    for i in range(1, n - 1):
        if kinds[i - 1] != kinds[i]:
            anchor = i
            continue
        if _leg_fits(xy[anchor], xy[i + 1], xy[anchor + 1 : i + 1], tolerance_m):
            keep[i] = False
        else:
            anchor = i
    return keep


def _leg_fits(a: np.ndarray, c: np.ndarray, between: np.ndarray, tolerance_m: float) -> bool:
    """Every point of ``between`` lies within the tolerance of the segment a-c (and along it)."""
    ac = c - a
    length = math.hypot(ac[0], ac[1])
    rel = between - a
    if length <= _COLLINEAR_EPS_M:
        return bool(np.all(np.hypot(rel[:, 0], rel[:, 1]) <= _COLLINEAR_EPS_M))
    along = (rel @ ac) / length
    cross = np.abs(ac[0] * rel[:, 1] - ac[1] * rel[:, 0]) / length
    return bool(np.all(cross <= tolerance_m) and np.all(along >= 0) and np.all(along <= length))


def check_item_limit(
    count: int,
    max_items: int,
    *,
    arc_tolerance_m: float | None = None,
    limit_name: str = "the vehicle profile's limit",
    at_least: bool = False,
) -> None:
    """Raise TooManyItems naming the count, the limit and how to re-plan within it.

    ``limit_name`` says whose limit it is: no vehicle was asked when planning, so by default
    it is the profile's (655: ArduPilot on 16 KB-storage boards, whose SITL emulates the same).
    """
    if count <= max_items:
        return
    now = f" (now {arc_tolerance_m:g} m)" if arc_tolerance_m is not None else ""
    err = TooManyItems(
        f"the mission has {'at least ' if at_least else ''}{count} items but {limit_name} is "
        f"{max_items} (home included). "
        f"Re-plan: a coarser --arc-tolerance{now}, a larger --swath-width or --turn-radius, or "
        "no --camera-trigger or --pass-markers; fly it as sorties (plan it without "
        "--single-mission: sorties are the default); or, if the autopilot has more mission "
        "storage (32 KB boards: 1312), --max-items N"
    )
    err.count = count  # type: ignore[attr-defined]
    err.limit = max_items  # type: ignore[attr-defined]
    raise err


def _q_deg(v: float) -> float:
    """Degrees on MAVLink's 1e-7 grid, so files, wire and read-back agree exactly."""
    return round(v * 1e7) / 1e7


def _q_alt(v: float) -> float:
    return round(v * 100.0) / 100.0


def build_items(
    points: TrackPoints,
    to_lonlat: ToLonLat,
    profile: VehicleProfile,
    *,
    home_lonlat: tuple[float, float],
    camera_trigger_m: float | None = None,
    land_heading_deg: float | None = None,
    final_heading_rad: float | None = None,
    home_alt_m: float = 0.0,
    pass_markers: bool = False,
    hold_lonlat: tuple[float, float] | None = None,
) -> list[MissionItem]:
    """The item list for one track: home, vehicle preamble, waypoints, sensor and end items.

    Item numbering (``seq``) is final. ``final_heading_rad`` (internal convention, CCW from
    +easting) orients a plane's landing approach when ``land_heading_deg`` is not given.
    ``pass_markers`` puts a JUMP_TAG at each pass start and end (camera triggers already mark
    them), so the mission itself says which legs are passes (see ``mission.markers``).
    A "hold" end holds at ``hold_lonlat`` (default: home).
    """
    if camera_trigger_m is not None and not (
        math.isfinite(camera_trigger_m) and camera_trigger_m > 0
    ):
        raise InvalidOption(f"--camera-trigger must be a distance > 0 m, got {camera_trigger_m}")
    home_lon, home_lat = home_lonlat
    lon, lat = to_lonlat(points.xy_m[:, 0], points.xy_m[:, 1])
    lon = np.asarray(lon, dtype=float)
    lat = np.asarray(lat, dtype=float)
    alt = _q_alt(profile.altitude_m)
    frame = MavFrame.GLOBAL_RELATIVE_ALT
    out: list[MissionItem] = [home_item(_q_deg(home_lat), _q_deg(home_lon), home_alt_m)]

    def add(
        command: int,
        fr: int,
        p: Sequence[float] = (),
        x: float = 0.0,
        y: float = 0.0,
        z: float = 0.0,
    ) -> None:
        p1, p2, p3, p4 = [float(v) for v in p] + [0.0] * (4 - len(p))
        out.append(MissionItem(len(out), int(fr), int(command), 0, 1, p1, p2, p3, p4, x, y, z))

    def waypoint(i: int) -> None:
        add(
            MavCmd.NAV_WAYPOINT,
            frame,
            (0.0, profile.acceptance_radius_m, 0.0, 0.0),
            _q_deg(lat[i]),
            _q_deg(lon[i]),
            alt,
        )

    def trigger(distance_m: float) -> None:
        add(MavCmd.DO_SET_CAM_TRIGG_DIST, MavFrame.MISSION, (distance_m, 0.0, 0.0, 0.0))

    if profile.name == "plane":
        add(
            MavCmd.NAV_TAKEOFF,
            frame,
            (profile.takeoff_pitch_deg,),
            _q_deg(home_lat),
            _q_deg(home_lon),
            alt,
        )
    speed = (profile.speed_type, profile.speed_m_s, -1.0)
    if profile.name == "plane":
        add(MavCmd.DO_CHANGE_SPEED, MavFrame.MISSION, speed)

    # A boat's speed goes after its first waypoint, which is always written (at the start, even
    # where that is home): ArduRover enters AUTO in Loiter (ModeAuto::_enter, boats), and
    # ModeAuto::set_desired_speed hands a DO_CHANGE_SPEED met there to ModeLoiter, which refuses
    # it (Mode::set_desired_speed returns false), so the survey would run at WP_SPEED. Once the
    # first waypoint completes, the submode is WP and AR_WPNav::set_speed_max keeps the speed
    # for every later leg (Rover/mode_auto.cpp, libraries/AR_WPNav/AR_WPNav.cpp).
    boat = profile.name != "plane"
    start_off_home = _distance_m(home_lat, home_lon, lat[0], lon[0]) > profile.acceptance_radius_m
    passes_begun = 0
    for i in range(len(points)):
        if i > 0 or start_off_home or boat:
            waypoint(i)
        if i == 0 and boat:
            add(MavCmd.DO_CHANGE_SPEED, MavFrame.MISSION, speed)
        if camera_trigger_m is not None:
            if points.ends_pass(i):
                trigger(0.0)
            if points.starts_pass(i):
                trigger(camera_trigger_m)
        elif pass_markers:
            if points.ends_pass(i):
                add(MavCmd.JUMP_TAG, MavFrame.MISSION, (pass_end_tag(passes_begun),))
            if points.starts_pass(i):
                passes_begun += 1
                add(MavCmd.JUMP_TAG, MavFrame.MISSION, (pass_start_tag(passes_begun),))

    end = profile.end
    if end == "rtl":
        add(MavCmd.NAV_RETURN_TO_LAUNCH, MavFrame.MISSION)
    elif end == "hold":
        radius = profile.turn_radius_m if profile.name == "plane" else 0.0
        hold_lon, hold_lat = home_lonlat if hold_lonlat is None else hold_lonlat
        add(
            MavCmd.NAV_LOITER_UNLIM,
            frame,
            (0.0, 0.0, radius, 0.0),
            _q_deg(hold_lat),
            _q_deg(hold_lon),
            alt,
        )
    elif end == "land":
        heading = _approach_heading(
            land_heading_deg, final_heading_rad, home_lat, home_lon, float(lat[-1]), float(lon[-1])
        )
        alat, alon = _offset_deg(home_lat, home_lon, -profile.land_approach_m, heading)
        alat_q, alon_q = _q_deg(alat), _q_deg(alon)
        approach_alt = _q_alt(profile.land_approach_alt_m)
        add(MavCmd.DO_LAND_START, frame, (), alat_q, alon_q, approach_alt)
        add(
            MavCmd.NAV_WAYPOINT,
            frame,
            (0.0, profile.acceptance_radius_m),
            alat_q,
            alon_q,
            approach_alt,
        )
        add(MavCmd.NAV_LAND, frame, (), _q_deg(home_lat), _q_deg(home_lon), 0.0)
    else:  # pragma: no cover - profiles validate their end action
        raise InvalidOption(f"unknown end action {end!r}")
    return out


_EARTH_RADIUS_M = 6_371_008.8


def _approach_heading(
    land_heading_deg: float | None,
    final_heading_rad: float | None,
    home_lat: float,
    home_lon: float,
    last_lat: float,
    last_lon: float,
) -> float:
    """Direction of the landing run (radians CCW from east): the user's, else straight in.

    "Straight in" is from the last track point to home; when the track already ends at home,
    the path's own final heading. The few degrees between grid and true north do not matter
    for an approach line.
    """
    if land_heading_deg is not None:
        return math.pi / 2 - math.radians(land_heading_deg)
    east = math.radians(home_lon - last_lon) * math.cos(math.radians(home_lat))
    north = math.radians(home_lat - last_lat)
    if _EARTH_RADIUS_M * math.hypot(east, north) > 1.0 or final_heading_rad is None:
        return math.atan2(north, east) if (east or north) else 0.0
    return final_heading_rad


def _offset_deg(
    lat: float, lon: float, distance_m: float, heading_rad: float
) -> tuple[float, float]:
    """The point ``distance_m`` along ``heading_rad`` (CCW from east) from lat/lon, locally flat."""
    dn = distance_m * math.sin(heading_rad)
    de = distance_m * math.cos(heading_rad)
    dlat = math.degrees(dn / _EARTH_RADIUS_M)
    dlon = math.degrees(de / (_EARTH_RADIUS_M * math.cos(math.radians(lat))))
    return lat + dlat, lon + dlon


_NAV_TARGETS = frozenset(
    {MavCmd.NAV_WAYPOINT, MavCmd.NAV_LOITER_UNLIM, MavCmd.NAV_LAND, MavCmd.NAV_TAKEOFF}
)


def flown_positions(items: Sequence[MissionItem]) -> list[tuple[float, float]]:
    """(lat, lon) of every place the vehicle is sent, in order: home, each positioned NAV item,
    and home again on RTL. The one reading of "where does this mission go" that the length and
    the coverage checks share."""
    if not items:
        return []
    home = (items[0].x, items[0].y)
    out = [home]
    for it in items[1:]:
        if it.command in _NAV_TARGETS and it.is_global:
            out.append((it.x, it.y))
        elif it.command == MavCmd.NAV_RETURN_TO_LAUNCH:
            out.append(home)
    return out


def mission_length_m(items: Sequence[MissionItem]) -> float:
    """Distance flown from home through every positioned NAV item, and home again on RTL.

    Measured on the items themselves (degrees), so it includes what the track does not: the
    landing approach, and the straight way home that RTL, hold and land all take.
    """
    pts = flown_positions(items)
    return float(sum(_distance_m(*a, *b) for a, b in itertools.pairwise(pts)))


def _distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Short distances on the sphere (equirectangular; exact enough under a few km)."""
    r = _EARTH_RADIUS_M
    dlat = math.radians(lat2 - lat1)
    dlon = math.radians(lon2 - lon1) * math.cos(math.radians((lat1 + lat2) / 2))
    return r * math.hypot(dlat, dlon)


def build_mission(
    path: Path,
    to_lonlat: ToLonLat,
    profile: VehicleProfile,
    *,
    home_lonlat: tuple[float, float],
    arc_tolerance_m: float = 0.3,
    camera_trigger_m: float | None = None,
    max_items: int | None = None,
    land_heading_deg: float | None = None,
    home_alt_m: float = 0.0,
    pass_markers: bool = False,
) -> Mission:
    """A whole mission for ``path`` (metres) on ``profile``; raises TooManyItems over the limit.

    ``home_lonlat`` is the launch point (lon, lat in degrees), written as item 0. ``max_items``
    overrides the profile's limit (``--max-items``). Plane missions take off at home, fly the
    path at ``profile.altitude_m`` and end as ``profile.end`` says (a landing approach along
    ``land_heading_deg``, compass degrees, or along the path's last heading). A "hold" end
    holds where the path ends (home, unless the tour finished elsewhere).
    """
    limit = profile.max_items if max_items is None else max_items
    if limit < 2:
        raise InvalidOption(f"--max-items must be >= 2, got {limit}")
    points = track_points(path, arc_tolerance_m)
    whose = f"the {profile.name} profile's limit" if max_items is None else "--max-items"
    if len(points) > limit:  # over the limit whatever else it holds: no items built at all
        # (a huge path's items would also run past MAVLink's 65,535 sequence numbers)
        check_item_limit(
            len(points) + 1,
            limit,
            arc_tolerance_m=arc_tolerance_m,
            limit_name=whose,
            at_least=True,
        )
    end_lon, end_lat = to_lonlat(points.xy_m[-1:, 0], points.xy_m[-1:, 1])
    items = build_items(
        points,
        to_lonlat,
        profile,
        home_lonlat=home_lonlat,
        camera_trigger_m=camera_trigger_m,
        land_heading_deg=land_heading_deg,
        final_heading_rad=path.end.heading_rad,
        home_alt_m=home_alt_m,
        pass_markers=pass_markers,
        hold_lonlat=(float(np.asarray(end_lon)[0]), float(np.asarray(end_lat)[0])),
    )
    check_item_limit(len(items), limit, arc_tolerance_m=arc_tolerance_m, limit_name=whose)
    return Mission(
        items=tuple(items),
        vehicle=profile.name,
        home_lat_deg=items[0].x,
        home_lon_deg=items[0].y,
        home_alt_m=home_alt_m,
        speed_m_s=profile.speed_m_s,
    )
