"""Lake Murray (13,500-vertex outline) at 285, 120 and 60 m swath: how the tour scales.

    python bench/scale.py [--swaths 285,120,60] [--time-limit S] [--compare-parts]

Per case, in a fresh process: passes, solve mode (dense GTSP or spatial parts), solve time,
peak memory, tour length and the gap to the transit lower bound. With --compare-parts the
120 m case is also solved in parts, to price the decomposition where the dense graph fits.
Writes bench/results/scale.json/.md.
"""

from __future__ import annotations

import argparse
import json
import time

from _common import SHARED_GEODATA, in_fresh_process, print_table, write_results


def case(swath: float, radius: float, limit: float, dense_max: int | None) -> dict:
    from mission_planner.coverage.partition import DENSE_MAX_PASSES
    from mission_planner.planner import plan

    t0 = time.perf_counter()
    result = plan(
        SHARED_GEODATA / "lake_murray_sc.geojson",
        swath_width=swath,
        turn_radius=radius,
        time_limit_s=limit,
        dense_max_passes=DENSE_MAX_PASSES if dense_max is None else dense_max,
        vehicle="plane",
    )
    s = result.summary.to_dict()
    transit, bound = s["transit_length_m"], s["lower_bound_m"]
    return {
        "passes": s["passes"],
        "mode": s["solve_mode"],
        "solve_s": s["solve_time_s"],
        "wall_s": time.perf_counter() - t0,
        "total_km": s["total_length_m"] / 1000,
        "transit_km": transit / 1000,
        "bound_km": bound / 1000,
        "bound_gap_pct": 100 * (transit - bound) / transit,
        "coverage": s["coverage_fraction"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--swaths", default="285,120,60")
    parser.add_argument("--radius", type=float, default=30.0)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--compare-parts", action="store_true")
    args = parser.parse_args()
    rows = []
    runs = [(float(w), None) for w in args.swaths.split(",")]
    if args.compare_parts:
        runs.append((120.0, 1000))
    for swath, dense_max in runs:
        row = {"swath_m": swath, "forced_parts": dense_max is not None}
        row |= in_fresh_process(case, swath, args.radius, args.time_limit, dense_max)
        print(json.dumps(row), flush=True)
        rows.append(row)
    table = print_table(
        rows,
        [
            ("swath_m", "swath m", ".0f"),
            ("passes", "passes", ""),
            ("mode", "mode", ""),
            ("solve_s", "solve s", ".1f"),
            ("wall_s", "wall s", ".1f"),
            ("peak_rss_mb", "peak MB", ".0f"),
            ("total_km", "total km", ".1f"),
            ("transit_km", "transit km", ".1f"),
            ("bound_km", "bound km", ".1f"),
            ("bound_gap_pct", "gap to bound %", ".1f"),
            ("coverage", "coverage", ".4f"),
            ("error", "error", ""),
        ],
    )
    write_results("scale", rows, table)


if __name__ == "__main__":
    main()
