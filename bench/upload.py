"""Mission upload benchmark: our pymavlink client vs MAVSDK's mission_raw, same mock, same run.

Uploads 100- and 600-item missions to the mock autopilot on loopback at 0 % and 20 % packet
loss each way, with each backend, verifying every upload by read-back; then counts mission
items per km of survey line against the arc tolerance. Prints one JSON line per measurement,
a table, and writes bench/results/upload.json.

The mock's re-request timer is 0.05 s instead of ArduPilot's 1 s (and our read-back retry the
same), so a lossy run takes seconds, not minutes; MAVSDK's own timers cannot be set from
Python. Compare the backends with each other, not the seconds with a real radio link.

    python bench/upload.py [--repeat 3] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

from mission_planner.errors import MissionPlannerError
from mission_planner.link import ProtocolTiming, connect
from mission_planner.mission import Mission, MissionItem, build_mission, get_profile, home_item
from mission_planner.sim.mock_autopilot import Faults, MockAutopilot, MockTiming
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()
MOCK = MockTiming(rerequest_s=0.05, upload_timeout_s=8.0, heartbeat_s=0.2)
GCS = ProtocolTiming(heartbeat_timeout_s=5.0, retry_s=1.5, item_retry_s=0.05, idle_timeout_s=10.0)
RESULTS = Path(__file__).resolve().parent / "results" / "upload.json"


def mission_of(n: int) -> Mission:
    """An n-item boat mission: home, speed, waypoints of a lawnmower survey, RTL."""
    passes = 8
    while True:
        full = build_mission(
            lawnmower_path(passes),
            PROJ.to_lonlat,
            get_profile("boat"),
            home_lonlat=PROJ.origin,
            max_items=100_000,
        )
        if len(full.items) >= n:
            break
        passes *= 2
    items: list[MissionItem] = [home_item(PROJ.lat0, PROJ.lon0), *full.items[1 : n - 1]]
    items.append(full.items[-1])  # RTL
    items = [it.with_seq(i) for i, it in enumerate(items)]
    return Mission(tuple(items), "boat", PROJ.lat0, PROJ.lon0, speed_m_s=2.0)


def run_once(backend: str, mission: Mission, loss: float, seed: int, timeout_s: float) -> dict:
    faults = Faults.lossy(loss)
    row: dict = {"backend": backend, "items": len(mission.items), "loss": loss, "seed": seed}
    with MockAutopilot("boat", faults=faults, timing=MOCK, seed=seed) as mock:
        t0 = time.perf_counter()
        try:
            with connect(mock.udp_connection, backend=backend, timing=GCS) as client:
                report = client.upload(mission, timeout_s=timeout_s)
            row.update(
                ok=report.ok,
                upload_s=round(report.transfer_s, 3),
                verify_s=round(report.verify_s, 3),
                total_s=round(time.perf_counter() - t0, 3),
                ack=report.ack,
                notes=[n for n in report.notes if "not stored" not in n],
            )
        except MissionPlannerError as err:
            row.update(
                ok=False,
                total_s=round(time.perf_counter() - t0, 3),
                error=f"{type(err).__name__}: {err}"[:300],
            )
        row["vehicle_rerequests"] = mock.stats.rerequests
        row["stored_exact"] = _stored_ok(mission, mock.mission())
    return row


def _stored_ok(mission: Mission, stored: tuple[MissionItem, ...]) -> bool:
    if len(stored) != len(mission.items):
        return False
    return all(
        (a.command, a.x, a.y) == (b.command, b.x, b.y) or a.command != 16
        for a, b in zip(mission.items[1:], stored[1:], strict=True)
    )


def upload_bench(repeat: int, sizes: tuple[int, ...], losses: tuple[float, ...]) -> list[dict]:
    rows = []
    for n in sizes:
        mission = mission_of(n)
        for loss in losses:
            reps = repeat if loss == 0 else max(1, repeat - 1)
            for backend in ("pymavlink", "mavsdk"):
                for seed in range(reps):
                    row = run_once(backend, mission, loss, seed, timeout_s=300.0)
                    print(json.dumps({"bench": "upload", **row}), flush=True)
                    rows.append(row)
    return rows


def items_per_km_bench(tolerances: tuple[float, ...]) -> list[dict]:
    cases = {
        "boat": (get_profile("boat"), lawnmower_path(20, 400.0, 16.0, 8.0)),
        "plane": (get_profile("plane"), lawnmower_path(8, 2000.0, 100.0, 50.0)),
    }
    rows = []
    for vehicle, (prof, path) in cases.items():
        km = path.coverage_length_m / 1000.0
        for tol in tolerances:
            m = build_mission(
                path,
                PROJ.to_lonlat,
                prof,
                home_lonlat=PROJ.origin,
                arc_tolerance_m=tol,
                max_items=100_000,
            )
            row = {
                "vehicle": vehicle,
                "turn_radius_m": prof.turn_radius_m if vehicle == "plane" else 8.0,
                "arc_tolerance_m": tol,
                "items": len(m.items),
                "survey_km": round(km, 3),
                "items_per_km": round(len(m.items) / km, 1),
            }
            print(json.dumps({"bench": "items_per_km", **row}), flush=True)
            rows.append(row)
    return rows


def _median(rows: list[dict], key: str) -> float:
    vals = [r[key] for r in rows if r.get("ok") and key in r]
    return statistics.median(vals) if vals else math.nan


def table(upload: list[dict], per_km: list[dict]) -> str:
    lines = ["", "upload + read-back against the mock (median seconds; ok = runs verified)", ""]
    lines.append(
        "| items | loss | backend   | upload s | verify s | total s | ok   | ratio total |"
    )
    lines.append(
        "|------:|-----:|-----------|---------:|---------:|--------:|------|------------:|"
    )
    keys = sorted({(r["items"], r["loss"]) for r in upload})
    for n, loss in keys:
        group = {
            b: [r for r in upload if (r["items"], r["loss"], r["backend"]) == (n, loss, b)]
            for b in ("pymavlink", "mavsdk")
        }
        base = _median(group["pymavlink"], "total_s")
        for b, rows in group.items():
            ok = sum(bool(r.get("ok")) for r in rows)
            total = _median(rows, "total_s")
            ratio = total / base if base == base and total == total else math.nan
            if ok:
                lines.append(
                    f"| {n:5d} | {loss:4.0%} | {b:<9} | {_median(rows, 'upload_s'):8.2f} | "
                    f"{_median(rows, 'verify_s'):8.2f} | {total:7.2f} | {ok}/{len(rows)}  | "
                    f"{ratio:11.2f} |"
                )
            else:
                lines.append(
                    f"| {n:5d} | {loss:4.0%} | {b:<9} |   failed |   failed |  failed | "
                    f"{ok}/{len(rows)}  |           - |"
                )
    failures = [r for r in upload if not r.get("ok")]
    if failures:
        lines += ["", "failed runs:"]
        lines += [
            f"  {r['backend']} {r['items']} items {r['loss']:.0%} seed {r['seed']}: "
            f"{r.get('error', 'not verified')} (after {r['total_s']:.0f} s; vehicle "
            f"{'holds the mission' if r.get('stored_exact') else 'does NOT hold the mission'})"
            for r in failures
        ]
    lines += ["", "mission items per km of survey line", ""]
    lines.append("| vehicle | turn radius m | arc tolerance m | items | items/km |")
    lines.append("|---------|--------------:|----------------:|------:|---------:|")
    for r in per_km:
        lines.append(
            f"| {r['vehicle']:<7} | {r['turn_radius_m']:13.0f} | {r['arc_tolerance_m']:15.2f} | "
            f"{r['items']:5d} | {r['items_per_km']:8.1f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per case at 0 %% loss (default 3)")
    ap.add_argument("--quick", action="store_true", help="100 items only, one run each")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument(
        "--table-from",
        type=Path,
        default=None,
        metavar="JSON",
        help="only print the table of an earlier run's results file",
    )
    args = ap.parse_args(argv)
    if args.table_from is not None:
        doc = json.loads(args.table_from.read_text())
        print(table(doc["upload"], doc["items_per_km"]))
        return 0
    sizes = (100,) if args.quick else (100, 600)
    repeat = 1 if args.quick else args.repeat
    t0 = time.perf_counter()
    upload = upload_bench(repeat, sizes, (0.0, 0.2))
    per_km = items_per_km_bench((0.05, 0.1, 0.3, 1.0, 3.0))
    text = table(upload, per_km)
    print(text)
    doc = {
        "bench": "upload",
        "mock_timing": vars(MOCK) if hasattr(MOCK, "__dict__") else str(MOCK),
        "gcs_timing": {k: getattr(GCS, k) for k in GCS.__dataclass_fields__},
        "host": {
            "python": sys.version.split()[0],
            "machine": platform.machine(),
            "system": platform.system(),
        },
        "wall_s": round(time.perf_counter() - t0, 1),
        "upload": upload,
        "items_per_km": per_km,
        "table": text,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1, default=str) + "\n")
    tmp.replace(args.out)
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
