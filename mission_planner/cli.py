"""The `mission-planner` command: parse, call the library, print, exit 2 on any refusal."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import fnmatch
import json
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from mission_planner.blind.cli import add_blind_command
from mission_planner.cli_batch import add_batch_command
from mission_planner.cli_link import add_link_commands, add_mission_options, mission_options
from mission_planner.cli_progress import StageReporter
from mission_planner.cli_resume import add_resume_command
from mission_planner.cli_sensor import add_swath_options, resolve_swath
from mission_planner.cli_simulate import add_simulate_command
from mission_planner.coverage.solvers import SOLVERS
from mission_planner.coverage.types import FINISHES
from mission_planner.defaults import CLUSTERING, DEFAULT_SHORE_MARGIN_M
from mission_planner.errors import InvalidOption, MissionPlannerError
from mission_planner.mission import MISSION_SUFFIXES, mission_file_text
from mission_planner.mission.geofence import (
    FENCE_STORAGE_BYTES,
    MAX_POLYGON_VERTICES,
    RALLY_MAX_POINTS,
    sd_fence_kb_holding,
)
from mission_planner.summary import (
    BoatFigures,
    CampaignFigures,
    FleetFigures,
    GeofenceFigures,
    PlanSummary,
    SolveFigures,
)

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from mission_planner.fileio import OutputSet
    from mission_planner.geo import Area
    from mission_planner.geofence import SafetyNet
    from mission_planner.missions import MissionOptions, PlannedMissions
    from mission_planner.planner import Plan

__all__ = ["build_parser", "main"]

EXIT_REFUSED = 2


def _lonlat(text: str) -> tuple[float, float]:
    try:
        lon, lat = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LON,LAT in degrees, got {text!r}") from None
    return lon, lat


#: Options whose value is a LON,LAT pair, which may start with a minus sign.
_LONLAT_OPTIONS = ("--start", "--launch")


def _join_negative_lonlat(argv: Sequence[str]) -> list[str]:
    """``--start -81.4,34.2`` as ``--start=-81.4,34.2``: argparse reads a value that starts
    with '-' and is no plain number as another option ("expected one argument")."""
    out: list[str] = []
    it = iter(argv)
    for arg in it:
        if arg in _LONLAT_OPTIONS:
            value = next(it, None)
            if value is None:
                out.append(arg)
                break
            out.append(f"{arg}={value}")
        else:
            out.append(arg)
    return out


def compass_to_ccw_east_deg(compass_deg: float) -> float:
    """A pass direction in compass degrees (clockwise from north) as the library's degrees
    counter-clockwise from east; passes have no sense of travel, so modulo 180."""
    return (90.0 - compass_deg) % 180.0


def ccw_east_to_compass_deg(ccw_deg: float) -> float:
    """The inverse of :func:`compass_to_ccw_east_deg` (modulo 180)."""
    return (90.0 - ccw_deg) % 180.0


def _number_or_auto(unit: str) -> Callable[[str], float | None]:
    """An option's parser: a number of ``unit``, or None for ``auto``."""

    def parse(text: str) -> float | None:
        if text == "auto":
            return None
        try:
            return float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected 'auto' or {unit}, got {text!r}") from None

    return parse


_angle = _number_or_auto("degrees")


