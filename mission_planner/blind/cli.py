"""The ``mission-planner blind`` subcommand: plans with a guaranteed covered region.

``add_blind_command(subparsers)`` registers it; the main CLI turns any MissionPlannerError
into one line on stderr and exit 2. Everything is computed and rendered in memory first and
then written to ``--out`` all-or-nothing (temporary files renamed into place); existing files
are only replaced with ``--overwrite``.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from collections.abc import Callable

from mission_planner.blind.files import (
    CRS_CHOICES,
    ccr_feature_collection,
    load_environment,
    write_files,
)
from mission_planner.blind.graph import Layer
from mission_planner.blind.motion import bound_distance
from mission_planner.blind.pipeline import BlindResult, plan_blind, prepare
from mission_planner.blind.planner import PLANNERS
from mission_planner.blind.simulate import MonteCarloReport, monte_carlo
from mission_planner.errors import InvalidOption, MissionPlannerError

__all__ = ["add_blind_command", "run_blind"]


class GuaranteeViolated(MissionPlannerError):
    """The Monte Carlo check found a run that broke the claimed guarantee (a geometry bug)."""


def _floats(text: str, what: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidOption(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise InvalidOption(f"{what}: expected finite numbers, got {text!r}")
    return vals


def _layers(text: str | None) -> tuple[Layer, ...] | None:
    """Parse ``L:O[:Z],...`` (metres) into layers; None keeps the thesis's, scaled by r / 0.3."""
    if text is None:
        return None
    out = []
    for part in text.split(","):
        vals = _floats(part.replace(":", ","), "--layers")
        if len(vals) not in (2, 3):
            raise InvalidOption(f"--layers: each layer is LENGTH:MAX_OFFSET[:CORNER], got {part!r}")
        out.append(Layer(vals[0], vals[1], vals[2] if len(vals) == 3 else None))
    return tuple(out)


def _theta_name(theta: float) -> str:
    return f"{theta:g}"


def _mc_dict(rep: MonteCarloReport | None) -> dict | None:
    if rep is None:
        return None
    return {
        "runs": rep.runs,
        "violations": rep.violations,
        "state_violations": rep.state_violations,
        "coverage_violations": rep.coverage_violations,
        "union_violations": rep.union_violations,
        "union_runs": rep.union_runs,
        "max_state_error_m": rep.max_state_error_m,
        "max_coverage_excess_m": rep.max_coverage_excess_m,
        "modes": rep.modes,
    }


def _plan_json(
    res: BlindResult, planner: str, env, mc: MonteCarloReport | None, given_start
) -> dict:
    frame = env.frame
    rep = res.plans[planner]
    actions = [math.degrees(a) % 360.0 for a in rep.actions_rad(res.graph)]
    return {
        "theta_max_deg": res.theta_deg,
        "radius": res.radius_m,
        "start": [float(given_start[0]), float(given_start[1])],
        "start_on_boundary": list(frame.to_input_xy(res.start.xy_m)),
        "frame": frame.kind,
        "heading_convention": "degrees counter-clockwise from +x of the metric frame"
        + (" (+x = east at the environment's centroid)" if frame.kind == "lonlat" else ""),
        "planner": planner,
        "actions_deg": actions,
        "n_actions": len(actions),
        "n_round_trips": rep.plan.n_trips,
        "ccr_fraction": rep.ccr_fraction,
        "bound_fraction": res.bound_fraction,
        "ccr_fraction_of_bound": rep.ccr_fraction_of_bound,
        "bound_distance_m": bound_distance(res.radius_m, math.radians(res.theta_deg)),
        "planners": {
            name: {
                "ccr_fraction": p.ccr_fraction,
                "ccr_fraction_of_bound": p.ccr_fraction_of_bound,
                "n_actions": p.n_actions,
                "n_round_trips": p.plan.n_trips,
            }
            for name, p in res.plans.items()
        },
        "graph": {"nodes": res.graph.nodes.size, "edges": res.graph.size},
        "monte_carlo": _mc_dict(mc),
    }


