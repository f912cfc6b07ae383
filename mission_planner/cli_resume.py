"""`mission-planner resume`: a checked mission that finishes an interrupted sortie."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from mission_planner.errors import InvalidOption, LinkError, UnsafePlan

__all__ = ["add_resume_command"]

#: How long to listen for the vehicle's MISSION_CURRENT (it streams it about once a second).
_CURRENT_WAIT_S = 10.0


def add_resume_command(sub: argparse._SubParsersAction) -> None:
    """Register ``resume`` on the main parser's subcommands."""
    p = sub.add_parser(
        "resume",
        help="a mission that goes back to where a sortie stopped, finishes it, and comes home",
        description="From a plan folder: sortie K of its campaign, resumed at the waypoint "
        "before item N (the item the vehicle was heading to, MISSION_CURRENT), so the leg it "
        "was on is flown whole. A boat gets there by water. Writes resume_K.plan/.waypoints/"
        ".geojson, checked as any mission (items, safe water).",
    )
    p.add_argument("plan_dir", help="the folder `mission-planner plan` wrote")
    p.add_argument(
        "--sortie",
        required=True,
        metavar="K",
        help="the sortie to resume: K (one vehicle) or V.K (vehicle V's sortie K)",
    )
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument(
        "--from-item",
        type=int,
        metavar="N",
        help="the item the vehicle was heading to when it stopped",
    )
    where.add_argument(
        "--connection",
        help="read it from the vehicle (which must still hold sortie K): MISSION_CURRENT on "
        "udpin:HOST:PORT, tcp:HOST:PORT or a serial device",
    )
    p.add_argument("--out", default=None, help="output folder (default: PLAN_DIR)")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier resume's files")
    p.set_defaults(func=_run_resume)


def _run_resume(args: argparse.Namespace) -> int:
    from mission_planner.campaign.resume import restart_item, resume_mission
    from mission_planner.fileio import OutputSet
    from mission_planner.mission import MISSION_SUFFIXES, mission_file_text, read_mission
    from mission_planner.mission.build import mission_length_m
    from mission_planner.mission.files import read_mission_safety

    plan_dir = FsPath(args.plan_dir)
    doc = _plan_doc(plan_dir)
    vehicle, number = _sortie_number(args.sortie)
    stem = _sortie_stem(doc, vehicle, number)
    mission = read_mission(plan_dir / f"{stem}.waypoints")
    outputs = OutputSet(args.out or plan_dir, overwrite=args.overwrite)
    name = f"resume_{args.sortie}"
    for suffix in MISSION_SUFFIXES:
        outputs.add(name + suffix, b"")
    outputs.check_free()
    current = args.from_item if args.connection is None else _mission_current(args.connection)
    water = _water(doc, mission)
    way = None if water is None else water[1]
    resumed = resume_mission(mission, current, way)
    limit = _item_limit(doc)
    if len(resumed.items) > limit:
        raise UnsafePlan(
            f"the resumed {stem} has {len(resumed.items)} items, more than the {limit} the "
            "vehicle stores; resume it later in the sortie, or plan the rest again"
        )
    if water is not None:
        _check_in_water(resumed, water[0], _arc_tolerance_m(doc))
    fence, rally, _ = read_mission_safety(plan_dir / f"{stem}.plan")
    if fence.zones:
        _check_in_fence(resumed, fence, water[0][0] if water is not None else _area(doc), stem)
    for suffix in MISSION_SUFFIXES:
        outputs.add(name + suffix, mission_file_text(resumed, suffix, fence, rally))
    written = outputs.commit()
    start = restart_item(mission, current)
    length = mission_length_m(resumed.items)
    speed = resumed.speed_m_s or doc["summary"]["speed_m_s"]
    print(
        f"{stem} resumed at item {start} (it was heading to item {current}): "
        f"{len(resumed.items)} items, {length / 1000:.2f} km, {length / speed / 3600:.2f} h "
        f"at {speed:g} m/s"
    )
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _plan_doc(plan_dir: FsPath) -> dict[str, Any]:
    path = plan_dir / "plan.json"
    if not path.is_file():
        raise InvalidOption(f"{plan_dir}: no plan.json (give the folder `plan --out` wrote)")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InvalidOption(f"{path}: not valid JSON (line {exc.lineno})") from None


def _sortie_number(text: str) -> tuple[int | None, int]:
    parts = text.split(".")
    try:
        numbers = [int(p) for p in parts]
    except ValueError:
        raise InvalidOption(f"--sortie {text!r}: expected K or V.K (numbers from 1)") from None
    if len(numbers) > 2 or min(numbers) < 1:
        raise InvalidOption(f"--sortie {text!r}: expected K or V.K (numbers from 1)")
    return (None, numbers[0]) if len(numbers) == 1 else (numbers[0], numbers[1])