def _add_plan_command(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a Dubins coverage path over a lake outline (GeoJSON)",
        description="lake outline in; path.geojson, plan.json, plan.png, plan.html (a map) and "
        "the missions out.",
    )
    p.add_argument(
        "lake",
        help="the lake outline: GeoJSON (Polygon/MultiPolygon/Feature(Collection), lon/lat or a "
        "crs member), or with the gis extra a Shapefile (.shp or .zip), GeoPackage, KML/KMZ or "
        "FlatGeobuf in any CRS",
    )
    p.add_argument(
        "--layer", default=None, metavar="NAME", help="the layer of a GIS file (default: all)"
    )
    p.add_argument(
        "--feature",
        default=None,
        metavar="NAME|INDEX",
        help="plan one water body of a file with many: its index (0 first) or the value of one "
        "of its properties, e.g. a lakes layer's GNIS_NAME (default: every feature)",
    )
    add_swath_options(p)
    p.add_argument(
        "--turn-radius", type=float, required=True, help="the vehicle's minimum turning radius, m"
    )
    p.add_argument(
        "--turn-headroom",
        type=float,
        default=0.0,
        metavar="F",
        help="plan turns this share above --turn-radius, room for the vehicle's tracking error "
        "(default 0: turns at the minimum radius; see README)",
    )
    p.add_argument("--out", default="out", help="output directory (default: out)")
    p.add_argument(
        "--angle",
        type=_angle,
        default=None,
        help="pass direction: 'auto' (default) or compass degrees, clockwise from north, as "
        "QGroundControl's survey angle and --land-heading (0: passes run north-south)",
    )
    p.add_argument(
        "--start",
        type=_lonlat,
        default=None,
        help="LON,LAT of the plan's start/end point (default: the first --launch, else the "
        "shore nearest the first pass)",
    )
    p.add_argument(
        "--launch",
        type=_lonlat,
        action="append",
        default=None,
        metavar="LON,LAT",
        help="a launch site (boat ramp, plane field) sorties start and end at; may be given "
        "several times. Default: the shore point that makes the campaign shortest",
    )
    p.add_argument(
        "--launches",
        default=None,
        metavar="FILE.geojson",
        help="launch sites as GeoJSON Points (with or instead of --launch)",
    )
    p.add_argument(
        "--solver", choices=sorted(SOLVERS), default="native", help="GTSP solver (default native)"
    )
    p.add_argument(
        "--graph",
        default="complete",
        help="graph reduction: complete, specified, alternating, restricted:Z, or A+restricted:Z",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=10.0,
        help="bound on the whole search, s, first-run compiling and every round included; a "
        "boat's transit pricing is timed apart (default 10)",
    )
    p.add_argument("--seed", type=int, default=0, help="solver seed (default 0)")
    p.add_argument(
        "--iterations",
        type=int,
        default=None,
        metavar="N",
        help="bound every solve by N iterations (native perturbations, OR-Tools solutions) "
        "instead of time: with --seed, the same plan on any machine (--time-limit still caps "
        "each solve)",
    )
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        help="vehicle speed, m/s (default: the --vehicle profile's cruise speed)",
    )
    p.add_argument("--vehicles", type=int, default=1, help="number of boats/planes (default 1)")
    p.add_argument(
        "--clustering",
        choices=CLUSTERING,
        default=CLUSTERING[0],
        help="how passes are shared out between vehicles (thesis 4.4; default route)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="several vehicles: solve each vehicle's part on this Dask scheduler's workers "
        "(default: this machine's processes; needs the extra [batch])",
    )
    p.add_argument(
        "--shore-margin",
        type=float,
        default=DEFAULT_SHORE_MARGIN_M,
        metavar="M",
        help="boats: distance the whole path keeps from the shoreline, m "
        f"(default {DEFAULT_SHORE_MARGIN_M:g}: GPS and map error)",
    )
    p.add_argument(
        "--fence",
        default=None,
        metavar="FILE.geojson",
        help="planes: a lon/lat area the whole path (turns and transits too) must stay inside",
    )
    p.add_argument(
        "--stagger-s",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="vehicle k leaves (k - 1) x SECONDS after vehicle 1, for the separation report "
        "(default 0: all together)",
    )
    p.add_argument(
        "--coverage-target",
        type=float,
        default=1.0,
        metavar="F",
        help="least verified coverage, e.g. 0.995: pass ends are shortened and short passes "
        "dropped down to it (default 1: exact passes, every square metre)",
    )
    p.add_argument(
        "--finish",
        choices=FINISHES,
        default="start",
        help="where the tour ends: back at the start (default), or anywhere, where its last "
        "pass ends (the way home is then the end action's; a boat holds there)",
    )
    p.add_argument(
        "--lead-in",
        type=_number_or_auto("metres"),
        default=0.0,
        metavar="M|auto",
        help="planes in free airspace: enter each pass on a straight this long and write only "
        "its start, leaving the turn before it to the autopilot (about a third of the items); "
        "auto: 1.5 L1 distances at the speed (bench/plane_turns.py); default 0, every turn "
        "as waypoints",
    )
    _add_geofence_options(p)
    p.add_argument("--overwrite", action="store_true", help="replace existing files in --out")
    p.add_argument(
        "--json", action="store_true", help="print the summary as JSON instead of a table"
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    add_mission_options(p)
    p.set_defaults(func=_run_plan)


def _add_geofence_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--fence-margin",
        type=float,
        default=None,
        metavar="M",
        help="boats: the geofence lies at least M inside the shore and round each island "
        "(default: half the shore margin); it holds the missions' tracks with clearance",
    )
    p.add_argument(
        "--fence-points",
        type=int,
        default=None,
        metavar="N",
        help="fence points the vehicle stores (default 84: ArduPilot Rover/Plane on boards "
        "with 16 KB storage or more; more with BRD_SD_FENCE); a fence over it is an error",
    )
    p.add_argument(
        "--fence-sd-kb",
        type=int,
        default=None,
        metavar="KB",
        help="the vehicle keeps its fence on its microSD card, BRD_SD_FENCE KB (H7-class "
        "boards; 1 KB: 128 points, 2 KB: 256); fence.param recommends it; a fence over it is "
        "an error",
    )
    p.add_argument(
        "--rally-points",
        type=int,
        default=RALLY_MAX_POINTS,
        metavar="N",
        help=f"most rally points per fence (default {RALLY_MAX_POINTS}, AP_Rally's limit)",
    )
    p.add_argument(
        "--no-fence-recut",
        action="store_true",
        help="fly a sortie whose fence does not fit the vehicle without one (default: cut it "
        "into shorter sorties whose fences fit)",
    )
    p.add_argument(
        "--no-geofence",
        action="store_true",
        help="write no fence, rally points or fence.param (and cut no sortie for a fence)",
    )


