"""The `mission-planner` command: parse, call the library, print, exit 2 on any refusal."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections.abc import Sequence

from mission_planner.blind.cli import add_blind_command
from mission_planner.cli_link import add_link_commands, add_mission_options, mission_options
from mission_planner.cli_simulate import add_simulate_command
from mission_planner.coverage.solvers import SOLVERS
from mission_planner.coverage.types import FINISHES
from mission_planner.defaults import CLUSTERING, DEFAULT_SHORE_MARGIN_M
from mission_planner.errors import InvalidOption, MissionPlannerError
from mission_planner.mission import MISSION_SUFFIXES, mission_file_text
from mission_planner.summary import BoatFigures, FleetFigures, PlanSummary, SolveFigures

__all__ = ["build_parser", "main"]

EXIT_REFUSED = 2


def _lonlat(text: str) -> tuple[float, float]:
    try:
        lon, lat = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LON,LAT in degrees, got {text!r}") from None
    return lon, lat


def compass_to_ccw_east_deg(compass_deg: float) -> float:
    """A pass direction in compass degrees (clockwise from north) as the library's degrees
    counter-clockwise from east; passes have no sense of travel, so modulo 180."""
    return (90.0 - compass_deg) % 180.0


def ccw_east_to_compass_deg(ccw_deg: float) -> float:
    """The inverse of :func:`compass_to_ccw_east_deg` (modulo 180)."""
    return (90.0 - ccw_deg) % 180.0


def _angle(text: str) -> float | None:
    if text == "auto":
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or degrees, got {text!r}") from None


def _add_plan_command(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a Dubins coverage path over a lake outline (GeoJSON)",
        description="GeoJSON lake in; path.geojson, plan.json and plan.png out.",
    )
    p.add_argument("lake", help="GeoJSON file: Polygon/MultiPolygon/Feature(Collection), lon/lat")
    p.add_argument("--swath-width", type=float, required=True, help="sensor swath width, m")
    p.add_argument("--turn-radius", type=float, required=True, help="minimum turning radius, m")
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
        help="LON,LAT of the start/end point (default: shore nearest the first pass)",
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
    p.add_argument("--overwrite", action="store_true", help="replace existing files in --out")
    p.add_argument(
        "--json", action="store_true", help="print the summary as JSON instead of a table"
    )
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    add_mission_options(p)
    p.set_defaults(func=_run_plan)


class StageReporter:
    """Progress on stderr: one line per finished stage, the solver's share at most once a second."""

    def __init__(self) -> None:
        self._last = 0.0

    def __call__(self, stage: str, fraction: float) -> None:
        now = time.monotonic()
        if fraction >= 1.0:
            print(f"  {stage:<10} done", file=sys.stderr, flush=True)
        elif now - self._last >= 1.0:
            self._last = now
            print(f"  {stage:<10} {100 * fraction:3.0f} %", file=sys.stderr, flush=True)


def _run_plan(args: argparse.Namespace) -> int:
    from mission_planner.fileio import OutputSet
    from mission_planner.missions import plan_missions
    from mission_planner.output import path_feature_collection, plan_to_json, plot_plan
    from mission_planner.planner import plan

    _check_end_action(args)
    outputs = OutputSet(args.out, overwrite=args.overwrite)
    single = args.vehicles == 1 and not (args.split or args.max_length is not None)
    first = ["mission" + suffix for suffix in MISSION_SUFFIXES] if single else []
    for name in ("path.geojson", "plan.json", "plan.png", *first):
        outputs.add(name, b"")
    outputs.check_free()  # refuse before minutes of work, not after

    progress = None if args.quiet else StageReporter()

    result = plan(
        args.lake,
        swath_width=args.swath_width,
        turn_radius=args.turn_radius,
        angle_deg=None if args.angle is None else compass_to_ccw_east_deg(args.angle),
        start_lonlat=args.start,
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
    )
    produced = plan_missions(result, mission_options(args))  # checked: refuses before writing
    result = dataclasses.replace(result, summary=produced.summary)
    outputs.add("path.geojson", json.dumps(path_feature_collection(result.paths, result.area)))
    outputs.add("plan.json", plan_to_json(result))
    outputs.add("plan.png", plot_plan(result))
    for planned in produced.missions:
        for suffix in MISSION_SUFFIXES:
            outputs.add(planned.stem + suffix, mission_file_text(planned.mission, suffix))
    written = outputs.commit()
    if args.json:
        print(json.dumps(result.summary.to_dict(), indent=1))
    else:
        print(format_summary(result.summary))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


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
        ("total length", f"{s.total_length_m / 1000:.3f} km"),
    ]
    if s.fleet is not None:
        rows += _fleet_rows(s.fleet, s.makespan_m)
    rows += [
        ("estimated time", f"{s.estimated_time_s / 3600:.2f} h at {s.speed_m_s:g} m/s"),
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
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _rounds_row(solve: SolveFigures) -> list[tuple[str, str]]:
    """How the lazy pricing of a boat's (or fenced plane's) transits ended, if it ran."""
    if solve.solve_rounds is None:
        return []
    ended = (
        "converged: the tour uses only priced transits"
        if solve.transits_converged
        else "not converged: the last solve's tour was priced after it, its path is safe"
    )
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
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
