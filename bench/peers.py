"""Our plans beside Fields2Cover 2.1's on the shared lakes (issue "near-optimal tours", errata).

    python bench/peers.py [--solver native] [--time-limit S] [--lakes a,b]
                          [--targets 1,0.995] [--fast-target 0.995] [--time-share 0.1]
                          [--finish anywhere] [--name peers_native]

F2C's figures are constants measured by the session that filed the issue (F2C 2.1, its
OR-tools route optimizer over swaths, Dubins turns, no headland); F2C itself does not install
here. The goal, per ../shared/errata.md: overhead above the physical limit area / swath at
>= 99.5 % verified coverage, ours <= 0.6x F2C's on each lake; transit <= 0.6x; time <= 0.1x.

Every lake is planned at each ``--targets`` coverage target (1 = exact passes, today's plan;
0.995 = the errata's coverage, passes trimmed by mission_planner.coverage.trim) with
``--time-limit``, and once more at ``--fast-target`` with the solver limit cut so that the
whole plan takes <= ``--time-share`` x F2C's time: the limit is that budget less the plan's
measured non-solver time (from the run before), less a safety margin. Every run is a fresh
process; timings on this shared 2-core machine vary by up to a fifth from run to run, so the
fast run is repeated (``--fast-repeats``, default 3) and the run with the median time is
reported, with all the times beside it. Prints JSON lines and a table, writes
bench/results/<name>.json/.md.

Our tours end where their last pass ends (``--finish anywhere``), as F2C's do: its route
planner, given no start and end point, links every swath end to a dummy depot at zero cost
(``RoutePlannerBase::createCoverageGraph`` in F2C 2.x), so its route has no way out or back.
``--finish start`` measures our closed tours (out from and back to the launch) instead.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import shapely
from _common import SHARED_GEODATA, in_fresh_process, print_table, write_results

# lake: (swath m, turn radius m, F2C total km, F2C transit km, F2C plan time s, F2C outside %)
# source: issue "Near-optimal tours fast" table; Tahoe's total from ../shared/errata.md
F2C = {
    "lake_monticello_sc": (50.0, 15.0, 611.0, 91.8, 34.0, 11.0),
    "lake_jocassee_sc_nc": (50.0, 15.0, 748.9, 135.3, 126.0, 10.9),
    "lake_murray_sc_ne10m": (50.0, 15.0, 3082.0, 124.6, 24.0, 3.3),
    "bodensee_lake_constance": (100.0, 30.0, 5628.0, 436.0, 106.0, 4.0),
    "lake_tahoe_ca_nv": (100.0, 30.0, 4932.0, None, None, None),
    "lake_murray_sc": (50.0, 15.0, None, None, None, None),  # F2C did not finish
}
GOAL = 0.6
#: Kept back from the fast run's budget for timing noise: this many seconds, or this share of
#: the budget if more (runs on this shared 2-core machine vary by a few per cent).
SAFETY_S = 0.3
SAFETY_SHARE = 0.05
#: The shortest solver limit the fast run will use.
MIN_LIMIT_S = 0.2


def run(
    lake: str, swath: float, radius: float, solver: str, limit: float, target: float, finish: str
) -> dict:
    from mission_planner.coverage.verify import path_lines
    from mission_planner.planner import plan

    t0 = time.perf_counter()
    result = plan(
        SHARED_GEODATA / f"{lake}.geojson",
        swath_width=swath,
        turn_radius=radius,
        solver=solver,
        time_limit_s=limit,
        coverage_target=target,
        finish=finish,
        vehicle="plane",
    )
    wall = time.perf_counter() - t0
    s = result.summary.to_dict()
    whole = path_lines(result.path, kind=None)
    outside = shapely.difference(whole, result.area.polygon).length / whole.length
    return {
        "passes": s["passes"],
        "total_km": s["total_length_m"] / 1000,
        "coverage_km": s["coverage_length_m"] / 1000,
        "transit_km": s["transit_length_m"] / 1000,
        "coverage": s["coverage_fraction"],
        "limit_km": s["area_km2"] * 1e6 / swath / 1000,
        "time_s": wall,
        "solve_s": s["solve_time_s"],
        "trim_s": result.timings_s.get("trim", 0.0),
        "trim_rounds": s.get("trim_rounds"),
        "outside_pct": 100 * outside,
    }


def compare(row: dict[str, Any], f2c: tuple) -> dict[str, Any]:
    """Overhead, transit and time against F2C's figures (where F2C has them)."""
    _, _, f_total, f_transit, f_time, f_out = f2c
    if "total_km" not in row:
        return row
    row["overhead_km"] = row["total_km"] - row["limit_km"]
    row["f2c_outside_pct"] = f_out
    if f_total is not None:
        row["f2c_total_km"] = f_total
        row["f2c_overhead_km"] = f_total - row["limit_km"]
        row["overhead_ratio"] = row["overhead_km"] / row["f2c_overhead_km"]
        row["overhead_goal_met"] = bool(row["overhead_ratio"] <= GOAL and row["coverage"] >= 0.995)
    if f_transit is not None:
        row["transit_ratio"] = row["transit_km"] / f_transit
    if f_time is not None:
        row["time_ratio"] = row["time_s"] / f_time
    return row