def _run_plan(args: argparse.Namespace) -> int:
    from mission_planner.fileio import OutputSet
    from mission_planner.geo import load_area
    from mission_planner.output import path_feature_collection, plan_html, plan_to_json, plot_plan

    derived = resolve_swath(args)  # before the mission options: a camera sets the trigger
    turns = _plan_turn_radius(args)  # before the mission options: they take the radius
    _check_end_action(args)
    if args.scheduler is not None and args.vehicles < 2:
        raise InvalidOption("--scheduler solves a fleet's parts: give --vehicles 2 or more")
    args.launches = _launches(args)
    options = mission_options(args)
    if options.geofence is not None:  # before minutes of work
        options.geofence.check(args.vehicle, args.shore_margin)
    outputs = OutputSet(args.out, overwrite=args.overwrite)
    single = args.vehicles == 1 and args.single_mission
    first = ["mission" + suffix for suffix in MISSION_SUFFIXES] if single else []
    for name in ("path.geojson", "plan.json", "plan.png", "plan.html", *first):
        outputs.add(name, b"")
    outputs.check_free()  # refuse before minutes of work, not after
    start = args.start if args.start is not None or not args.launches else args.launches[0]

    if not (args.quiet or args.json):
        for line in (derived.line if derived else None, turns.line):
            if line:
                print(line, flush=True)
    progress = None if args.quiet else StageReporter()
    lake = load_area(args.lake, layer=args.layer, feature=args.feature)
    with progress.compile_notice() if progress is not None else contextlib.nullcontext():
        result, produced = _plan_and_missions(args, lake, start, progress, options)
    net = produced.net
    summary = produced.summary
    result = dataclasses.replace(result, summary=summary)
    outputs.add("path.geojson", json.dumps(path_feature_collection(result.paths, result.area)))
    extra = turns.record | ({} if derived is None else {"swath_from": derived.record})
    outputs.add("plan.json", plan_to_json(result, extra))
    outputs.add("plan.png", plot_plan(result, campaign=produced.campaign, net=net))
    table = format_summary(result.summary)
    page = plan_html(
        result, produced.missions, campaign=produced.campaign, net=net, summary_text=table
    )
    outputs.add("plan.html", page)
    for planned in produced.missions:
        fenced = None if net is None else net.for_stem(planned.stem)
        fence, rally = (None, ()) if fenced is None else (fenced.fence, fenced.rally)
        for suffix in MISSION_SUFFIXES:
            text = mission_file_text(planned.mission, suffix, fence, rally)
            outputs.add(planned.stem + suffix, text)
    if net is not None:
        _add_net_files(outputs, net, summary.vehicle)
    written = outputs.commit(stale=_MISSION_FILES)
    removed = outputs.removed
    if args.json:
        print(json.dumps(result.summary.to_dict(), indent=1))
    else:
        print(table)
        print(_wrote_text(written))
        if removed:
            print(f"removed {len(removed)} mission files of an earlier run: {removed[0]} ...")
    return 0


