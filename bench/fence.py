"""The safety net of boat plans: fence points before and after simplification, islands fenced,
the clearance from every mission's track to its fence (an independent check), water given up.

    python bench/fence.py [--lakes sample_lake,lake_monticello_sc,...] [--time-limit S]
                          [--swath 60] [--endurance 4] [--sites 1] [--timeout 1800]
                          [--iterations N] [--sd-kb KB] [--sites-by kmeans|water]
                          [--exact-split] [--name fence]

Per lake, one boat plan at --swath (60 m), 8 m turn radius, 5 m shore margin (fresh process),
its missions (sorties) without a fence, then with the fence at 2.5 m fence margin within
ArduPilot's 84-point (672-byte) fence storage: sorties whose fence does not fit are re-cut
(columns "sorties" without and with the fence, and the campaign's km both ways). The check
reads only what goes to the autopilot: the fence zones in degrees and the mission items
(``geofence.check``). "given up" is the share of the lake outside every fence's free water
(inside the inclusion, outside the exclusions). ``--sd-kb 0,1,...``: a row per fence storage,
0 the internal 672 bytes, K a microSD file of K KB (BRD_SD_FENCE, ``--fence-sd-kb``), all
from one plan. ``--sites N``: launch sites at the shore nearest N k-means centroids of the
passes, or with ``--sites-by water`` farthest-first by water distance (``water_sites``: on
Lake Saimaa's labyrinth a centroid's nearest shore can be far round by water).
``--exact-split``: both campaigns stop at the exact split (``MissionOptions.optimise`` False:
no rounds re-solving every sortie; on Saimaa's ~2,500 sorties the rounds alone are over an
hour). Writes bench/results/<--name>.json/.md.
"""

from __future__ import annotations

import argparse
import time

from _common import (
    SHARED_GEODATA,
    in_fresh_process,
    print_table,
    shore_sites,
    water_sites,
    write_results,
)

LAKES = ("sample_lake", "lake_monticello_sc", "lake_jocassee_sc_nc")


def _one(
    lake: str,
    time_limit_s: float,
    swath_m: float,
    endurance_h: float,
    sites: int,
    iterations: int | None = None,
    sd_kbs: tuple[int, ...] = (0,),
    sites_by: str = "kmeans",
    optimise: bool = True,
) -> dict:
    """One plan of ``lake``, its sorties without a fence, then a row per fence storage
    (``sd_kbs``: 0 the internal 672 bytes, else a microSD file of that many KB)."""
    from mission_planner.errors import InfeasiblePlan
    from mission_planner.missions import MissionOptions, plan_missions
    from mission_planner.planner import plan

    path = SHARED_GEODATA / f"{lake}.geojson"
    if lake == "sample_lake":
        from pathlib import Path

        path = Path(__file__).resolve().parents[1] / "geodata" / "sample_lake.geojson"
    t0 = time.perf_counter()
    result = plan(
        path,
        swath_width=swath_m,
        turn_radius=8,
        shore_margin_m=5,
        vehicle="boat",
        time_limit_s=time_limit_s,
        iterations=iterations,
    )
    launches, farthest = None, None
    if sites > 1 and sites_by == "water":
        launches, farthest = water_sites(result, sites)
    elif sites > 1:
        launches = shore_sites(result.area, result.passes, sites)
    bare = plan_missions(
        result, MissionOptions(endurance_h=endurance_h, launches=launches, optimise=optimise)
    )
    plan_s = time.perf_counter() - t0
    head = {
        "lake": lake,
        "swath_m": swath_m,
        "sites": sites,
        "sites_by": sites_by if sites > 1 else None,
        "optimised": optimise,
        "farthest_km": None if farthest is None else farthest / 1000,
        "sorties_bare": len(bare.missions),
        "km_bare": sum(_km(m.mission) for m in bare.missions),
        "plan_s": plan_s,
    }
    rows = []
    for kb in sd_kbs:
        try:
            row = head | _fenced(result, endurance_h, launches, kb or None, optimise)
        except InfeasiblePlan as exc:  # a storage given that some sortie's fence exceeds
            row = head | {"sd_kb": kb, "error": str(exc)}
        print(row, flush=True)  # in the log as it comes: a long lake keeps what it measured
        rows.append(row)
    return {"rows": rows}


