"""Mission files: QGroundControl .plan, QGC WPL 110 .waypoints and GeoJSON, written atomically.

Every writer goes through a temporary file in the target folder and ``os.replace``, so a failed
run never leaves a half-written mission behind; ``write_mission_files`` renames only once all
three are complete. Readers take the same formats back (``read_mission`` picks by suffix), so
``upload`` accepts any of them.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path as FsPath
from typing import Any

from mission_planner.errors import InvalidOption
from mission_planner.fileio import write_all_atomic
from mission_planner.mission.geofence import (
    FenceZone,
    Geofence,
    RallyPoint,
    fence_from_items,
    rally_from_items,
)
from mission_planner.mission.mavlink_enums import GLOBAL_FRAMES, MavAutopilot, MavCmd, MavFrame
from mission_planner.mission.profiles import PROFILES
from mission_planner.mission.types import Mission, MissionItem, home_item

__all__ = [
    "MISSION_SUFFIXES",
    "items_waypoints_text",
    "mission_file_text",
    "mission_geojson",
    "plan_json",
    "read_geojson",
    "read_mission",
    "read_mission_safety",
    "read_plan",
    "read_plan_safety",
    "read_waypoint_items",
    "read_waypoints",
    "vehicle_name_for_mav_type",
    "waypoints_text",
    "write_mission_file",
    "write_mission_files",
    "write_missions",
]

MISSION_SUFFIXES: tuple[str, ...] = (".plan", ".waypoints", ".geojson")
_WPL_HEADER = "QGC WPL 110"
_QGC_ALT_RELATIVE = 1  # QGroundControl AltitudeMode values
_QGC_ALT_ABSOLUTE = 2
_QGC_ALT_TERRAIN = 4


def vehicle_name_for_mav_type(mav_type: int) -> str:
    """The profile name for a MAV_TYPE ("boat", "plane"), else ``mav_type_<n>``."""
    for name, profile in PROFILES.items():
        if profile.mav_type == mav_type:
            return name
    return f"mav_type_{mav_type}"


def _mav_type_for(mission: Mission) -> int:
    profile = PROFILES.get(mission.vehicle)
    if profile is not None:
        return int(profile.mav_type)
    if mission.vehicle.startswith("mav_type_"):
        try:
            return int(mission.vehicle.removeprefix("mav_type_"))
        except ValueError:
            pass
    return 0


def _num_or_null(v: float) -> float | None:
    return None if math.isnan(v) else float(v)


def _null_to_nan(v: Any, where: str) -> float:
    if v is None:
        return math.nan
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise InvalidOption(f"{where}: expected a number or null, got {v!r}")
    return float(v)


# ---------------------------------------------------------------------------- .plan (QGC JSON)


def plan_json(
    mission: Mission, fence: Geofence | None = None, rally: Sequence[RallyPoint] = ()
) -> dict[str, Any]:
    """The QGroundControl plan document (``fileType`` "Plan", mission version 2) as a dict,
    with the fence and rally points if given.

    QGC keeps home out of ``items`` (it is ``plannedHomePosition``) and numbers items from 1.
    """
    items = []
    for it in mission.items[1:]:
        entry: dict[str, Any] = {
            "type": "SimpleItem",
            "autoContinue": bool(it.autocontinue),
            "command": int(it.command),
            "doJumpId": int(it.seq),
            "frame": int(it.frame),
            "params": [_num_or_null(p) for p in it.params] + [float(it.x), float(it.y), it.z],
        }
        if it.command in _QGC_ALT_COMMANDS and it.frame in GLOBAL_FRAMES:
            entry["Altitude"] = float(it.z)
            entry["AltitudeMode"] = _qgc_alt_mode(it.frame)
            entry["AMSLAltAboveTerrain"] = None
        items.append(entry)
    speed = mission.speed_m_s
    mission_obj: dict[str, Any] = {
        "version": 2,
        "firmwareType": int(MavAutopilot.ARDUPILOTMEGA),
        "vehicleType": _mav_type_for(mission),
        "globalPlanAltitudeMode": _QGC_ALT_RELATIVE,
        "plannedHomePosition": [mission.home_lat_deg, mission.home_lon_deg, mission.home_alt_m],
        "items": items,
    }
    if speed is not None:
        mission_obj["cruiseSpeed"] = float(speed)
        mission_obj["hoverSpeed"] = float(speed)
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "mission-planner",
        "mission": mission_obj,
        "geoFence": _geofence_json(fence),
        "rallyPoints": {"version": 2, "points": [[p.lat_deg, p.lon_deg, p.alt_m] for p in rally]},
    }


def _geofence_json(fence: Geofence | None) -> dict[str, Any]:
    """QGC's ``geoFence`` (version 2; polygons and circles version 1, as GeoFenceController,
    QGCFencePolygon and QGCFenceCircle load them; vertices [lat, lon])."""
    zones = () if fence is None else fence.zones
    return {
        "version": 2,
        "polygons": [
            {"version": 1, "inclusion": z.inclusion, "polygon": [list(v) for v in z.vertices]}
            for z in zones
            if z.center is None
        ],
        "circles": [
            {
                "version": 1,
                "inclusion": z.inclusion,
                "circle": {"center": list(z.center), "radius": z.radius_m},
            }
            for z in zones
            if z.center is not None
        ],
    }


def read_mission_safety(
    path: str | os.PathLike[str],
) -> tuple[Geofence, tuple[RallyPoint, ...], dict[str, str]]:
    """The fence and rally points that go with a mission file, and the files they came from:
    a .plan's own, else ``<stem>.fence.waypoints`` or ``fence.waypoints`` (and the rally
    files) beside it, as ``plan`` writes them. Empty where there are none."""
    source = FsPath(path)
    if source.suffix.lower() == ".plan":
        fence, rally = read_plan_safety(source)
        return fence, rally, {"fence": source.name, "rally": source.name}
    found: dict[str, list[MissionItem]] = {"fence": [], "rally": []}
    where: dict[str, str] = {}
    for kind, items in found.items():
        for name in (f"{source.stem}.{kind}.waypoints", f"{kind}.waypoints"):
            if (source.parent / name).is_file():
                items += read_waypoint_items(source.parent / name)
                where[kind] = name
                break
    try:
        fence = fence_from_items(found["fence"], where.get("fence", "fence"))
        rally = rally_from_items(found["rally"], where.get("rally", "rally"))
    except ValueError as err:
        raise InvalidOption(str(err)) from None
    return fence, rally, where


def read_plan_safety(path: str | os.PathLike[str]) -> tuple[Geofence, tuple[RallyPoint, ...]]:
    """The fence and rally points a .plan file carries (empty when it has none)."""
    where = os.fspath(path)
    doc = _load_json(where)
    fence = doc.get("geoFence") or {}
    zones: list[FenceZone] = []
    try:
        for poly in fence.get("polygons", []):
            vertices = tuple((float(a), float(o)) for a, o in poly["polygon"])
            zones.append(FenceZone(bool(poly["inclusion"]), vertices))
        for circ in fence.get("circles", []):
            lat, lon = circ["circle"]["center"]
            radius = float(circ["circle"]["radius"])
            zones.append(FenceZone(bool(circ["inclusion"]), center=(lat, lon), radius_m=radius))
        points = tuple(
            RallyPoint(float(p[0]), float(p[1]), float(p[2]))
            for p in (doc.get("rallyPoints") or {}).get("points", [])
        )
    except (KeyError, TypeError, ValueError) as err:
        raise InvalidOption(
            f"{where}: geoFence or rallyPoints not as QGC writes them: {err}"
        ) from None
    return Geofence(tuple(zones)), points


_QGC_ALT_COMMANDS = frozenset(
    {
        MavCmd.NAV_WAYPOINT,
        MavCmd.NAV_LOITER_UNLIM,
        MavCmd.NAV_LOITER_TURNS,
        MavCmd.NAV_LOITER_TIME,
        MavCmd.NAV_LAND,
        MavCmd.NAV_TAKEOFF,
        MavCmd.DO_LAND_START,
    }
)


def _qgc_alt_mode(frame: int) -> int:
    if frame in (MavFrame.GLOBAL, MavFrame.GLOBAL_INT):
        return _QGC_ALT_ABSOLUTE
    if frame in (MavFrame.GLOBAL_TERRAIN_ALT, MavFrame.GLOBAL_TERRAIN_ALT_INT):
        return _QGC_ALT_TERRAIN
    return _QGC_ALT_RELATIVE


def read_plan(path: str | os.PathLike[str]) -> Mission:
    """A Mission from a QGroundControl .plan file (SimpleItems only)."""
    where = os.fspath(path)
    doc = _load_json(where)
    _require(doc, {"fileType": str, "version": int, "mission": dict}, where)
    if doc["fileType"] != "Plan":
        raise InvalidOption(f"{where}: fileType is {doc['fileType']!r}, expected 'Plan'")
    m = doc["mission"]
    _require(
        m, {"items": list, "plannedHomePosition": list, "firmwareType": int}, f"{where}:mission"
    )
    home = m["plannedHomePosition"]
    if len(home) != 3 or not all(isinstance(v, int | float) for v in home):
        raise InvalidOption(f"{where}: plannedHomePosition must be [lat, lon, alt], got {home!r}")
    items: list[MissionItem] = [home_item(float(home[0]), float(home[1]), float(home[2]))]
    for i, entry in enumerate(m["items"]):
        w = f"{where}: mission item {i + 1}"
        if not isinstance(entry, dict):
            raise InvalidOption(f"{w}: expected an object")
        if entry.get("type") != "SimpleItem":
            raise InvalidOption(
                f"{w}: type {entry.get('type')!r} is not supported (only SimpleItem); open the "
                "plan in QGroundControl, let it expand surveys into waypoints and save it again"
            )
        _require(entry, {"command": int, "frame": int, "params": list, "autoContinue": bool}, w)
        params = entry["params"]
        if len(params) != 7:
            raise InvalidOption(f"{w}: params must hold 7 values, got {len(params)}")
        p = [_null_to_nan(v, w) for v in params]
        x, y, z = (0.0 if math.isnan(v) else v for v in p[4:])
        auto = int(entry["autoContinue"])
        items.append(
            _item(len(items), entry["frame"], entry["command"], 0, auto, p[:4], x, y, z, w)
        )
    speed = m.get("cruiseSpeed")
    return Mission(
        items=tuple(items),
        vehicle=vehicle_name_for_mav_type(int(m.get("vehicleType", 0))),
        home_lat_deg=float(home[0]),
        home_lon_deg=float(home[1]),
        home_alt_m=float(home[2]),
        speed_m_s=float(speed) if isinstance(speed, int | float) else None,
    )


def _item(
    seq: int,
    frame: int,
    command: int,
    current: int,
    autocontinue: int,
    p: Sequence[float],
    x: float,
    y: float,
    z: float,
    where: str,
) -> MissionItem:
    try:
        return MissionItem(seq, frame, command, current, autocontinue, *p, x=x, y=y, z=z)
    except ValueError as err:
        raise InvalidOption(f"{where}: {err}") from None


def _load_json(where: str) -> Any:
    try:
        with open(where, encoding="utf-8") as f:
            return json.load(f)
    except OSError as err:
        raise InvalidOption(f"cannot read mission file {where}: {err.strerror}") from None
    except json.JSONDecodeError as err:
        raise InvalidOption(
            f"{where}: not valid JSON (line {err.lineno}, column {err.colno})"
        ) from None


def _require(obj: Any, keys: dict[str, type], where: str) -> None:
    if not isinstance(obj, dict):
        raise InvalidOption(f"{where}: expected a JSON object")
    for key, kind in keys.items():
        if key not in obj:
            raise InvalidOption(f"{where}: missing key {key!r}")
        value = obj[key]
        ok = isinstance(value, kind) and not (kind is int and isinstance(value, bool))
        if kind is int and isinstance(value, float) and value.is_integer():
            ok = True
        if not ok:
            raise InvalidOption(f"{where}: {key!r} must be {kind.__name__}, got {value!r}")


# ---------------------------------------------------------------------- .waypoints (QGC WPL 110)


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.8f}"


def waypoints_text(mission: Mission) -> str:
    """The mission as ``QGC WPL 110`` text: 12 tab-separated columns, 8 decimals."""
    return items_waypoints_text(mission.items)


def items_waypoints_text(items: Sequence[MissionItem]) -> str:
    """Items (a mission's, fence's or rally's) as ``QGC WPL 110`` text."""
    lines = [_WPL_HEADER]
    for it in items:
        cols = [str(it.seq), str(it.current), str(it.frame), str(it.command)]
        cols += [_fmt(p) for p in it.params] + [_fmt(it.x), _fmt(it.y), _fmt(it.z)]
        cols.append(str(it.autocontinue))
        lines.append("\t".join(cols))
    return "\n".join(lines) + "\n"


def read_waypoint_items(path: str | os.PathLike[str]) -> list[MissionItem]:
    """The items of a ``QGC WPL 110`` file, numbered from 0 (a mission's, a fence's, a rally's:
    MAVProxy writes all three alike, the command says which)."""
    where = os.fspath(path)
    try:
        with open(where, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as err:
        raise InvalidOption(f"cannot read mission file {where}: {err.strerror}") from None
    if not lines or lines[0].strip() != _WPL_HEADER:
        first = lines[0].strip() if lines else ""
        raise InvalidOption(f"{where}: first line is {first!r}, expected {_WPL_HEADER!r}")
    items: list[MissionItem] = []
    for lineno, line in enumerate(lines[1:], start=2):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        cols = text.split("\t") if "\t" in text else text.split()
        w = f"{where}:{lineno}"
        if len(cols) != 12:
            raise InvalidOption(f"{w}: {len(cols)} columns, expected 12")
        try:
            seq, current, frame, command = (int(c) for c in cols[:4])
            nums = [float(c) for c in cols[4:11]]
            autocontinue = int(cols[11])
        except ValueError:
            raise InvalidOption(f"{w}: not a mission item line: {text!r}") from None
        if seq != len(items):
            raise InvalidOption(f"{w}: item numbered {seq}, expected {len(items)}")
        items.append(_item(seq, frame, command, current, autocontinue, nums[:4], *nums[4:], w))
    return items


def read_waypoints(path: str | os.PathLike[str]) -> Mission:
    """A Mission from a ``QGC WPL 110`` file (Mission Planner, MAVProxy); item 0 is home."""
    where = os.fspath(path)
    items = read_waypoint_items(path)
    if not items:
        raise InvalidOption(f"{where}: no mission items (not even home)")
    home = items[0]
    return Mission(
        items=tuple(items),
        vehicle="unknown",
        home_lat_deg=home.x,
        home_lon_deg=home.y,
        home_alt_m=home.z,
    )


# ------------------------------------------------------------------------------------ .geojson


def mission_geojson(mission: Mission) -> dict[str, Any]:
    """Items as GeoJSON Points (lossless: every field in properties) plus the track LineString."""
    features: list[dict[str, Any]] = []
    track = [[it.y, it.x] for it in mission.nav_items]
    if len(track) >= 2:
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": track},
                "properties": {"role": "track", "vehicle": mission.vehicle},
            }
        )
    for it in mission.items:
        try:
            name = MavCmd(it.command).name
        except ValueError:
            name = f"MAV_CMD({it.command})"
        geometry = (
            {"type": "Point", "coordinates": [it.y, it.x, it.z]}
            if it.is_global and (it.x != 0.0 or it.y != 0.0)
            else None
        )
        features.append(
            {
                "type": "Feature",
                "geometry": geometry,
                "properties": {
                    "role": "item",
                    "seq": it.seq,
                    "command": it.command,
                    "command_name": name,
                    "frame": it.frame,
                    "current": it.current,
                    "autocontinue": it.autocontinue,
                    "params": [_num_or_null(p) for p in it.params],
                    "x": it.x,
                    "y": it.y,
                    "z": it.z,
                },
            }
        )
    return {
        "type": "FeatureCollection",
        "mission": {
            "vehicle": mission.vehicle,
            "home": [mission.home_lat_deg, mission.home_lon_deg, mission.home_alt_m],
            "speed_m_s": mission.speed_m_s,
            "items": len(mission.items),
        },
        "features": features,
    }


