"""The price of staying in the water: boat plans against plane plans of the same lakes.

    python bench/boat.py [--lakes lake_murray_sc,lake_hartwell_sc_ga | all] [--swath 60]
                         [--radius 8] [--margin 5] [--time-limit S] [--name boat]

Per lake and vehicle, in a fresh process: plan length, transit share, verified coverage (of
the whole lake, and for boats of the water a boat can reach), the boat's independent checks
(share of the path inside safe water, closest approach to shore), transits routed around
land, solve rounds (converged, by a closing solve or not), pass counts (straight /
shoreline), unreachable water, wall time per stage and peak memory (a boat's sweep angle
is chosen inside its layout stage, beside the water: no angle figure of its own). The
boat's pricing is split by kind: safe Dubins words (in bulk ahead of the solve, or one by
one), routing round land, and the rest (the neighbours' bounds, bookkeeping). Writes
bench/results/boat.json/.md (``--name`` another file, e.g. for every shared lake).
"""

from __future__ import annotations

import argparse
import json
import time

from _common import SHARED_GEODATA, in_fresh_process, print_table, write_results


def case(lake: str, vehicle: str, swath: float, radius: float, margin: float, limit: float) -> dict:
    from mission_planner.planner import plan

    t0 = time.perf_counter()
    result = plan(
        SHARED_GEODATA / f"{lake}.geojson",
        swath_width=swath,
        turn_radius=radius,
        vehicle=vehicle,
        shore_margin_m=margin,
        time_limit_s=limit,
    )
    s = result.summary.to_dict()
    stages = result.timings_s
    row = {
        "passes": s["passes"],
        "mode": s["solve_mode"],
        "total_km": s["total_length_m"] / 1000,
        "transit_share": s["transit_length_m"] / s["total_length_m"],
        "coverage": s["coverage_fraction"],
        "solve_s": s["solve_time_s"],
        # a boat's angle is chosen inside its layout, on a thread beside the water
        "angle_s": stages.get("angle"),
        "layout_s": stages.get("water", stages.get("passes", 0.0)),
        "solve_stage_s": stages.get("solve", 0.0),
        "verify_s": stages.get("verify", 0.0),
        "wall_s": time.perf_counter() - t0,
    }
    if vehicle == "boat":
        row |= {
            "reachable_coverage": s["reachable_coverage_fraction"],
            "inside_safe": s["inside_safe_water_fraction"],
            "min_shore_m": s["min_shore_distance_m"],
            "routed": s["transits_routed"],
            "failed": s["transits_failed"],
            "rounds": s.get("solve_rounds"),
            "converged": s.get("transits_converged"),
            "pricing_s": s.get("pricing_time_s"),
            "priced": result.transits.priced,
            "word_s": result.transits.word_time_s,
            "routing_s": result.transits.routing_time_s,
            "closing": s.get("transits_closing_round"),
            "shoreline_passes": s["shoreline_passes"],
            "unreachable_km2": s["unreachable_area_m2"] / 1e6,
        }
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lakes", default="lake_murray_sc,lake_hartwell_sc_ga")
    parser.add_argument("--swath", type=float, default=60.0)
    parser.add_argument("--radius", type=float, default=8.0)
    parser.add_argument("--margin", type=float, default=5.0)
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--name", default="boat", help="results file name under bench/results")
    args = parser.parse_args()
    if args.lakes == "all":
        args.lakes = ",".join(sorted(p.stem for p in SHARED_GEODATA.glob("*.geojson")))
    rows = []
    for lake in args.lakes.split(","):
        for vehicle in ("plane", "boat"):
            row = {"lake": lake, "vehicle": vehicle}
            row |= in_fresh_process(
                case, lake, vehicle, args.swath, args.radius, args.margin, args.time_limit
            )
            rows.append(row)
            print(json.dumps(row), flush=True)
        plane, boat = rows[-2], rows[-1]
        if "total_km" in plane and "total_km" in boat:
            boat["vs_plane"] = boat["total_km"] / plane["total_km"]
            boat["wall_vs_plane"] = boat["wall_s"] / plane["wall_s"]
    columns = [
        ("lake", "lake", ""),
        ("vehicle", "vehicle", ""),
        ("passes", "passes", "d"),
        ("shoreline_passes", "shoreline passes", "d"),
        ("total_km", "total km", ".1f"),
        ("vs_plane", "boat / plane", ".3f"),
        ("transit_share", "transit share", ".3f"),
        ("coverage", "lake coverage", ".4f"),
        ("reachable_coverage", "reachable coverage", ".4f"),
        ("inside_safe", "inside safe water", ".4f"),
        ("min_shore_m", "closest to shore m", ".1f"),
        ("routed", "transits routed", "d"),
        ("failed", "transits failed", "d"),
        ("rounds", "solve rounds", "d"),
        ("converged", "rounds converged", ""),
        ("closing", "closing solve", ""),
        ("unreachable_km2", "unreachable km²", ".3f"),
        ("mode", "mode", ""),
        ("angle_s", "angle s", ".1f"),
        ("layout_s", "layout s", ".1f"),
        ("solve_s", "search s", ".1f"),
        ("priced", "transits priced", "d"),
        ("word_s", "words s", ".1f"),
        ("routing_s", "routing s", ".1f"),
        ("pricing_s", "pricing s", ".1f"),
        ("solve_stage_s", "solve stage s", ".1f"),
        ("verify_s", "checks s", ".1f"),
        ("wall_s", "wall s", ".0f"),
        ("wall_vs_plane", "boat / plane wall", ".2f"),
        ("peak_rss_mb", "peak MB", ".0f"),
    ]
    header = (
        f"swath {args.swath:g} m, turn radius {args.radius:g} m, shore margin {args.margin:g} m, "
        f"native solver, time limit {args.time_limit:g} s\n\n"
    )
    table = print_table(rows, columns)
    write_results(args.name, rows, header + table)


if __name__ == "__main__":
    main()
