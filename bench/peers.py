"""Our plans beside Fields2Cover 2.1's on the shared lakes (issue "near-optimal tours", errata).

    python bench/peers.py [--solver native] [--time-limit S] [--lakes a,b]

F2C's figures are constants measured by the session that filed the issue (F2C 2.1, its
OR-tools route optimizer over swaths, Dubins turns, no headland); F2C itself does not install
here. The goal, per ../shared/errata.md: overhead above the physical limit area / swath at
>= 99.5 % verified coverage, ours <= 0.6x F2C's on each lake; transit <= 0.6x; time <= 0.1x.
"""

from __future__ import annotations

import argparse
import json
import time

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


def run(lake: str, swath: float, radius: float, solver: str, limit: float) -> dict:
    from mission_planner.planner import plan
    from mission_planner.verify import path_lines

    t0 = time.perf_counter()
    result = plan(
        SHARED_GEODATA / f"{lake}.geojson",
        swath_width=swath,
        turn_radius=radius,
        solver=solver,
        time_limit_s=limit,
    )
    wall = time.perf_counter() - t0
    s = result.summary
    whole = path_lines(result.path, kind=None)
    outside = shapely.difference(whole, result.area.polygon).length / whole.length
    return {
        "passes": s["passes"],
        "total_km": s["total_length_m"] / 1000,
        "transit_km": s["transit_length_m"] / 1000,
        "coverage": s["coverage_fraction"],
        "limit_km": s["area_km2"] * 1e6 / swath / 1000,
        "time_s": wall,
        "outside_pct": 100 * outside,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--solver", default="native")
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--lakes", default=",".join(F2C))
    args = parser.parse_args()
    rows = []
    for lake in args.lakes.split(","):
        swath, radius, f_total, f_transit, f_time, f_out = F2C[lake]
        row = {"lake": lake, "swath_radius": f"{swath:.0f}/{radius:.0f}", "solver": args.solver}
        row |= in_fresh_process(run, lake, swath, radius, args.solver, args.time_limit)
        if "total_km" in row:
            overhead = row["total_km"] - row["limit_km"]
            row["overhead_km"] = overhead
            if f_total is not None:
                row["f2c_total_km"] = f_total
                row["f2c_overhead_km"] = f_total - row["limit_km"]
                row["overhead_ratio"] = overhead / row["f2c_overhead_km"]
            if f_transit is not None:
                row["transit_ratio"] = row["transit_km"] / f_transit
            if f_time is not None:
                row["time_ratio"] = row["time_s"] / f_time
            row["f2c_outside_pct"] = f_out
        print(json.dumps(row), flush=True)
        rows.append(row)
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_radius", "swath/radius", ""),
            ("passes", "passes", ""),
            ("limit_km", "area/swath km", ".1f"),
            ("total_km", "our total km", ".1f"),
            ("f2c_total_km", "F2C total km", ".1f"),
            ("overhead_km", "our overhead km", ".1f"),
            ("f2c_overhead_km", "F2C overhead km", ".1f"),
            ("overhead_ratio", "overhead ratio (goal <= 0.6)", ".2f"),
            ("transit_km", "our transit km", ".1f"),
            ("transit_ratio", "transit ratio", ".2f"),
            ("time_s", "our time s", ".1f"),
            ("time_ratio", "time ratio", ".3f"),
            ("coverage", "coverage", ".4f"),
            ("outside_pct", "outside %", ".1f"),
            ("peak_rss_mb", "peak MB", ".0f"),
            ("error", "error", ""),
        ],
    )
    write_results(f"peers_{args.solver}", rows, table)


if __name__ == "__main__":
    main()