def read_geojson(path: str | os.PathLike[str]) -> Mission:
    """A Mission from the GeoJSON this module writes (item Points carry every field)."""
    where = os.fspath(path)
    doc = _load_json(where)
    _require(doc, {"features": list, "mission": dict}, where)
    meta = doc["mission"]
    _require(meta, {"vehicle": str, "home": list}, f"{where}:mission")
    items: list[MissionItem] = []
    entries = [
        f.get("properties", {})
        for f in doc["features"]
        if isinstance(f, dict) and isinstance(f.get("properties"), dict)
    ]
    for props in sorted((p for p in entries if p.get("role") == "item"), key=_seq_key):
        w = f"{where}: item {props.get('seq')}"
        _require(props, {"seq": int, "command": int, "frame": int, "params": list}, w)
        if len(props["params"]) != 4:
            raise InvalidOption(f"{w}: params must hold 4 values")
        p = [_null_to_nan(v, w) for v in props["params"]]
        xyz = [_null_to_nan(props.get(k, 0.0), w) for k in ("x", "y", "z")]
        if int(props["seq"]) != len(items):
            raise InvalidOption(f"{w}: expected item {len(items)}")
        flags = int(props.get("current", 0)), int(props.get("autocontinue", 1))
        frame, command = int(props["frame"]), int(props["command"])
        items.append(_item(len(items), frame, command, *flags, p, *xyz, w))
    if not items:
        raise InvalidOption(f"{where}: no mission items")
    home = meta["home"]
    speed = meta.get("speed_m_s")
    return Mission(
        items=tuple(items),
        vehicle=meta["vehicle"],
        home_lat_deg=float(home[0]),
        home_lon_deg=float(home[1]),
        home_alt_m=float(home[2]) if len(home) > 2 else 0.0,
        speed_m_s=float(speed) if isinstance(speed, int | float) else None,
    )