def _fenced(
    result: object, endurance_h: float, launches: object, sd_kb: int | None, optimise: bool
) -> dict:
    """The missions again with the fence (and its re-cut), and the fence's figures."""
    import shapely

    from mission_planner.geofence import FenceOptions
    from mission_planner.geofence.check import check_fence
    from mission_planner.missions import MissionOptions, plan_missions

    t1 = time.perf_counter()
    options = MissionOptions(
        endurance_h=endurance_h,
        launches=launches,
        geofence=FenceOptions(fence_margin_m=2.5, sd_fence_kb=sd_kb),
        optimise=optimise,
    )
    produced = plan_missions(result, options)
    t2 = time.perf_counter()
    net = produced.net
    assert net is not None
    clearances, inside = [], True
    free = []
    for fenced in net.sets:
        missions = [m.mission for m in produced.missions if m.stem in fenced.stems]
        check = check_fence(fenced.fence, missions, result.area.from_lonlat_xy)
        inside &= check.inside
        clearances.append(check.clearance_m)
        shapes = [z.shape for z in fenced.zones_xy]
        free.append(
            shapely.difference(shapes[0], shapely.union_all(shapes[1:]))
            if shapes[1:]
            else shapes[0]
        )
    lake_area = result.area.polygon.area
    kept = shapely.union_all(free).intersection(result.area.polygon).area if free else 0.0
    points = [s.fence.item_count for s in net.sets]
    return {
        "sd_kb": sd_kb or 0,
        "budget": net.budget_points,
        "missions": len(produced.missions),
        "km": sum(_km(m.mission) for m in produced.missions),
        "fences": "one" if not net.per_mission else "per mission",
        "fenced": len(net.sets),
        "unfenced": len(net.unfenced),
        "unfenced_points": [u.points for u in net.unfenced],
        "vertices_before": net.vertices_before,
        "points_min": min(points, default=0),
        "points_max": max(points, default=0),
        "bytes_max": max((s.fence.storage_bytes for s in net.sets), default=0),
        "islands": sum(len(p.interiors) for p in result.area.polygon.geoms),
        "islands_fenced": sum(s.islands_fenced for s in net.sets),
        "islands_unfenced": sum(s.islands_unfenced for s in net.sets),
        "clearance_min_m": min(clearances, default=float("nan")),
        "inside": inside,
        "given_up": 1 - kept / lake_area,
        "rally_points": sum(len(s.rally) for s in net.sets),
        "rally_reach_min": min((s.rally_reach_fraction for s in net.sets), default=float("nan")),
        "fence_s": t2 - t1,  # the missions again, with the fence and its re-cut
    }


def _km(mission: object) -> float:
    from mission_planner.mission import mission_length_m

    return mission_length_m(mission.items) / 1000  # type: ignore[attr-defined]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lakes", default=",".join(LAKES))
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument(
        "--iterations", type=int, default=None, help="bound the solves by work: the same plans"
    )
    ap.add_argument("--swath", type=float, default=60.0)
    ap.add_argument("--endurance", type=float, default=4.0)
    ap.add_argument("--name", default="fence")
    ap.add_argument("--sites", type=int, default=1, help="launch sites (1: the start)")
    ap.add_argument("--sites-by", choices=("kmeans", "water"), default="kmeans")
    ap.add_argument("--timeout", type=float, default=1800, help="seconds per lake")
    ap.add_argument(
        "--exact-split", action="store_true", help="campaigns without the optimiser's rounds"
    )
    ap.add_argument(
        "--sd-kb",
        default="0",
        help="fence storages, comma-separated: 0 the internal 672 bytes, K a microSD file of "
        "K KB (BRD_SD_FENCE); one plan serves them all",
    )
    args = ap.parse_args()
    rows = []
    for lake in args.lakes.split(","):
        found = in_fresh_process(
            _one,
            lake,
            args.time_limit,
            args.swath,
            args.endurance,
            args.sites,
            args.iterations,
            tuple(int(k) for k in args.sd_kb.split(",")),
            args.sites_by,
            not args.exact_split,
            timeout_s=args.timeout,
        )
        for row in found.get("rows", [found]):  # no rows: the error
            row.setdefault("lake", lake)
            row.setdefault("peak_rss_mb", found.get("peak_rss_mb"))
            rows.append(row)
        _write(args.name, rows)  # after every lake: a long bench keeps what it measured


def _write(name: str, rows: list[dict]) -> None:
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_m", "swath m", ".0f"),
            ("sites", "sites", ""),
            ("sites_by", "sites by", ""),
            ("optimised", "optimised", ""),
            ("farthest_km", "farthest pass by water km", ".1f"),
            ("sd_kb", "microSD KB", ""),
            ("budget", "fence points", ""),
            ("sorties_bare", "sorties, no fence", ""),
            ("missions", "sorties, fenced", ""),
            ("km_bare", "km, no fence", ".1f"),
            ("km", "km, fenced", ".1f"),
            ("fences", "fences", ""),
            ("fenced", "fenced", ""),
            ("unfenced", "no fence (points needed)", ""),
            ("unfenced_points", "needed", ""),
            ("vertices_before", "outline vertices", ""),
            ("points_min", "points min", ""),
            ("points_max", "points max", ""),
            ("bytes_max", "bytes max", ""),
            ("islands", "islands", ""),
            ("islands_fenced", "fenced islands", ""),
            ("islands_unfenced", "left out", ""),
            ("clearance_min_m", "clearance min m", ".2f"),
            ("inside", "tracks inside", ""),
            ("given_up", "water given up", ".2%"),
            ("rally_points", "rally", ""),
            ("rally_reach_min", "rally reach", ".3f"),
            ("plan_s", "plan s", ".0f"),
            ("fence_s", "missions + fence s", ".1f"),
            ("error", "error", ""),
        ],
    )
    write_results(name, rows, table)


if __name__ == "__main__":
    main()
