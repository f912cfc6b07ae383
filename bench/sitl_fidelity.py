"""The simulated vehicle against real ArduPilot SITL, on the missions SITL flew for us.

    python bench/sitl_fidelity.py [--name sitl_fidelity]

For each record in ../shared/sitl_records with a track: the SITL track, the track the earlier
simulator wrote for the same mission (``track_simulate.geojson``, the L1 boat), and a fresh
``simulate`` of it under the recorded conditions (the boat: WP_SPEED 5 m/s, a 4 m turn, from
where it drifted; the plane: the profile's defaults, calm). Figures: cross-track on passes
(the largest distance from the pass's line, the same measure for all three), flight time,
passes that lost coverage, achieved over planned coverage. Prints JSON lines and a table;
writes bench/results/<name>.json and .md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
from _common import ROOT, print_table, write_results

from mission_planner.flown import flown_report, mission_geometry
from mission_planner.geo import load_area
from mission_planner.mission import read_mission
from mission_planner.sim.vehicle import SimParams, simulate
from mission_planner.testing.recorded_track import pass_cross_track_m, read_recorded_track
from mission_planner.testing.survey import LocalProjection

RECORDS = ROOT.parent / "shared" / "sitl_records"


def _row(record: str, source: str, geometry: Any, track: Any, report: Any = None) -> dict:
    row: dict[str, Any] = {
        "record": record,
        "source": source,
        "pass_xtrack_max_m": round(max(pass_cross_track_m(geometry, track).values()), 3),
        "time_s": round(track.duration_s, 1),
    }
    if report is not None:
        row["lost_passes"] = ",".join(str(p.index) for p in report.lost_passes)
        row["achieved_over_planned"] = round(report.achieved_over_planned, 4)
    return row


def boat_rows() -> list[dict]:
    folder = RECORDS / "rover_pond_flight"
    mission = dataclasses.replace(read_mission(folder / "uploaded.waypoints"), vehicle="boat")
    proj = LocalProjection(lon0=mission.home_lon_deg, lat0=mission.home_lat_deg)
    geometry = mission_geometry(mission, proj.to_xy)
    sitl = read_recorded_track(folder / "track_sitl.geojson", geometry, proj.to_xy)
    old = read_recorded_track(folder / "track_simulate.geojson", geometry, proj.to_xy)
    start = np.array([sitl.x_m[0], sitl.y_m[0]])
    drift = start / sitl.t_s[0]  # what the water did to the disarmed boat
    params = SimParams.for_vehicle(
        "boat", cruise_speed_m_s=5.0, turn_radius_m=4.0, current_m_s=tuple(drift)
    )
    now = simulate(mission, params, proj.to_xy, start_xy=tuple(start)).track
    name = "rover_pond_flight"
    return [
        _row(name, "ArduRover SITL", geometry, sitl),
        _row(name, "simulate before (L1 boat)", geometry, old),
        _row(name, "simulate now (S-curve target, AR_PosControl)", geometry, now),
    ]


def plane_rows() -> list[dict]:
    folder = RECORDS / "plane_sortie_flight"
    mission = read_mission(folder / "uploaded.plan")
    area = load_area(ROOT / "geodata" / "sample_lake.geojson")
    geometry = mission_geometry(mission, area.from_lonlat_xy)
    rows = []
    flown = simulate(mission, SimParams.for_vehicle("plane"), area.from_lonlat_xy).track
    tracks = {
        "ArduPlane SITL": read_recorded_track(
            folder / "track_sitl.geojson", geometry, area.from_lonlat_xy
        ),
        "simulate before": read_recorded_track(
            folder / "track_simulate.geojson", geometry, area.from_lonlat_xy
        ),
        "simulate now": flown,
    }
    for source, track in tracks.items():
        report = flown_report(geometry, track, area.polygon, 60.0, vehicle="plane")
        rows.append(_row("plane_sortie_flight", source, geometry, track, report))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--name", default="sitl_fidelity")
    args = ap.parse_args()
    if not Path(RECORDS).is_dir():
        raise SystemExit(f"this bench needs the SITL records in {RECORDS}")
    rows = boat_rows() + plane_rows()
    for row in rows:
        print(json.dumps(row))
    table = print_table(
        rows,
        [
            ("record", "record", ""),
            ("source", "track", ""),
            ("pass_xtrack_max_m", "cross-track on passes, max m", ".2f"),
            ("time_s", "time s", ".0f"),
            ("lost_passes", "passes lost", ""),
            ("achieved_over_planned", "achieved / planned", ".4f"),
        ],
    )
    write_results(args.name, rows, table)


if __name__ == "__main__":
    main()