@dataclasses.dataclass(frozen=True)
class _Turns:
    """The radius the plan turns at: the line that says so, and what plan.json keeps."""

    line: str | None
    record: dict[str, float]


def _plan_turn_radius(args: argparse.Namespace) -> _Turns:
    """Set ``args.turn_radius`` to the radius turns are planned at: the vehicle's minimum
    (``--turn-radius``) plus ``--turn-headroom``."""
    headroom = args.turn_headroom
    if not (0.0 <= headroom <= 2.0):
        raise InvalidOption(f"--turn-headroom must be a share from 0 to 2, got {headroom:g}")
    vehicle_radius = args.turn_radius
    args.turn_radius = vehicle_radius * (1.0 + headroom)
    record = {"vehicle_turn_radius_m": vehicle_radius, "turn_headroom": headroom}
    if not headroom or not vehicle_radius:
        return _Turns(None, record)
    line = (
        f"turns planned at  {args.turn_radius:g} m: the vehicle's {vehicle_radius:g} m "
        f"+ {100 * headroom:g} % for its tracking error (--turn-headroom)"
    )
    return _Turns(line, record)


def _plan_and_missions(
    args: argparse.Namespace,
    lake: Area,
    start: tuple[float, float] | None,
    progress: StageReporter | None,
    options: MissionOptions,
) -> tuple[Plan, PlannedMissions]:
    """The plan and its checked missions (which refuse before anything is written)."""
    from mission_planner.dask_cluster import fleet_executor
    from mission_planner.missions import plan_missions

    with fleet_executor(args.scheduler) as executor:
        result = _plan(args, lake, start, progress, executor)
    if progress is not None:
        progress("missions", 0.0)  # the sorties, their checks and the fence: minutes on a reservoir
    produced = plan_missions(result, options)
    if progress is not None:
        progress("missions", 1.0)
    return result, produced


def _plan(
    args: argparse.Namespace,
    lake: Area,
    start: tuple[float, float] | None,
    progress: StageReporter | None,
    executor: Executor | None,
) -> Plan:
    from mission_planner.planner import plan

    return plan(
        lake,
        swath_width=args.swath_width,
        turn_radius=args.turn_radius,
        angle_deg=None if args.angle is None else compass_to_ccw_east_deg(args.angle),
        start_lonlat=start,
        solver=args.solver,
        graph=args.graph,
        time_limit_s=args.time_limit,
        seed=args.seed,
        iterations=args.iterations,
        speed_m_s=args.speed,
        vehicles=args.vehicles,
        clustering=args.clustering,
        coverage_target=args.coverage_target,
        stagger_s=args.stagger_s,
        progress=progress,
        vehicle=args.vehicle,
        shore_margin_m=args.shore_margin,
        fence=args.fence,
        finish=args.finish,
        lead_in_m=_lead_in_m(args),
        executor=executor,
    )


def _lead_in_m(args: argparse.Namespace) -> float:
    """``--lead-in`` in metres: ``auto`` (None) is the plane's at its speed."""
    if args.lead_in is not None:
        return args.lead_in
    from mission_planner.mission.profiles import PROFILES, plane_lead_in_m

    if args.vehicle != "plane":
        raise InvalidOption("--lead-in is for planes: a boat's turns must keep to the water")
    return plane_lead_in_m(args.speed if args.speed is not None else PROFILES["plane"].speed_m_s)


