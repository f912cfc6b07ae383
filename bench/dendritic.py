"""Where a dendritic reservoir's overhead comes from, and whether per-region directions pay.

    python bench/dendritic.py [--lakes lake_murray_sc,...] [--swaths 60,120] [--time-limit S]

Per lake and swath (plane, 30 m turn radius), in a fresh process:

* ``global``: today's layout (one sweep direction, the best simplified outline) solved into a
  tour: passes, coverage / transit / total km, overhead above area / swath, verified coverage.
* ``regions``: the same outline in regions with their own directions (``bench/_regions.py``:
  pieces of the global cells given the direction best for the water around them, merged by an
  estimate of the plan), solved and verified the same way. Forced (no fall-back to global), so
  the tour shows what the regions give.
* the estimate both are ranked by (coverage length + passes x the neighbour turn), and the
  same estimate with every box of a 1 km and a 3 km grid swept at its own best direction
  (18 directions, cut at the box edges): an upper bound on what per-region straight passes
  could save at that scale, before the cost of the cuts is paid back.
* narrow water: the share of the area, and of the passes, in water narrower than two swaths
  (what a morphological opening by one swath removes), and those passes' length + turns.

Writes bench/results/<--name>.json/.md and a bar plot of the overheads.
"""

from __future__ import annotations

import argparse
import json
import math
import time

from _common import RESULTS, SHARED_GEODATA, in_fresh_process, print_table, write_results

LAKES = ("lake_murray_sc", "lake_hartwell_sc_ga", "lake_jocassee_sc_nc")


def _case(lake: str, swath: float, radius: float, time_limit_s: float) -> dict:
    from _regions import directed_cells

    from mission_planner.coverage.decomposition import decompose
    from mission_planner.coverage.passes import make_passes
    from mission_planner.geo import load_area
    from mission_planner.layout import (
        _neighbour_turn_m,
        cells_cost_estimate,
        choose_outline,
        choose_sweep_angle,
        start_point,
    )

    area = load_area(SHARED_GEODATA / f"{lake}.geojson")
    limit_km = area.polygon.area / swath / 1000
    t0 = time.perf_counter()
    sweep = choose_sweep_angle(area, swath, radius)
    outline = choose_outline(area, swath, radius, math.degrees(sweep))
    turn = _neighbour_turn_m(swath, radius)
    t_layout = time.perf_counter() - t0
    row: dict = {"area_over_swath_km": limit_km}
    base = decompose(outline, sweep)
    t1 = time.perf_counter()
    cells, regions = directed_cells(outline, swath, turn, sweep, fall_back=False)
    t_regions = time.perf_counter() - t1
    for name, these, extra_s, count in (
        ("global", base, 0.0, 1),
        ("regions", cells, t_regions, regions),
    ):
        passes = make_passes(these, swath)
        row[f"{name}_regions"] = count
        row[f"{name}_estimate_km"] = cells_cost_estimate(these, swath, turn) / 1000
        row |= _solved(name, area, passes, swath, radius, time_limit_s, start_point, limit_km)
        row[f"{name}_wall_s"] += t_layout + extra_s
    for size_m in (1000.0, 3000.0):
        row[f"boxes_{size_m / 1000:.0f}km_estimate_km"] = _boxes(outline, swath, turn, size_m)
    row |= _narrow(area.polygon, make_passes(base, swath), swath, turn)
    row["directions_used"] = len({round(c.sweep_angle_rad, 6) for c in cells})
    return row


def _solved(name, area, passes, swath, radius, time_limit_s, start_point, limit_km) -> dict:
    """Tour, path and verified coverage of ``passes``, as the planner solves a plane's."""
    from mission_planner.coverage.solve_tour import solve_tour
    from mission_planner.coverage.tour import tour_to_path
    from mission_planner.coverage.verify import coverage_fraction

    t0 = time.perf_counter()
    start = start_point(area, passes, None)
    solved = solve_tour(passes, start, radius, solver="native", time_limit_s=time_limit_s)
    path = tour_to_path(solved.tour, passes, radius)
    wall = time.perf_counter() - t0
    covered, _ = coverage_fraction(area.polygon, path, swath)
    total = path.length_m / 1000
    cover = sum(math.dist(p.a, p.b) for p in passes) / 1000
    return {
        f"{name}_passes": len(passes),
        f"{name}_coverage_km": cover,
        f"{name}_transit_km": total - cover,
        f"{name}_total_km": total,
        f"{name}_overhead": total / limit_km - 1,
        f"{name}_verified": covered,
        f"{name}_wall_s": wall,
    }