def _seq_key(props: dict[str, Any]) -> int:
    seq = props.get("seq")
    return seq if isinstance(seq, int) else -1


# ------------------------------------------------------------------------------- entry points


def read_mission(path: str | os.PathLike[str]) -> Mission:
    """Read a .plan, .waypoints (or .txt) or .geojson mission file, chosen by its suffix."""
    suffix = FsPath(path).suffix.lower()
    if suffix == ".plan":
        return read_plan(path)
    if suffix in (".waypoints", ".txt", ".mission"):
        return read_waypoints(path)
    if suffix in (".geojson", ".json"):
        return read_geojson(path)
    raise InvalidOption(
        f"{os.fspath(path)}: unknown mission file type {suffix!r}; use one of "
        f"{', '.join(MISSION_SUFFIXES)}"
    )


def mission_file_text(
    mission: Mission,
    suffix: str,
    fence: Geofence | None = None,
    rally: Sequence[RallyPoint] = (),
) -> str:
    """The text of ``mission`` in the format ``suffix`` names (.plan, .waypoints, .geojson);
    a .plan carries the fence and rally points too."""
    if suffix == ".plan":
        return json.dumps(plan_json(mission, fence, rally), indent=2, allow_nan=False) + "\n"
    if suffix == ".waypoints":
        return waypoints_text(mission)
    if suffix == ".geojson":
        return json.dumps(mission_geojson(mission), indent=1, allow_nan=False) + "\n"
    raise InvalidOption(f"unknown mission file type {suffix!r}; use one of {MISSION_SUFFIXES}")