def _add_net_files(outputs: OutputSet, net: SafetyNet, vehicle: str) -> None:
    """fence.waypoints and rally.waypoints (``<mission>.fence.waypoints``... per mission),
    as MAVProxy's ``fence load`` and ``rally load`` read them, and fence.param."""
    from mission_planner.geofence import parameter_file_text
    from mission_planner.mission.files import items_waypoints_text
    from mission_planner.mission.geofence import rally_items

    for fenced in net.sets:
        prefix = f"{fenced.stems[0]}." if net.per_mission else ""
        outputs.add(f"{prefix}fence.waypoints", items_waypoints_text(fenced.fence.mission_items()))
        outputs.add(f"{prefix}rally.waypoints", items_waypoints_text(rally_items(fenced.rally)))
    if net.sets:
        outputs.add("fence.param", parameter_file_text(vehicle, net.sd_fence_kb))


#: Mission files of an earlier run that --overwrite removes when this run does not write them.
_MISSION_FILES = (
    *(
        f"{stem}{suffix}"
        for stem in ("mission", "mission_*", "vehicle-*")
        for suffix in MISSION_SUFFIXES
    ),
    *(f"{stem}{kind}.waypoints" for stem in ("", "*.") for kind in ("fence", "rally")),
    "fence.param",
)


def _wrote_text(written: Sequence[object]) -> str:
    """The files written: all of them, or the plan files and a count of the missions'."""
    names = [str(p) for p in written]
    plan_files = [n for n in names if not _is_mission_file(n)]
    missions = len(names) - len(plan_files)
    if missions <= 2 * len(MISSION_SUFFIXES):
        return "wrote " + ", ".join(names)
    fences = any(n.endswith((".param", "fence.waypoints")) for n in names)
    what = "mission and fence files" if fences else "mission files"
    return f"wrote {', '.join(plan_files)} and {missions} {what}"


def _is_mission_file(name: str) -> bool:
    base = name.rsplit("/", 1)[-1]
    return any(fnmatch.fnmatchcase(base, pattern) for pattern in _MISSION_FILES)


def _launches(args: argparse.Namespace) -> tuple[tuple[float, float], ...] | None:
    """The --launch sites, then those of --launches FILE, in order; None if neither."""
    sites = list(args.launch or [])
    if args.launches is not None:
        from mission_planner.geo import load_lonlat, parse_lonlat_points
        from mission_planner.geo.gis_in import POINTS

        sites += parse_lonlat_points(load_lonlat(args.launches, kinds=POINTS))
    return tuple(sites) or None


def _check_end_action(args: argparse.Namespace) -> None:
    """A boat that finishes anywhere holds there: its RTL would drive straight home, over land."""
    if args.finish != "anywhere" or args.vehicle != "boat":
        return
    if args.end == "rtl":
        raise InvalidOption(
            "--end rtl with --finish anywhere: a boat's RTL drives straight home and may cross "
            "land; use --end hold (stay where the survey ends) or --finish start (come back "
            "by water)"
        )
    args.end = "hold"