def _boxes(outline, swath: float, turn: float, size_m: float) -> float:
    """The estimate with every grid box swept at its own best of 18 directions (km)."""
    import numpy as np
    import shapely
    from shapely.geometry import MultiPolygon, box

    from mission_planner.coverage.decomposition import decompose
    from mission_planner.layout import cells_cost_estimate

    x0, y0, x1, y1 = outline.bounds
    total = 0.0
    for x in np.arange(x0, x1, size_m):
        for y in np.arange(y0, y1, size_m):
            part = outline.intersection(box(x, y, x + size_m, y + size_m))
            parts = shapely.get_parts(part)
            polygons = [g for g in parts if g.geom_type == "Polygon" and g.area > 0]
            if not polygons:
                continue
            cut = MultiPolygon(polygons)
            costs = (
                cells_cost_estimate(decompose(cut, math.radians(d)), swath, turn)
                for d in range(0, 180, 10)
            )
            total += min(costs)
    return total / 1000


def _narrow(lake, passes, swath: float, turn: float) -> dict:
    """Area and passes in water narrower than two swaths (gone after an opening by one)."""
    import numpy as np
    import shapely

    wide = lake.buffer(-swath).buffer(swath)
    mids = shapely.points([((p.a[0] + p.b[0]) / 2, (p.a[1] + p.b[1]) / 2) for p in passes])
    narrow = ~shapely.within(mids, wide.buffer(1.0))
    length = np.array([math.dist(p.a, p.b) for p in passes])
    return {
        "narrow_area_share": 1 - wide.area / lake.area,
        "narrow_pass_share": float(narrow.mean()),
        "narrow_passes_km": float(length[narrow].sum() + narrow.sum() * turn) / 1000,
    }


def _plot(rows: list[dict], name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in rows if "error" not in r]
    labels = [f"{r['lake'].removeprefix('lake_')}\n{r['swath_m']:.0f} m" for r in rows]
    x = range(len(rows))
    fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(rows)), 4))
    for k, (key, label) in enumerate((("global", "one direction"), ("regions", "regions"))):
        ax.bar(
            [i + (k - 0.5) * 0.38 for i in x],
            [100 * r[f"{key}_overhead"] for r in rows],
            0.38,
            label=label,
        )
    ax.set_xticks(list(x), labels, fontsize=8)
    ax.set_ylabel("overhead above area / swath, %")
    ax.set_title("Plane tours, 30 m turn radius: one sweep direction vs per-region directions")
    ax.legend()
    fig.tight_layout()
    fig.savefig(RESULTS / f"{name}.png", dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lakes", default=",".join(LAKES))
    parser.add_argument("--swaths", default="60,120")
    parser.add_argument("--radius", type=float, default=30.0)
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--timeout", type=float, default=1800.0)
    parser.add_argument("--name", default="dendritic")
    args = parser.parse_args()
    rows = []
    for lake in args.lakes.split(","):
        for swath in (float(s) for s in args.swaths.split(",")):
            row = {"lake": lake, "swath_m": swath, "radius_m": args.radius}
            row |= in_fresh_process(
                _case, lake, swath, args.radius, args.time_limit, timeout_s=args.timeout
            )
            print(json.dumps(row), flush=True)
            rows.append(row)
    columns = [("lake", "lake", ""), ("swath_m", "swath m", ".0f")]
    columns += [("area_over_swath_km", "area/swath km", ".1f")]
    for key, label in (("global", "global"), ("regions", "regions")):
        columns += [
            (f"{key}_regions", f"{label} regions", ""),
            (f"{key}_passes", f"{label} passes", ""),
            (f"{key}_coverage_km", f"{label} coverage km", ".1f"),
            (f"{key}_transit_km", f"{label} transit km", ".1f"),
            (f"{key}_total_km", f"{label} total km", ".1f"),
            (f"{key}_overhead", f"{label} overhead", ".1%"),
            (f"{key}_verified", f"{label} verified", ".4f"),
            (f"{key}_wall_s", f"{label} wall s", ".0f"),
        ]
    columns += [
        ("global_estimate_km", "estimate global km", ".1f"),
        ("regions_estimate_km", "estimate regions km", ".1f"),
        ("boxes_1km_estimate_km", "estimate 1 km boxes km", ".1f"),
        ("boxes_3km_estimate_km", "estimate 3 km boxes km", ".1f"),
        ("narrow_area_share", "narrow area", ".1%"),
        ("narrow_pass_share", "narrow passes", ".1%"),
        ("narrow_passes_km", "narrow passes + turns km", ".1f"),
        ("peak_rss_mb", "peak MB", ".0f"),
    ]
    table = print_table(rows, columns)
    write_results(args.name, rows, table)
    _plot(rows, args.name)


if __name__ == "__main__":
    main()
