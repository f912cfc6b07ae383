"""A plane's turns as waypoints or as free turns with a lead-in: items against coverage as flown.

    python bench/plane_turns.py [--lakes sample_lake,lake_monticello_sc] [--time-limit S]
                                [--name plane_turns]

Issue 14 part 7 asks for fewer items per plane mission: today every Dubins turn between passes
is sampled into chords (about 5-11 waypoints a turn), where QGroundControl writes a few items a
transect and lets ArduPlane fly the turn. This bench measures what that would cost, with the
simulated ArduPlane (``mission_planner.sim.vehicle``: L1 controller, NAVL1_PERIOD 17 s,
damping 0.75, 18 m/s, 50 m turn radius) and ``flown_report``, before anything is built:

* ``sampled``: the mission as ``plan`` writes it (default arc tolerance, and 3 m);
* ``free lead-in L``: each transit between two passes written as the pass end, a lead-in point
  L metres before the next pass's start on its line, and the pass start (the turn itself is
  left to the autopilot), for L from 0 to 2 L1 distances (L1 = damping x period x speed / pi),
  calm, and from 1 L1 up also in a 5 m/s wind across and along the passes.

The path is the plan's tour; only its transits are written differently (this is an experiment
of the bench, not what ``plan`` writes). Writes bench/results/<name>.json/.md.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math

from _common import ROOT, SHARED_GEODATA, in_fresh_process, print_table, write_results

LAKES = {
    "sample_lake": (ROOT / "geodata" / "sample_lake.geojson", 60.0),
    "lake_monticello_sc": (SHARED_GEODATA / "lake_monticello_sc.geojson", 285.0),
}
RADIUS_M = 50.0
WIND_M_S = 5.0
LEAD_INS_L1 = (0.0, 0.5, 1.0, 1.5, 2.0)


def _lead_in_path(path, lead_in_m: float):
    """``path`` with each transit between two coverage runs replaced by straights: pass end,
    the point ``lead_in_m`` before the next pass start on its line, pass start."""
    from mission_planner.coverage.types import COVERAGE, TRANSIT, Path, Pose, Straight

    runs: list[tuple[str, list]] = []
    for seg in path.segments:
        if runs and runs[-1][0] == seg.kind:
            runs[-1][1].append(seg)
        else:
            runs.append((seg.kind, [seg]))
    out = []
    for k, (kind, segs) in enumerate(runs):
        if kind == COVERAGE or k in (0, len(runs) - 1):
            out += segs
            continue
        a = segs[0].start
        e = segs[-1].pose_at(segs[-1].length_m)
        ex, ey, heading = float(e[0]), float(e[1]), float(e[2])
        lead = (ex - lead_in_m * math.cos(heading), ey - lead_in_m * math.sin(heading))
        points = [(a.x_m, a.y_m), lead, (ex, ey)]
        for p, q in itertools.pairwise(points):
            length = math.dist(p, q)
            if length > 1e-6:
                bearing = math.atan2(q[1] - p[1], q[0] - p[0])
                out.append(Straight(Pose(p[0], p[1], bearing), length, TRANSIT))
    return Path(tuple(out))


def run_lake(name: str, path: str, swath: float, time_limit_s: float) -> dict:
    import numpy as np

    from mission_planner.flown import flown_report, mission_geometry
    from mission_planner.mission import MavCmd, build_mission, get_profile
    from mission_planner.missions import default_arc_tolerance_m
    from mission_planner.planner import plan
    from mission_planner.sim.vehicle import SimParams, simulate

    result = plan(
        path,
        swath_width=swath,
        turn_radius=RADIUS_M,
        time_limit_s=time_limit_s,
        seed=0,
        vehicle="plane",
    )
    area = result.area
    profile = get_profile("plane", turn_radius_m=RADIUS_M)
    start = result.tours[0].start
    lon, lat = area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    a = result.sweep_angle_rad
    winds = {
        "calm": (0.0, 0.0),
        "wind across": (-WIND_M_S * math.sin(a), WIND_M_S * math.cos(a)),
        "wind along": (WIND_M_S * math.cos(a), WIND_M_S * math.sin(a)),
    }
    l1 = 0.75 * 17.0 * profile.speed_m_s / math.pi
    rows = []

    def fly(variant: str, flown_path, arc: float, wind: str, lead_in_m: float | None) -> None:
        mission = build_mission(
            flown_path,
            area.to_lonlat,
            profile,
            home_lonlat=(float(lon[0]), float(lat[0])),
            arc_tolerance_m=arc,
            pass_markers=True,
            max_items=65535,
        )
        params = SimParams.for_vehicle(
            "plane",
            turn_radius_m=RADIUS_M,
            wp_radius_m=profile.acceptance_radius_m,
            current_m_s=winds[wind],
        )
        sim = simulate(mission, params, area.from_lonlat_xy)
        geometry = mission_geometry(mission, area.from_lonlat_xy)
        report = flown_report(geometry, sim.track, area.polygon, swath, vehicle="plane")
        rows.append(
            {
                "lake": name,
                "swath_m": swath,
                "variant": variant,
                "wind": wind,
                "arc_tolerance_m": arc,
                "lead_in_m": lead_in_m,
                "items": sum(1 for it in mission.items if it.command != MavCmd.JUMP_TAG),
                "passes": len(report.passes),
                "achieved_coverage": report.achieved_coverage,
                "lost_passes": len(report.lost_passes),
                "time_h": report.time_s / 3600.0,
                "completed": report.completed,
            }
        )

    default_arc = default_arc_tolerance_m(swath)
    for wind in winds:
        fly("sampled", result.path, default_arc, wind, None)
    fly("sampled", result.path, 3.0, "calm", None)
    for share in LEAD_INS_L1:
        lead = share * l1
        for wind in winds if share >= 1.0 else ("calm",):
            fly(f"free, lead-in {share:g} L1", _lead_in_path(result.path, lead), 1.0, wind, lead)
    base = {
        r["wind"]: r
        for r in rows
        if r["variant"] == "sampled" and r["arc_tolerance_m"] == default_arc
    }
    for r in rows:
        r["time_vs_sampled"] = r["time_h"] / base[r["wind"]]["time_h"]
        r["items_vs_sampled"] = r["items"] / base[r["wind"]]["items"]
    return {"rows": rows, "l1_m": l1}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lakes", default=",".join(LAKES))
    parser.add_argument("--time-limit", type=float, default=5.0)
    parser.add_argument("--name", default="plane_turns")
    args = parser.parse_args()
    rows = []
    for name in args.lakes.split(","):
        path, swath = LAKES[name]
        out = in_fresh_process(run_lake, name, str(path), swath, args.time_limit)
        if "error" in out:
            rows.append({"lake": name, "error": out["error"]})
            print(json.dumps(rows[-1]), flush=True)
            continue
        for row in out["rows"]:
            row["l1_m"] = out["l1_m"]
            print(json.dumps(row), flush=True)
            rows.append(row)
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("swath_m", "swath m", ".0f"),
            ("variant", "variant", ""),
            ("wind", "wind", ""),
            ("arc_tolerance_m", "arc tol m", "g"),
            ("lead_in_m", "lead-in m", ".0f"),
            ("items", "items", ""),
            ("items_vs_sampled", "items / sampled", ".2f"),
            ("achieved_coverage", "coverage as flown", ".3%"),
            ("lost_passes", "lost passes", ""),
            ("passes", "passes", ""),
            ("time_h", "time h", ".3f"),
            ("time_vs_sampled", "time / sampled", ".3f"),
            ("completed", "completed", ""),
            ("error", "error", ""),
        ],
    )
    write_results(args.name, rows, table)


if __name__ == "__main__":
    main()