def format_summary(s: PlanSummary) -> str:
    """The plan's figures as an aligned two-column table (one block per vehicle if several)."""
    solve = s.solve
    status = "optimal" if solve.solver_status == "optimal" else "best found"
    bound = solve.lower_bound_m
    transit = s.transit_length_m
    if bound is None:
        bound_text = "none"
    else:
        # The optimum lies between the bound and the tour: the tour is at most this far above.
        if bound > 0:
            gap = 100 * (transit - bound) / bound
            bound_text = f"{bound / 1000:.3f} km (the tour is at most {gap:.1f} % above optimal)"
        else:
            bound_text = "0 km (no bound above zero: the tour's distance from optimal is unknown)"
        if solve.bound_method:
            bound_text += f"; bound: {solve.bound_method}"
    rows = [
        ("area", f"{s.area_km2:.3f} km²"),
        ("cells", f"{s.cells}"),
        ("passes", f"{s.passes} along {ccw_east_to_compass_deg(s.sweep_angle_deg):.1f}° (compass)"),
        ("coverage length", f"{s.coverage_length_m / 1000:.3f} km"),
        ("transit length", f"{transit / 1000:.3f} km ({status}, {solve.solver})"),
        ("transit lower bound", bound_text),
        *_rounds_row(solve),
        *_length_rows(s),
    ]
    if s.fleet is not None:
        rows += _fleet_rows(s.fleet, s.makespan_m)
    if s.campaign is not None:
        rows += _campaign_rows(s.campaign, s.speed_m_s)
    rows += [
        ("estimated time", _time_text(s)),
        ("verified coverage", f"{100 * s.coverage_fraction:.3f} %" + _target_text(s)),
    ]
    if s.boat is not None:
        rows += _boat_rows(s.boat)
    if s.fence is not None:
        rows.append(("inside fence", f"{100 * s.fence.inside_fence_fraction:.3f} % of the path"))
    if s.vehicles == 1 and s.mission_share_coverage is not None:
        rows.append(("mission coverage", _share_text(s.mission_share_coverage).strip(", ")))
    for need in s.vehicle_parameters or ():
        rows.append(("vehicle needs", f"{need.name} {need.wanted}: {need.why}"))
    if s.geofence is not None:
        rows += _geofence_rows(s.geofence, s.vehicle)
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _geofence_rows(g: GeofenceFigures, vehicle: str) -> list[tuple[str, str]]:
    """The fences, what did not fit, the rally points and the parameters to set."""
    rows = []
    if g.fences:
        points = [f.points for f in g.fences]
        islands = sum(f.islands_fenced for f in g.fences)
        left = sum(f.islands_unfenced for f in g.fences)
        clearance = min(f.clearance_m for f in g.fences)
        where = f"{g.fence_margin_m:g} m inside the shore, " if g.fence_margin_m > 0 else ""
        if g.per_mission:
            what = (
                f"{len(g.fences)} fences, one per mission, {min(points)}-{max(points)} of "
                f"{g.budget_points} points"
            )
        else:
            what = f"one fence for every mission, {points[0]} of {g.budget_points} points"
        isl = (
            f"{islands} island exclusions (nearest the path first)"
            + (f", {left} islands left out for storage" if left else "")
            if islands or left
            else "no islands in it"
        )
        if vehicle != "boat":  # a plane's fence holds its tracks, islands or not
            where, isl = "", "round the tracks by twice the turn radius"
        rows.append(("geofence", f"{what}; {where}{isl}; tracks >= {clearance:.2f} m inside"))
        if g.recut is not None:
            rows.append(
                (
                    "fence re-cut",
                    f"{g.recut[0]} sorties whose fence did not fit were cut into {g.recut[1]} "
                    "shorter ones whose fences do (--no-fence-recut: fly them unfenced"
                    + (
                        "; --fence-sd-kb on a microSD card: fewer cuts"
                        if g.budget_points == FENCE_STORAGE_BYTES // 8
                        else ""
                    )
                    + ")",
                )
            )
        rally = [f.rally_points for f in g.fences]
        reach = min(f.rally_reach_fraction for f in g.fences)
        rows.append(
            (
                "rally points",
                f"{sum(rally)}"
                + (f" ({min(rally)}-{max(rally)} per fence)" if len(rally) > 1 else "")
                + ": the nearest is in a straight line inside the fence from "
                f"{100 * reach:.1f} % of the tracks",
            )
        )
    if g.unfenced:
        worst = max(g.unfenced, key=lambda u: u.points)
        remedy = (
            f"; on a board with a microSD card, --fence-sd-kb "
            f"{sd_fence_kb_holding(worst.storage_bytes)} (BRD_SD_FENCE) fits them"
            if worst.points <= MAX_POLYGON_VERTICES
            else f" (and a polygon's {MAX_POLYGON_VERTICES}): shorter sorties or a nearer --launch"
        )
        rows.append(
            (
                "no fence",
                f"{len(g.unfenced)} missions ({', '.join(u.mission for u in g.unfenced[:4])}"
                f"{' ...' if len(g.unfenced) > 4 else ''}): up to {worst.points} points, over "
                f"the {g.budget_points} the vehicle stores{remedy}",
            )
        )
    if g.fences:
        params = ", ".join(f"{p.name} {p.value:g}" for p in g.parameters)
        rows.append(("set on vehicle", f"{params} (fence.param; upload never sets them)"))
    return rows


