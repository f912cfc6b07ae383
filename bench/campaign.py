"""Campaigns of sorties: today's greedy cut, the exact split and the campaign optimiser.

    python bench/campaign.py [--lakes lake_monticello_sc,...] [--swath 60] [--radius 8]
                             [--speed 2] [--endurance 3] [--time-limit S]

Per lake, one boat plan (fresh process), then for one launch site (``start``: the plan's own
start, today's default; ``chosen``: the campaign's choice among shore points) and three
(``3``: the shore points nearest three k-means centroids of the pass midpoints, seed 0):
- greedy: today's cut of the one tour's waypoints (``mission.split``), one site only;
- exact: the exact split of the tour (DP over cut points, a site per sortie);
- optimised: the campaign optimiser (sorties re-solved from their sites, split again).
Columns: sorties, campaign time (h, every way out and back in), time out and back, longest
and shortest sortie, and planning time of the stage. Every mission is written to .waypoints,
read back and measured on the file with pyproj's geodesic (not the planner's own length), and
checked against the sortie limit (endurance x (1 - reserve) at the speed) and the 655 items.
Writes bench/results/<--name, default campaign>.json/.md/.png.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from _common import (
    RESULTS,
    SHARED_GEODATA,
    in_fresh_process,
    print_table,
    shore_sites,
    write_results,
)

LAKES = (
    "lake_monticello_sc",
    "lake_jocassee_sc_nc",
    "lake_murray_sc",
    "bodensee_lake_constance",
    "lake_hartwell_sc_ga",
)
MAX_ITEMS = 655
RESERVE = 0.2


def _file_figures(missions: list, budget_m: float) -> dict:
    """Lengths (km, geodesic, read back from .waypoints files) and limit checks."""
    import numpy as np
    from pyproj import Geod

    from mission_planner.mission import read_mission, write_mission_file
    from mission_planner.mission.build import flown_positions

    geod = Geod(ellps="WGS84")
    lengths, items = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k, m in enumerate(missions):
            back = read_mission(write_mission_file(m, Path(tmp) / f"m{k}.waypoints"))
            lat, lon = np.array(flown_positions(back.items)).T
            _, _, d = geod.inv(lon[:-1], lat[:-1], lon[1:], lat[1:])
            lengths.append(float(np.sum(d)))
            items.append(len(back.items))
    return {
        "lengths_m": lengths,
        "over_limit": sum(1 for x in lengths if x > budget_m),
        "over_items": sum(1 for n in items if n > MAX_ITEMS),
    }


def _row(
    kind: str,
    sites: str,
    lengths: list[float],
    ways_m: float | None,
    seconds: float,
    speed: float,
    checked: dict,
) -> dict:
    hours = [x / speed / 3600 for x in lengths]
    return {
        "method": kind,
        "sites": sites,
        "sorties": len(lengths),
        "campaign_h": sum(hours),
        "ways_h": None if ways_m is None else ways_m / speed / 3600,
        "longest_h": max(hours),
        "shortest_h": min(hours),
        "stage_s": seconds,
        "over_limit": checked["over_limit"],
        "over_items": checked["over_items"],
    }


def case(
    lake: str,
    swath: float,
    radius: float,
    speed: float,
    endurances: tuple[float, ...],
    limit: float,
    many: int,
) -> dict:
    import numpy as np

    from mission_planner.campaign import CampaignLimits
    from mission_planner.mission import get_profile, split_mission
    from mission_planner.missions import MissionOptions, plan_missions
    from mission_planner.planner import plan

    t0 = time.perf_counter()
    result = plan(
        SHARED_GEODATA / f"{lake}.geojson",
        swath_width=swath,
        turn_radius=radius,
        vehicle="boat",
        speed_m_s=speed,
        time_limit_s=limit,
    )
    plan_s = time.perf_counter() - t0
    area = result.area
    start = result.tour.start
    lon, lat = area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    site_sets = {
        "start": ((float(lon[0]), float(lat[0])),),
        "3": shore_sites(area, result.passes, 3),
        str(many): shore_sites(area, result.passes, many),
    }
    profile = get_profile("boat", speed_m_s=speed, turn_radius_m=radius)
    rows = []
    for endurance in endurances:
        budget = CampaignLimits(endurance, RESERVE, speed, MAX_ITEMS).budget_m

        def greedy(budget: float = budget) -> tuple[list, float | None]:
            missions = split_mission(
                result.path,
                area.to_lonlat,
                profile,
                home_lonlat=site_sets["start"][0],
                max_items=MAX_ITEMS,
                max_length_m=budget,
                transit=result.transits.polyline,
            )
            return missions, None

        def campaign(
            sites: tuple, optimise: bool, endurance: float = endurance
        ) -> tuple[list, float | None]:
            produced = plan_missions(
                result,
                MissionOptions(
                    endurance_h=endurance, reserve=RESERVE, launches=sites, optimise=optimise
                ),
            )
            return [m.mission for m in produced.missions], produced.summary.campaign.way_length_m

        runs = [("greedy", "start", greedy)]
        for label, sites in site_sets.items():
            for optimise in (False, True):
                kind = "optimised" if optimise else "exact"
                runs.append((kind, label, lambda s=sites, o=optimise: campaign(s, o)))
        for kind, label, run in runs:
            t = time.perf_counter()
            try:
                missions, ways = run()
            except Exception as exc:  # a method that cannot plan the lake is a row
                rows.append(
                    {
                        "endurance_h": endurance,
                        "method": kind,
                        "sites": label,
                        "error": str(exc)[:200],
                    }
                )
                continue
            seconds = time.perf_counter() - t
            checked = _file_figures(missions, budget)
            row = _row(kind, label, checked["lengths_m"], ways, seconds, speed, checked)
            rows.append({"endurance_h": endurance} | row)
    return {
        "passes": len(result.passes),
        "plan_s": plan_s,
        "tour_h": result.summary.total_length_m / speed / 3600,
        "rows": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lakes", default=",".join(LAKES))
    parser.add_argument("--swath", type=float, default=60.0)
    parser.add_argument("--radius", type=float, default=8.0)
    parser.add_argument("--speed", type=float, default=2.0)
    parser.add_argument(
        "--endurance",
        default="3,8",
        help="battery hours, comma-separated: the issue's 3 h, and 8 h (the top of a boat's "
        "range) where one launch reaches the whole of a mid-size lake",
    )
    parser.add_argument("--many", type=int, default=8, help="the larger set of sites")
    parser.add_argument("--name", default="campaign", help="results file name")
    parser.add_argument("--time-limit", type=float, default=10.0)
    args = parser.parse_args()
    rows = []
    for lake in args.lakes.split(","):
        endurances = tuple(float(v) for v in args.endurance.split(","))
        found = in_fresh_process(
            case,
            lake,
            args.swath,
            args.radius,
            args.speed,
            endurances,
            args.time_limit,
            args.many,
            timeout_s=7200,
        )
        if "error" in found:
            rows.append({"lake": lake, "error": found["error"]})
            print(json.dumps(rows[-1]), flush=True)
            continue
        greedy = {
            r["endurance_h"]: r["campaign_h"]
            for r in found["rows"]
            if r["method"] == "greedy" and "campaign_h" in r
        }
        exact = {
            (r["endurance_h"], r["sites"]): r["campaign_h"]
            for r in found["rows"]
            if r["method"] == "exact" and "campaign_h" in r
        }
        for r in found["rows"]:
            r |= {
                "lake": lake,
                "passes": found["passes"],
                "plan_s": found["plan_s"],
                "tour_h": found["tour_h"],
            }
            if "campaign_h" in r:
                if r["endurance_h"] in greedy:
                    r["vs_greedy_one_site"] = r["campaign_h"] / greedy[r["endurance_h"]]
                if (r["endurance_h"], r["sites"]) in exact:
                    r["vs_exact"] = r["campaign_h"] / exact[(r["endurance_h"], r["sites"])]
            rows.append(r)
            print(json.dumps(r), flush=True)
        _write(rows, args)  # after every lake: a long run cut short keeps what it measured


def _write(rows: list[dict], args: argparse.Namespace) -> None:
    columns = [
        ("lake", "lake", ""),
        ("endurance_h", "endurance h", "g"),
        ("sites", "sites", ""),
        ("method", "method", ""),
        ("sorties", "sorties", "d"),
        ("campaign_h", "campaign h", ".2f"),
        ("ways_h", "out and back h", ".2f"),
        ("longest_h", "longest h", ".2f"),
        ("shortest_h", "shortest h", ".2f"),
        ("vs_exact", "/ exact", ".3f"),
        ("vs_greedy_one_site", "/ greedy, 1 site", ".3f"),
        ("over_limit", "over endurance", "d"),
        ("over_items", "over items", "d"),
        ("stage_s", "stage s", ".1f"),
        ("tour_h", "tour h", ".2f"),
        ("plan_s", "plan s", ".0f"),
        ("peak_rss_mb", "peak MB", ".0f"),
    ]
    header = (
        f"boat, swath {args.swath:g} m, turn radius {args.radius:g} m, {args.speed:g} m/s, "
        f"endurance {args.endurance} h less {100 * RESERVE:g} % reserve, {MAX_ITEMS} items; "
        f"plan time limit {args.time_limit:g} s. Lengths measured on the written files.\n\n"
    )
    table = print_table([r for r in rows if "error" not in r], columns)
    errors = "".join(
        f"\n- {r['lake']}, {r.get('method', 'plan')}"
        + (f", {r['sites']} site(s)" if "sites" in r else "")
        + f": {r['error']}"
        for r in rows
        if "error" in r
    )
    write_results(args.name, rows, header + table + errors)
    _plot(rows, args.name)


def _plot(rows: list[dict], name: str) -> None:
    """Left: campaign time over the greedy cut's (where it could plan); right: over the tour's
    time alone (the price of the ways out and back), for every variant that planned."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if "campaign_h" in r]
    kinds = list(dict.fromkeys((r["method"], r["sites"]) for r in ok))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    for ax, key, ylabel in (
        (axes[0], "vs_greedy_one_site", "campaign time / greedy cut (1 site)"),
        (axes[1], "vs_tour", "campaign time / the tour's time"),
    ):
        groups = list(
            dict.fromkeys((r["lake"], r["endurance_h"]) for r in ok if key == "vs_tour" or key in r)
        )
        width = 0.8 / max(len(kinds), 1)
        for k, (method, sites) in enumerate(kinds):
            vals = []
            for lake, endurance in groups:
                found = [
                    r
                    for r in ok
                    if (r["lake"], r["endurance_h"], r["method"], r["sites"])
                    == (lake, endurance, method, sites)
                ]
                if not found:
                    vals.append(float("nan"))
                elif key == "vs_tour":
                    vals.append(found[0]["campaign_h"] / found[0]["tour_h"])
                else:
                    vals.append(found[0].get(key, float("nan")))
            ax.bar(
                [i + k * width for i in range(len(groups))],
                vals,
                width,
                label=f"{method}, sites {sites}",
            )
        ax.set_xticks(
            [i + 0.4 - width / 2 for i in range(len(groups))],
            [f"{lake.replace('lake_', '')[:12]}\n{e:g} h" for lake, e in groups],
            fontsize=7,
        )
        ax.set_ylabel(ylabel)
    axes[0].axhline(0.85, color="grey", ls="--", lw=1)
    axes[0].set_ylim(0.5, 1.1)
    axes[1].set_ylim(0.9, 2.0)
    axes[1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(RESULTS / f"{name}.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