def fast_limit(previous: dict[str, Any], f_time: float, share: float) -> float:
    """Solver limit that keeps the whole plan within share x F2C's time (from a measured run)."""
    other = previous["time_s"] - previous["solve_s"]
    budget = share * f_time
    return max(MIN_LIMIT_S, budget - other - max(SAFETY_S, SAFETY_SHARE * budget))


def lake_rows(lake: str, args: argparse.Namespace) -> list[dict[str, Any]]:
    f2c = F2C[lake]
    swath, radius, _, _, f_time, _ = f2c
    head = {
        "lake": lake,
        "swath_radius": f"{swath:.0f}/{radius:.0f}",
        "solver": args.solver,
        "finish": args.finish,
    }
    runs = [(t, args.time_limit, "") for t in args.targets]
    rows: list[dict[str, Any]] = []
    for target, limit, tag in runs:
        rows.append(_one(head, f2c, lake, args, limit, target, tag))
    fast_base = next((r for r in rows if r["target"] == args.fast_target and "time_s" in r), None)
    if f_time is not None and fast_base is not None:
        limit = fast_limit(fast_base, f_time, args.time_share)
        repeats = [
            _one(head, f2c, lake, args, limit, args.fast_target, "fast")
            for _ in range(args.fast_repeats)
        ]
        timed = sorted((r for r in repeats if "time_s" in r), key=lambda r: r["time_s"])
        if not timed:
            rows.append(repeats[0])
            return rows
        median = timed[(len(timed) - 1) // 2]
        median["fast_times_s"] = "/".join(f"{r['time_s']:.2f}" for r in timed)
        rows.append(median)
    return rows


def _one(
    head: dict,
    f2c: tuple,
    lake: str,
    args: argparse.Namespace,
    limit: float,
    target: float,
    tag: str,
) -> dict[str, Any]:
    swath, radius = f2c[0], f2c[1]
    row = head | {"target": target, "time_limit_s": limit, "run": f"{target:g} @ {limit:.1f} s"}
    if tag:
        row["run"] += f" ({tag})"
    row |= in_fresh_process(run, lake, swath, radius, args.solver, limit, target, args.finish)
    row = compare(row, f2c)
    print(json.dumps(row), flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--solver", default="native")
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--lakes", default=",".join(F2C))
    parser.add_argument("--targets", default="1,0.995", help="coverage targets, comma-separated")
    parser.add_argument("--fast-target", type=float, default=0.995)
    parser.add_argument("--time-share", type=float, default=0.1, help="of F2C's time, fast run")
    parser.add_argument("--fast-repeats", type=int, default=3, help="fast runs (median time)")
    parser.add_argument(
        "--finish", default="anywhere", help="where our tours end: anywhere (as F2C's) or start"
    )
    parser.add_argument("--name", default=None, help="results stem (default peers_<solver>)")
    args = parser.parse_args()
    args.targets = [float(t) for t in args.targets.split(",")]
    rows = [row for lake in args.lakes.split(",") for row in lake_rows(lake, args)]
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_radius", "swath/radius", ""),
            ("run", "target @ limit", ""),
            ("finish", "finish", ""),
            ("passes", "passes", ""),
            ("limit_km", "area/swath km", ".1f"),
            ("coverage_km", "our coverage km", ".1f"),
            ("total_km", "our total km", ".1f"),
            ("f2c_total_km", "F2C total km", ".1f"),
            ("overhead_km", "our overhead km", ".1f"),
            ("f2c_overhead_km", "F2C overhead km", ".1f"),
            ("overhead_ratio", f"overhead ratio (goal <= {GOAL})", ".2f"),
            ("overhead_goal_met", "met", ""),
            ("transit_km", "our transit km", ".1f"),
            ("transit_ratio", "transit ratio", ".2f"),
            ("time_s", "our time s", ".1f"),
            ("time_ratio", "time ratio", ".3f"),
            ("fast_times_s", "fast runs s", ""),
            ("coverage", "coverage", ".4f"),
            ("outside_pct", "outside %", ".1f"),
            ("peak_rss_mb", "peak MB", ".0f"),
            ("error", "error", ""),
        ],
    )
    write_results(args.name or f"peers_{args.solver}", rows, table)


if __name__ == "__main__":
    main()
