"""The `mission-planner` command: parse, call the library, print, exit 2 on any refusal."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from mission_planner.blind.cli import add_blind_command
from mission_planner.cli_link import add_link_commands, add_mission_options, missions_from_args
from mission_planner.coverage.multi import CLUSTERING
from mission_planner.coverage.solvers import SOLVERS
from mission_planner.errors import MissionPlannerError
from mission_planner.mission import MISSION_SUFFIXES, get_profile, mission_file_text

__all__ = ["build_parser", "main"]

EXIT_REFUSED = 2


def _lonlat(text: str) -> tuple[float, float]:
    try:
        lon, lat = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LON,LAT in degrees, got {text!r}") from None
    return lon, lat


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
        help="pass direction: 'auto' (default) or degrees CCW from east",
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
        "--time-limit", type=float, default=10.0, help="solver time limit, s (default 10)"
    )
    p.add_argument("--seed", type=int, default=0, help="solver seed (default 0)")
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
    from mission_planner.output import path_feature_collection, plan_to_json, plot_plan
    from mission_planner.planner import plan

    outputs = OutputSet(args.out, overwrite=args.overwrite)
    single = args.vehicles == 1 and not (args.split or args.max_length is not None)
    first = ["mission" + suffix for suffix in MISSION_SUFFIXES] if single else []
    for name in ("path.geojson", "plan.json", "plan.png", *first):
        outputs.add(name, b"")
    outputs.check_free()  # refuse before minutes of work, not after

    progress = None if args.quiet else StageReporter()

    speed = args.speed if args.speed is not None else get_profile(args.vehicle).speed_m_s
    result = plan(
        args.lake,
        swath_width=args.swath_width,
        turn_radius=args.turn_radius,
        angle_deg=args.angle,
        start_lonlat=args.start,
        solver=args.solver,
        graph=args.graph,
        time_limit_s=args.time_limit,
        seed=args.seed,
        speed_m_s=speed,
        vehicles=args.vehicles,
        clustering=args.clustering,
        progress=progress,
    )
    outputs.add("path.geojson", json.dumps(path_feature_collection(result.paths, result.area)))
    outputs.add("plan.json", plan_to_json(result))
    outputs.add("plan.png", plot_plan(result))
    for stem, mission in _missions(result, args):
        for suffix in MISSION_SUFFIXES:
            outputs.add(stem + suffix, mission_file_text(mission, suffix))
    written = outputs.commit()
    if args.json:
        print(json.dumps(result.summary, indent=1))
    else:
        print(format_summary(result.summary))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _missions(result: Any, args: argparse.Namespace) -> list[tuple[str, Any]]:
    """(file stem, Mission) for every vehicle and sortie: mission[_k] or vehicle-N[_k]."""
    start = result.tours[0].start
    lon, lat = result.area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    launch = (float(lon[0]), float(lat[0]))
    out = []
    for v, path in enumerate(result.paths, start=1):
        base = "mission" if len(result.paths) == 1 else f"vehicle-{v}"
        missions = missions_from_args(path, result.area.to_lonlat, launch, args)
        for k, mission in enumerate(missions, start=1):
            out.append((base if len(missions) == 1 else f"{base}_{k}", mission))
    return out


def format_summary(s: dict) -> str:
    """The plan's figures as an aligned two-column table (one block per vehicle if several)."""
    status = "optimal" if s["solver_status"] == "optimal" else "best found"
    bound = s.get("lower_bound_m")
    transit = s["transit_length_m"]
    if bound is None:
        bound_text = "none"
    else:
        gap = 100 * (transit - bound) / transit if transit > 0 else 0.0
        bound_text = f"{bound / 1000:.3f} km (the tour is at most {gap:.1f} % above optimal)"
    rows = [
        ("area", f"{s['area_km2']:.3f} km²"),
        ("cells", f"{s['cells']}"),
        ("passes", f"{s['passes']} at {s['sweep_angle_deg']:.1f}° CCW from east"),
        ("coverage length", f"{s['coverage_length_m'] / 1000:.3f} km"),
        ("transit length", f"{transit / 1000:.3f} km ({status}, {s['solver']})"),
        ("transit lower bound", bound_text),
        ("total length", f"{s['total_length_m'] / 1000:.3f} km"),
    ]
    for v in s.get("per_vehicle", []):
        rows.append(
            (
                f"  vehicle {v['vehicle']}",
                f"{v['passes']} passes, coverage {v['coverage_length_m'] / 1000:.3f} km, "
                f"transit {v['transit_length_m'] / 1000:.3f} km, "
                f"total {v['total_length_m'] / 1000:.3f} km, {v['estimated_time_s'] / 3600:.2f} h",
            )
        )
    if s["vehicles"] > 1:
        rows.append(("makespan", f"{s['makespan_m'] / 1000:.3f} km ({s['clustering']} clustering)"))
        sep = s.get("min_separation_m")
        if sep is not None:
            warn = "  WARNING: boats come close" if s["separation_warning"] else ""
            a, b = s["min_separation_vehicles"]
            rows.append(
                (
                    "min separation",
                    f"{sep:.1f} m, vehicles {a} and {b} at t = {s['min_separation_at_s']:.0f} s "
                    f"(all leaving together){warn}",
                )
            )
    rows += [
        ("estimated time", f"{s['estimated_time_s'] / 3600:.2f} h at {s['speed_m_s']:g} m/s"),
        ("verified coverage", f"{100 * s['coverage_fraction']:.3f} %"),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mission-planner",
        description="Shortest Dubins coverage missions from a lake outline to the autopilot.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _add_plan_command(sub)
    add_link_commands(sub)
    add_blind_command(sub)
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