def _length_rows(s: PlanSummary) -> list[tuple[str, str]]:
    """The total: the tour's, or a campaign's with every way out and back (the tour apart)."""
    tour = f"{s.total_length_m / 1000:.3f} km"
    if s.campaign is None:
        return [("total length", tour)]
    c = s.campaign
    return [
        ("tour length", f"{tour} (one closed tour, before it is flown as sorties)"),
        (
            "total length",
            f"{c.length_m / 1000:.3f} km in {len(c.sorties)} sorties as written, "
            f"{c.way_length_m / 1000:.3f} km of it out and back",
        ),
    ]


def _time_text(s: PlanSummary) -> str:
    c = s.campaign
    if c is None:
        return f"{s.estimated_time_s / 3600:.2f} h at {s.speed_m_s:g} m/s"
    text = f"{c.duration_s / 3600:.2f} h at {s.speed_m_s:g} m/s, all sorties"
    if s.vehicles > 1:
        text += f"; {c.makespan_s / 3600:.2f} h for the busiest vehicle"
    return text


def _campaign_rows(c: CampaignFigures, speed: float) -> list[tuple[str, str]]:
    """The campaign's totals, its sites and a short schedule (every sortie if few)."""
    rows = [
        ("sorties", f"{len(c.sorties)}: {c.reason}"),
        ("campaign", c.method),
        (
            "sortie limit",
            f"{c.budget_m / 1000:.2f} km ({c.endurance_h:g} h less {100 * c.reserve:g} % "
            f"reserve at {speed:g} m/s), {c.max_items} items",
        ),
    ]
    for site in c.sites:
        how = f"snapped {site.moved_m:.0f} m into the water" if site.given else "chosen: shortest"
        rows.append((f"  site {site.site}", f"{site.lon:.6f},{site.lat:.6f} ({how})"))
    shown = c.sorties if len(c.sorties) <= _SORTIES_LISTED else c.sorties[: _SORTIES_LISTED - 1]
    for t in shown:
        who = f"vehicle {t.vehicle} " if any(u.vehicle > 1 for u in c.sorties) else ""
        rows.append(
            (
                f"  {who}sortie {t.sortie}",
                f"site {t.site}, {t.passes} pass{'' if t.passes == 1 else 'es'}, "
                f"{t.length_m / 1000:.2f} km "
                f"({t.way_length_m / 1000:.2f} out and back), {t.duration_s / 3600:.2f} h, "
                f"{t.items} items, covers {100 * t.share_coverage:.2f} %",
            )
        )
    if len(shown) < len(c.sorties):
        longest = max(t.duration_s for t in c.sorties) / 3600
        shortest = min(t.duration_s for t in c.sorties) / 3600
        rows.append(
            (
                "  ...",
                f"{len(c.sorties) - len(shown)} more in plan.json; sorties run "
                f"{shortest:.2f} to {longest:.2f} h",
            )
        )
    return rows


#: Sorties listed one per line; beyond this, the first ones and a line for the rest.
_SORTIES_LISTED = 12


def _rounds_row(solve: SolveFigures) -> list[tuple[str, str]]:
    """How the lazy pricing of a boat's (or fenced plane's) transits ended, if it ran."""
    if solve.solve_rounds is None:
        return []
    if not solve.transits_converged:
        ended = "not converged: the last solve's tour was priced after it, its path is safe"
    elif solve.transits_closing_round:
        ended = "converged: the tour uses only priced transits (the last solve used no other)"
    else:
        ended = "converged: the tour uses only priced transits"
    return [("transit pricing", f"{solve.solve_rounds} solves, {ended}")]


