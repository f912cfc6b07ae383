"""Plan every shared lake at 285 m and 60 m swath (turn radius 30 m): figures and where time goes.

    python bench/plan_lakes.py [--swaths 285,60] [--lakes a,b] [--solver S] [--time-limit S]

Each case runs in a fresh process (peak memory is per case). Prints JSON lines and a table,
writes bench/results/plan_lakes.json and .md.
"""

from __future__ import annotations

import argparse
import json
import time

from _common import in_fresh_process, print_table, shared_lakes, write_results


def plan_case(lake: str, swath: float, radius: float, solver: str, time_limit: float) -> dict:
    from mission_planner.planner import plan

    t0 = time.perf_counter()
    result = plan(
        lake,
        swath_width=swath,
        turn_radius=radius,
        solver=solver,
        time_limit_s=time_limit,
        vehicle="plane",
    )
    s = result.summary.to_dict()
    return {
        "cells": s["cells"],
        "passes": s["passes"],
        "vertices": s["planning_vertices"],
        "total_km": s["total_length_m"] / 1000,
        "coverage_km": s["coverage_length_m"] / 1000,
        "transit_km": s["transit_length_m"] / 1000,
        "transit_share": s["transit_length_m"] / s["total_length_m"],
        "area_over_swath_km": s["area_km2"] * 1e6 / swath / 1000,
        "coverage_fraction": s["coverage_fraction"],
        "wall_s": time.perf_counter() - t0,
        "timings_s": result.timings_s,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--swaths", default="285,60")
    parser.add_argument("--radius", type=float, default=30.0)
    parser.add_argument("--lakes", default="")
    parser.add_argument("--solver", default="native")
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--name", default="plan_lakes")
    args = parser.parse_args()
    lakes = [p for p in shared_lakes() if not args.lakes or p.stem in args.lakes.split(",")]
    rows = []
    for swath in (float(s) for s in args.swaths.split(",")):
        for lake in lakes:
            row = {
                "lake": lake.stem,
                "swath_m": swath,
                "radius_m": args.radius,
                "solver": args.solver,
            }
            row |= in_fresh_process(
                plan_case, str(lake), swath, args.radius, args.solver, args.time_limit
            )
            t = row.pop("timings_s", {})
            for stage in ("angle", "simplify", "decompose", "solve", "verify"):
                row[f"t_{stage}"] = t.get(stage)
            print(json.dumps(row), flush=True)
            rows.append(row)
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_m", "swath m", ".0f"),
            ("cells", "cells", ""),
            ("passes", "passes", ""),
            ("total_km", "total km", ".1f"),
            ("area_over_swath_km", "area/swath km", ".1f"),
            ("transit_share", "transit share", ".3f"),
            ("coverage_fraction", "coverage", ".4f"),
            ("wall_s", "wall s", ".1f"),
            ("t_angle", "angle s", ".1f"),
            ("t_decompose", "decomp s", ".1f"),
            ("t_simplify", "outline s", ".1f"),
            ("t_solve", "solve s", ".1f"),
            ("t_verify", "verify s", ".1f"),
            ("peak_rss_mb", "peak MB", ".0f"),
            ("error", "error", ""),
        ],
    )
    write_results(args.name, rows, table)


if __name__ == "__main__":
    main()
