"""Boat sorties flown by the simulated boat inside their own fences: do they stay inside?

    python bench/fence_flown.py [--lakes sample_lake,lake_monticello_sc] [--radii 8,25]
                                [--headrooms 0,0.1,0.2] [--endurance 3] [--name fence_flown]

Per lake, vehicle turning radius R and turn headroom F: one boat plan at 60 m swath, 5 m shore
margin, turns planned at (1 + F) R (fixed iterations, so every run plans the same tours), its
sorties at --endurance hours with their fences (2.5 m fence margin), each sortie flown by
``simulate`` with the boat's own turn limit R and FENCE_ACTION 0 (report only, so the whole
sortie is flown and every breach counted). Figures: sorties, sorties that breach their fence,
sorties whose track leaves the lake, the track's deepest point past the fence, its nearest
approach to the shore, the largest distance from the mission's own legs, the plan's reachable
coverage and km. Writes bench/results/<name>.json and .md.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from _common import SHARED_GEODATA, in_fresh_process, print_table, write_results

SAMPLE = Path(__file__).resolve().parents[1] / "geodata" / "sample_lake.geojson"


def _lake_path(lake: str) -> Path:
    return SAMPLE if lake == "sample_lake" else SHARED_GEODATA / f"{lake}.geojson"


def _one(lake: str, radius_m: float, headroom: float, endurance_h: float) -> dict:
    import numpy as np
    import shapely

    from mission_planner.flown.legs import mission_geometry
    from mission_planner.geofence import FenceOptions
    from mission_planner.mission import mission_length_m
    from mission_planner.missions import MissionOptions, plan_missions
    from mission_planner.planner import plan
    from mission_planner.sim.fence_guard import FenceGuard
    from mission_planner.sim.vehicle import SimParams, simulate

    t0 = time.perf_counter()
    result = plan(
        _lake_path(lake),
        swath_width=60,
        turn_radius=radius_m * (1 + headroom),
        shore_margin_m=5,
        vehicle="boat",
        iterations=300,
    )
    options = MissionOptions(endurance_h=endurance_h, geofence=FenceOptions(fence_margin_m=2.5))
    produced = plan_missions(result, options)
    t1 = time.perf_counter()
    to_xy = result.area.from_lonlat_xy
    lake_polygon = result.area.polygon
    shore = lake_polygon.boundary
    params = SimParams.for_vehicle("boat", turn_radius_m=radius_m)
    breaching = leaving = 0
    past_fence = deviation = 0.0
    nearest_shore = float("inf")
    for planned in produced.missions:
        fenced = produced.net.for_stem(planned.stem)
        guard = FenceGuard.from_zones(fenced.fence.zones, fenced.rally, to_xy)
        flown = simulate(planned.mission, params, to_xy, fence=guard, fence_action=0)
        track = flown.track
        points = shapely.points(track.x_m, track.y_m)
        outside = np.zeros(len(points), dtype=bool)
        for zone in guard.inclusions:
            outside |= ~shapely.contains(zone, points)
        for zone in guard.exclusions:
            outside |= shapely.contains(zone, points)
        if outside.any():
            breaching += 1
            edges = shapely.union_all([z.boundary for z in (*guard.inclusions, *guard.exclusions)])
            past_fence = max(past_fence, float(shapely.distance(edges, points[outside]).max()))
        leaving += int((~shapely.contains(lake_polygon, points)).any())
        nearest_shore = min(nearest_shore, float(shapely.distance(shore, points).min()))
        legs = mission_geometry(planned.mission, to_xy, require_passes=False).planned_polyline()
        deviation = max(deviation, float(shapely.distance(shapely.LineString(legs), points).max()))
    return {
        "lake": lake,
        "radius_m": radius_m,
        "headroom": headroom,
        "planned_radius_m": radius_m * (1 + headroom),
        "sorties": len(produced.missions),
        "breaching": breaching,
        "leaving_lake": leaving,
        "past_fence_m": past_fence,
        "nearest_shore_m": nearest_shore,
        "deviation_max_m": deviation,
        "reachable_coverage": result.summary.boat.reachable_coverage_fraction,
        "campaign_km": sum(mission_length_m(m.mission.items) for m in produced.missions) / 1000,
        "fence_points_max": max(s.fence.item_count for s in produced.net.sets),
        "unfenced": len(produced.net.unfenced),
        "plan_s": t1 - t0,
        "fly_s": time.perf_counter() - t1,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lakes", default="sample_lake,lake_monticello_sc")
    ap.add_argument("--radii", default="8,25")
    ap.add_argument("--headrooms", default="0,0.1,0.2")
    ap.add_argument("--endurance", type=float, default=3.0)
    ap.add_argument("--name", default="fence_flown")
    args = ap.parse_args()
    rows = []
    for lake in args.lakes.split(","):
        for radius in (float(r) for r in args.radii.split(",")):
            for headroom in (float(h) for h in args.headrooms.split(",")):
                row = in_fresh_process(_one, lake, radius, headroom, args.endurance)
                print(row, flush=True)
                rows.append(row)
                _write(args.name, rows)


def _write(name: str, rows: list[dict]) -> None:
    table = print_table(
        rows,
        [
            ("lake", "lake", "s"),
            ("radius_m", "boat radius m", "g"),
            ("headroom", "headroom", "g"),
            ("planned_radius_m", "planned radius m", "g"),
            ("sorties", "sorties", "d"),
            ("breaching", "breaching their fence", "d"),
            ("leaving_lake", "leaving the lake", "d"),
            ("past_fence_m", "deepest past fence m", ".2f"),
            ("nearest_shore_m", "nearest shore m", ".2f"),
            ("deviation_max_m", "off the legs, max m", ".2f"),
            ("reachable_coverage", "reachable coverage", ".4f"),
            ("campaign_km", "campaign km", ".1f"),
            ("fence_points_max", "fence points max", "d"),
            ("unfenced", "unfenced", "d"),
            ("plan_s", "plan + missions s", ".0f"),
            ("fly_s", "flights s", ".0f"),
        ],
    )
    write_results(name, rows, table)


if __name__ == "__main__":
    main()