def _fleet_rows(fleet: FleetFigures, makespan_m: float) -> list[tuple[str, str]]:
    """One row per vehicle, the makespan, the closest approach and the fleet's finish."""
    rows = [
        (
            f"  vehicle {v.vehicle}",
            f"{v.passes} passes, coverage {v.coverage_length_m / 1000:.3f} km, "
            f"transit {v.transit_length_m / 1000:.3f} km, "
            f"total {v.total_length_m / 1000:.3f} km, {v.estimated_time_s / 3600:.2f} h"
            + _share_text(v.mission_share_coverage),
        )
        for v in fleet.per_vehicle
    ]
    rows.append(("makespan", f"{makespan_m / 1000:.3f} km ({fleet.clustering} clustering)"))
    sep = fleet.min_separation_m
    if sep is not None and fleet.min_separation_vehicles is not None:
        warn = "  WARNING: boats come close" if fleet.separation_warning else ""
        a, b = fleet.min_separation_vehicles
        rows.append(
            (
                "min separation",
                f"{sep:.1f} m, vehicles {a} and {b} at t = {fleet.min_separation_at_s:.0f} s "
                f"({_departure_text(fleet.stagger_s)}){warn}",
            )
        )
    if fleet.stagger_s:
        rows.append(("fleet finish", f"{fleet.fleet_finish_s / 3600:.2f} h after vehicle 1 leaves"))
    return rows


def _boat_rows(boat: BoatFigures) -> list[tuple[str, str]]:
    """A boat plan's safety checks and the water it leaves out, piece by piece."""
    inside = boat.inside_safe_water_fraction
    alarm = "" if inside >= 1.0 else "  WARNING: the path leaves safe water"
    rows = [
        (
            "inside safe water",
            f"{100 * inside:.3f} % of the path ({boat.shore_margin_m:g} m margin){alarm}",
        ),
        ("closest to shore", f"{boat.min_shore_distance_m:.1f} m"),
        (
            "reachable coverage",
            f"{100 * boat.reachable_coverage_fraction:.3f} % of the water a boat can reach",
        ),
        (
            "unreachable water",
            f"{boat.unreachable_area_m2 / 1e6:.4f} km² in {len(boat.unreachable)} pieces",
        ),
        (
            "shoreline",
            f"{boat.shoreline_passes} shoreline passes in {boat.shoreline_rings} ring(s); "
            f"{boat.transits_routed} transits routed around land",
        ),
    ]
    for u in boat.unreachable[:_UNREACHABLE_LISTED]:
        rows.append(
            (
                "  unreachable",
                f"{u.area_m2 / 1e6:.4f} km² at {u.lon:.5f},{u.lat:.5f}: {u.reason}",
            )
        )
    if len(boat.unreachable) > _UNREACHABLE_LISTED:
        rows.append(
            (
                "  unreachable",
                f"... {len(boat.unreachable) - _UNREACHABLE_LISTED} more in plan.json",
            )
        )
    return rows


#: Unreachable pieces listed one per line; the rest are in plan.json.
_UNREACHABLE_LISTED = 10


def _share_text(fraction: float | None) -> str:
    if fraction is None:
        return ""
    return f", mission covers {100 * fraction:.3f} % of its passes' area"


def _departure_text(stagger_s: float) -> str:
    if not stagger_s:
        return "all leaving together"
    return f"vehicle k leaving (k - 1) x {stagger_s:g} s after vehicle 1"


def _target_text(s: PlanSummary) -> str:
    if s.coverage_target >= 1.0 or s.trim is None:
        return ""
    target = s.coverage_target
    if s.trim.trim_status != "trimmed":
        return f" (target {100 * target:g} %: passes not trimmed; {s.trim.trim_status})"
    dropped = f", {s.trim.passes_untrimmed - s.passes} short passes dropped"
    return f" (target {100 * target:g} %: pass ends shortened{dropped})"


def _version() -> str:
    """The installed distribution's version (the package metadata, not a copy of it)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mission-planner")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mission-planner",
        description="Shortest Dubins coverage missions from a lake outline to the autopilot.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_plan_command(sub)
    add_link_commands(sub)
    add_blind_command(sub)
    add_simulate_command(sub)
    add_resume_command(sub)
    add_batch_command(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = _join_negative_lonlat(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0) and EXIT_REFUSED
    try:
        return int(args.func(args))
    except MissionPlannerError as exc:
        print(f"mission-planner: error: {exc}", file=sys.stderr)
        return EXIT_REFUSED
    except KeyboardInterrupt:
        print("mission-planner: interrupted; nothing was written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