def _write_atomically(targets: Iterable[tuple[FsPath, str]]) -> None:
    """Write every (path, text) all-or-nothing (see ``mission_planner.fileio``)."""
    write_all_atomic((target, text.encode("utf-8")) for target, text in targets)


def write_mission_files(
    mission: Mission,
    out_dir: str | os.PathLike[str],
    stem: str = "mission",
    *,
    suffixes: Sequence[str] = MISSION_SUFFIXES,
) -> list[FsPath]:
    """Write ``<stem>.plan``, ``<stem>.waypoints`` and ``<stem>.geojson`` into ``out_dir``."""
    out = FsPath(out_dir)
    targets = [(out / f"{stem}{suffix}", mission_file_text(mission, suffix)) for suffix in suffixes]
    _write_atomically(targets)
    return [t for t, _ in targets]


def write_missions(
    missions: Sequence[Mission], out_dir: str | os.PathLike[str], stem: str = "mission"
) -> list[FsPath]:
    """Write one mission as ``<stem>.*`` or several sorties as ``<stem>_1.*``, ``<stem>_2.*``..."""
    if len(missions) == 1:
        return write_mission_files(missions[0], out_dir, stem)
    out = FsPath(out_dir)
    targets = [
        (out / f"{stem}_{k}{suffix}", mission_file_text(m, suffix))
        for k, m in enumerate(missions, start=1)
        for suffix in MISSION_SUFFIXES
    ]
    _write_atomically(targets)
    return [t for t, _ in targets]


def write_mission_file(mission: Mission, path: str | os.PathLike[str]) -> FsPath:
    """Write one file whose format follows its suffix (.plan, .waypoints, .geojson)."""
    target = FsPath(path)
    _write_atomically([(target, mission_file_text(mission, target.suffix.lower()))])
    return target