def run_blind(args: argparse.Namespace, *, log: Callable[[str], None] | None = None) -> dict:
    """Plan for every θmax, check, render, and write the outputs; returns a summary."""
    # matplotlib loads only to draw: not for the main parser nor --help
    from mission_planner.blind.report import coverage_plot_png, coverage_table, heatmap_png

    say = log or (lambda _msg: None)
    if not (math.isfinite(args.radius) and args.radius > 0):
        raise InvalidOption(f"--radius must be > 0 m, got {args.radius}")
    thetas = _floats(args.theta_max, "--theta-max")
    for t in thetas:
        if not 0 < t < 45:
            raise InvalidOption(f"--theta-max values must be in (0, 45) degrees, got {t:g}")
    if len(set(map(_theta_name, thetas))) != len(thetas):
        raise InvalidOption(f"--theta-max has repeated values: {args.theta_max}")
    if args.planner not in PLANNERS:
        raise InvalidOption(f"unknown --planner {args.planner!r}; choose one of {sorted(PLANNERS)}")
    if args.mc_runs < 0:
        raise InvalidOption(f"--mc-runs must be >= 0, got {args.mc_runs}")
    given = None
    if args.start is not None:
        vals = _floats(args.start, "--start")
        if len(vals) != 2:
            raise InvalidOption(f"--start takes X,Y, got {args.start!r}")
        given = (vals[0], vals[1])
    env = load_environment(args.environment, crs=args.crs, radius_m=args.radius, start_xy=given)
    if given is None:
        prop = env.properties.get("start_xy_m") or env.properties.get("start")
        if not (isinstance(prop, list) and len(prop) == 2):
            raise InvalidOption(
                f"{env.source}: no --start given and the feature has no 'start_xy_m' property"
            )
        given = (float(prop[0]), float(prop[1]))
    start_m = env.frame.to_metric_xy(given)
    say(f"environment: {env.source} ({env.frame.kind}), area {env.polygon.area:.1f} m^2")
    prepared = prepare(env.polygon, start_m, args.radius, layers=_layers(args.layers))
    planners = tuple(dict.fromkeys([args.planner, *sorted(PLANNERS)]))
    results: list[BlindResult] = []
    files: dict[str, bytes] = {}
    summary = []
    for theta in sorted(thetas):
        res = plan_blind(
            env.polygon,
            start_m,
            radius_m=args.radius,
            theta_deg=theta,
            planners=planners,
            cell_m=args.cell,
            prepared=prepared,
        )
        results.append(res)
        rep = res.plans[args.planner]
        mc = None
        if args.mc_runs:
            mc = monte_carlo(
                res.cspace.boundary,
                res.graph,
                rep.plan,
                res.start.xy_m,
                res.start.edge,
                args.radius,
                runs=args.mc_runs,
                seed=args.seed,
            )
            if mc.violations:
                raise GuaranteeViolated(
                    f"theta_max {theta:g}: the Monte Carlo check found {mc.violations} "
                    f"violations in {mc.runs} runs (a geometry bug; nothing was written)"
                )
        name = _theta_name(theta)
        files[f"plan-{name}.json"] = (
            json.dumps(_plan_json(res, args.planner, env, mc, given), indent=1) + "\n"
        ).encode()
        ccr_doc = ccr_feature_collection(
            rep.ccr,
            env.frame,
            {"theta_max_deg": theta, "radius": args.radius, "planner": args.planner},
        )
        files[f"ccr-{name}.geojson"] = (json.dumps(ccr_doc) + "\n").encode()
        files[f"heatmap-{name}.png"] = heatmap_png(res, args.planner)
        line = (
            f"theta {theta:g}: CCR {rep.ccr_fraction:.1%} of W, "
            f"{rep.ccr_fraction_of_bound:.1%} of the bound ({res.bound_fraction:.1%} of W), "
            f"{rep.n_actions} actions"
            + (f", Monte Carlo {mc.runs} runs: {mc.violations} violations" if mc else "")
        )
        say(line)
        summary.append(line)
    rows = coverage_table(results)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    files["coverage.csv"] = buf.getvalue().encode()
    files["coverage.png"] = coverage_plot_png(results)
    written = write_files(args.out, files, overwrite=args.overwrite)
    say(f"wrote {len(written)} files to {args.out}")
    return {"files": [str(p) for p in written], "rows": rows, "summary": summary}


def _handler(args: argparse.Namespace) -> int:
    log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr))
    out = run_blind(args, log=log)
    for line in out["summary"]:
        print(line)
    return 0


def add_blind_command(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``blind`` on the main CLI's subparsers; returns its parser."""
    p = subparsers.add_parser(
        "blind",
        help="coverage plans for a blind robot (compass + bump sensor) with guaranteed coverage",
        description=(
            "Plan motions 'turn to heading u (error up to ±theta_max), drive until bump' whose "
            "certainly covered region (CCR) is as large as possible, returning to the start. "
            "Writes plan-<θ>.json, ccr-<θ>.geojson and heatmap-<θ>.png per θmax, plus "
            "coverage.csv and coverage.png."
        ),
    )
    p.add_argument("environment", help="GeoJSON polygon (holes = obstacles), metres or lon/lat")
    p.add_argument("--radius", type=float, default=0.3, help="robot radius in metres (0.3)")
    p.add_argument(
        "--theta-max",
        default="0.5,1,2,3",
        help="comma-separated heading error bounds in degrees (0.5,1,2,3)",
    )
    p.add_argument(
        "--start",
        default=None,
        help="X,Y of the start, within r of a wall (input coordinates); default: the "
        "feature's start_xy_m property",
    )
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument(
        "--crs", choices=CRS_CHOICES, default="auto", help="input coordinates (auto: detect)"
    )
    p.add_argument(
        "--planner",
        choices=sorted(PLANNERS),
        default="greedy",
        help="whose actions go into plan-<θ>.json (both are reported)",
    )
    p.add_argument(
        "--cell", type=float, default=None, help="planning raster cell in metres (r / 4)"
    )
    p.add_argument(
        "--mc-runs",
        type=int,
        default=1000,
        help="Monte Carlo runs checking the guarantee per θmax (1000; 0 = skip)",
    )
    p.add_argument(
        "--layers",
        default=None,
        help="node layers LENGTH:MAX_OFFSET[:CORNER],... in metres (default: the thesis's "
        "3:2,2:1,1.5:1,1:0.5,0.5:0.375:2,0.25:0.1:0.3 scaled by radius / 0.3)",
    )
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (0)")
    p.add_argument("--overwrite", action="store_true", help="replace existing output files")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=_handler)
    return p
