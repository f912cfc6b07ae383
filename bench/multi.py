"""Several boats on Lake Murray: route clustering (DCRC) against area clustering (DCAC).

    python bench/multi.py [--cases lake_murray_sc:285,lake_murray_sc:120] [--vehicles 5]
                          [--radius 30] [--solver ortools] [--time-limit S] [--workers 2]
                          [--name multi]

For every case (lake, swath) the passes come from the planner's own stages (auto sweep angle),
the launch point is the shore point nearest the first pass (as plan() picks it), and one
single-vehicle tour is solved. Then for K = 1..max: route clustering cuts that tour (its
planning time counts the single tour's graph and solve too), area clustering plans from
scratch; both run their per-vehicle solves on a fresh process pool, as the CLI would.

Figures per row: makespan, total length, makespan / (single-vehicle length / K), planning
time, the Frederickson-Hecht-Kim bound L/K + R (R: the longest launch -> pass -> launch round
trip) with the target makespan <= 1.10 (L/K + R), and the closest approach of two boats
leaving together at 2 m/s (outside 100 m of the launch). Each case runs in a fresh process
(peak memory is per case). Prints JSON lines and a table, writes bench/results/<name>.json/.md
and <name>.png.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from _common import RESULTS, SHARED_GEODATA, in_fresh_process, print_table, write_results

SPEED_M_S = 2.0
LAUNCH_ZONE_M = 100.0
TARGET = 1.10


def run_case(
    lake: str, swath: float, radius: float, max_k: int, solver: str, limit: float, workers: int
) -> dict[str, Any]:

    from mission_planner.coverage.decomposition import decompose
    from mission_planner.coverage.graph import build_problem, steps_from_tour
    from mission_planner.coverage.multi import (
        ProcessExecutor,
        area_clustering,
        min_separation,
        route_clustering,
    )
    from mission_planner.coverage.multi.routes import pass_vertices
    from mission_planner.coverage.passes import make_passes
    from mission_planner.coverage.solvers import solve
    from mission_planner.coverage.types import Pose, Tour
    from mission_planner.geo import load_area
    from mission_planner.planner import choose_outline, choose_sweep_angle, start_point

    area = load_area(SHARED_GEODATA / f"{lake}.geojson")
    sweep = choose_sweep_angle(area, swath, radius)
    outline = choose_outline(area, swath, radius, math.degrees(sweep))
    passes = make_passes(decompose(outline, sweep), swath)
    start = start_point(area, passes, None)

    t0 = time.perf_counter()
    problem = build_problem(passes, start, radius)
    t1 = time.perf_counter()
    solution = solve(problem, solver, time_limit_s=limit, seed=0)
    t2 = time.perf_counter()
    tour = Tour(Pose(*start, 0.0), steps_from_tour(solution.tour), solution.cost)
    coverage = np.array([p.length_m for p in passes])
    single = solution.cost + float(coverage.sum())
    v = pass_vertices(np.arange(len(passes)))
    w = problem.weights
    trip = float(np.max(np.min(w[0, v] + w[v, 0], axis=1) + coverage))
    base_s = t2 - t0
    head = {
        "lake": lake,
        "swath_m": swath,
        "radius_m": radius,
        "passes": len(passes),
        "solver": solver,
        "time_limit_s": limit,
        "single_km": single / 1e3,
        "round_trip_km": trip / 1e3,
        "single_graph_s": t1 - t0,
        "single_solve_s": t2 - t1,
    }
    rows = []
    for k in range(1, max_k + 1):
        for method in ("route", "area"):
            pool = ProcessExecutor(max_workers=workers)
            if method == "route":
                result = route_clustering(
                    passes,
                    start,
                    radius,
                    k,
                    solver=solver,
                    time_limit_s=limit,
                    seed=0,
                    executor=pool,
                    problem=problem,
                    tour=tour,
                )
                planning = base_s + result.planning_time_s
            else:
                result = area_clustering(
                    passes,
                    start,
                    radius,
                    k,
                    solver=solver,
                    time_limit_s=limit,
                    seed=0,
                    executor=pool,
                )
                planning = result.planning_time_s
            covered = sorted(i for veh in result.vehicles for i in veh.pass_indices)
            if covered != list(range(len(passes))):
                raise AssertionError(f"{method} K={k}: passes not covered exactly once")
            sep = min_separation(result.paths, SPEED_M_S, 5.0, ignore_within_m=LAUNCH_ZONE_M)
            bound = single / k + trip
            rows.append(
                head
                | {
                    "method": method,
                    "K": k,
                    "vehicles_used": len(result.vehicles),
                    "makespan_km": result.makespan_m / 1e3,
                    "total_km": result.total_m / 1e3,
                    "makespan_over_ideal": result.makespan_m / (single / k),
                    "fhk_bound_km": bound / 1e3,
                    "makespan_over_bound": result.makespan_m / bound,
                    "target_met": bool(result.makespan_m <= TARGET * bound),
                    "planning_s": planning,
                    "min_separation_m": sep.min_distance_m,
                    "per_vehicle_km": [round(x.total_length_m / 1e3, 2) for x in result.vehicles],
                    "timings_s": result.timings_s,
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    return {"rows": rows}


def plot(rows: list[dict[str, Any]], name: str) -> None:
    cases = sorted({(r["lake"], r["swath_m"]) for r in rows}, key=lambda c: -c[1])
    fig, axes = plt.subplots(1, len(cases), figsize=(6 * len(cases), 4.5), squeeze=False)
    for ax, (lake, swath) in zip(axes[0], cases, strict=True):
        sub = [r for r in rows if r["lake"] == lake and r["swath_m"] == swath]
        ks = sorted({r["K"] for r in sub})
        single = sub[0]["single_km"]
        for method, style in (("route", "o-"), ("area", "s-")):
            got = sorted((r["K"], r["makespan_km"]) for r in sub if r["method"] == method)
            ax.plot(*zip(*got, strict=True), style, label=f"{method} clustering")
        ax.plot(ks, [single / k for k in ks], "k:", label="single / K")
        bound = sorted({(r["K"], r["fhk_bound_km"]) for r in sub})
        ax.plot(*zip(*bound, strict=True), "k--", lw=0.8, label="single / K + round trip")
        ax.set_title(f"{lake}, swath {swath:g} m, {sub[0]['passes']} passes")
        ax.set_xlabel("vehicles K")
        ax.set_ylabel("makespan (km)")
        ax.set_xticks(ks)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(RESULTS / f"{name}.png", dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", default="lake_murray_sc:285,lake_murray_sc:120")
    parser.add_argument("--vehicles", type=int, default=5)
    parser.add_argument("--radius", type=float, default=30.0)
    parser.add_argument("--solver", default="ortools")
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--name", default="multi", help="results file stem in bench/results")
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    for case in args.cases.split(","):
        lake, swath = case.split(":")
        out = in_fresh_process(
            run_case,
            lake,
            float(swath),
            args.radius,
            args.vehicles,
            args.solver,
            args.time_limit,
            args.workers,
            timeout_s=3600,
        )
        if "error" in out:
            row = {"lake": lake, "swath_m": float(swath), "error": out["error"]}
            print(json.dumps(row), flush=True)
            rows.append(row)
            continue
        for row in out["rows"]:
            row["peak_rss_mb"] = out.get("peak_rss_mb")
        rows.extend(out["rows"])
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_m", "swath m", "g"),
            ("passes", "passes", ""),
            ("K", "K", ""),
            ("method", "method", ""),
            ("vehicles_used", "used", ""),
            ("makespan_km", "makespan km", ".1f"),
            ("total_km", "total km", ".1f"),
            ("makespan_over_ideal", "makespan/(L/K)", ".3f"),
            ("makespan_over_bound", "makespan/(L/K+R)", ".3f"),
            ("target_met", "<=1.10", ""),
            ("planning_s", "planning s", ".1f"),
            ("min_separation_m", "min sep m", ".0f"),
            ("peak_rss_mb", "peak MB", ".0f"),
            ("error", "error", ""),
        ],
    )
    write_results(args.name, rows, table)
    if any("error" not in r for r in rows):
        plot([r for r in rows if "error" not in r], args.name)


if __name__ == "__main__":
    main()