def _sortie_stem(doc: dict[str, Any], vehicle: int | None, number: int) -> str:
    """The mission file stem of the sortie, from plan.json's campaign (or the one mission)."""
    campaign = doc["summary"].get("campaign")
    if campaign is None:
        if number != 1 or (vehicle or 1) != 1:
            raise InvalidOption("this plan is one mission, not a campaign: resume --sortie 1")
        return "mission" if doc["summary"]["vehicles"] == 1 else f"vehicle-{vehicle or 1}"
    for s in campaign["sorties"]:
        if s["sortie"] == number and s["vehicle"] == (vehicle or 1):
            return s["files"][0].rsplit(".", 1)[0]
    raise InvalidOption(
        f"the campaign has no sortie {number}"
        + (f" of vehicle {vehicle}" if vehicle else "")
        + f" (it has {len(campaign['sorties'])} sorties)"
    )


def _mission_current(connection: str) -> int:
    """The item the vehicle is heading to, from its MISSION_CURRENT stream."""
    from mission_planner.link import connect
    from mission_planner.link.telemetry import MissionCurrent

    with connect(connection) as client:
        end = time.monotonic() + _CURRENT_WAIT_S
        while time.monotonic() < end:
            event = client.poll_telemetry(max(0.0, end - time.monotonic()))  # type: ignore[attr-defined]
            if isinstance(event, MissionCurrent):
                return int(event.seq)
    raise LinkError(
        f"{connection}: no MISSION_CURRENT in {_CURRENT_WAIT_S:g} s; give --from-item N instead"
    )


def _water(doc: dict[str, Any], mission: Any) -> tuple[Any, Any] | None:
    """A boat's (safe water, way by water) rebuilt from plan.json; None for a plane."""
    summary = doc["summary"]
    if summary["vehicle"] != "boat":
        return None
    from mission_planner.boat import WaterTransits
    from mission_planner.boat.water import make_water
    from mission_planner.campaign.resume import water_way

    area = _area(doc)
    params = doc["parameters"]
    x, y = area.from_lonlat_xy(np.array([mission.home_lon_deg]), np.array([mission.home_lat_deg]))
    water = make_water(
        area.polygon,
        summary["shore_margin_m"],
        params["turn_radius_m"],
        params["swath_width_m"],
        (float(x[0]), float(y[0])),
    )
    transits = WaterTransits(water, params["turn_radius_m"])
    way = water_way(area.from_lonlat_xy, area.to_lonlat, transits.polyline)
    return (area, water), way


def _area(doc: dict[str, Any]) -> Any:
    """The lake plan.json keeps, in its own UTM metres."""
    if "lake" not in doc:
        raise InvalidOption("plan.json has no lake outline (an older plan): plan it again")
    import shapely.geometry
    from shapely.geometry import MultiPolygon

    from mission_planner.geo import Area

    lake = shapely.geometry.shape(doc["lake"])
    lake = lake if isinstance(lake, MultiPolygon) else MultiPolygon([lake])
    return Area.from_lonlat(lake, int(doc["crs"].split(":")[1]))


def _check_in_fence(mission: Any, fence: Any, area: Any, stem: str) -> None:
    """Refuse a resumed mission the sortie's fence would stop (it goes with it, in its .plan)."""
    from mission_planner.geofence.check import check_fence

    if not check_fence(fence, [mission], area.from_lonlat_xy).inside:
        raise UnsafePlan(
            f"the resumed mission leaves {stem}'s fence, which the vehicle would enforce; "
            "resume from another item, or plan the rest again; nothing written"
        )


def _check_in_water(mission: Any, area_water: tuple[Any, Any], arc_tolerance_m: float) -> None:
    """Refuse a resumed boat mission whose straight legs leave safe water (as the plan's
    missions are checked: the arcs' chords may stray 1.5 x the arc tolerance)."""
    from mission_planner.mission.check import LEG_TOLERANCE_M, track_inside

    area, water = area_water
    region = water.safe.buffer(1.5 * arc_tolerance_m + LEG_TOLERANCE_M)
    inside, first = track_inside(mission, area.from_lonlat_xy, region)
    if first is not None:
        lon, lat = area.to_lonlat(np.array([first[0]]), np.array([first[1]]))
        raise UnsafePlan(
            f"the resumed mission's straight legs leave safe water ({100 * inside:.3f} % "
            f"inside; first at {lon[0]:.6f},{lat[0]:.6f}); nothing written"
        )


def _item_limit(doc: dict[str, Any]) -> int:
    """The campaign's item cap, or for a plan's one mission its vehicle profile's."""
    from mission_planner.mission import get_profile

    campaign = doc["summary"].get("campaign")
    if campaign:
        return int(campaign["max_items"])
    return get_profile(doc["summary"]["vehicle"]).max_items


def _arc_tolerance_m(doc: dict[str, Any]) -> float:
    """The campaign's arc tolerance, or for a plan's one mission the default `plan` used."""
    from mission_planner.missions import default_arc_tolerance_m

    summary = doc["summary"]
    campaign = summary.get("campaign")
    if campaign:
        return float(campaign["arc_tolerance_m"])
    return default_arc_tolerance_m(
        doc["parameters"]["swath_width_m"], summary.get("shore_margin_m")
    )
