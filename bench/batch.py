"""``mission-planner batch`` on 1 and on 2 Dask workers, the same runs, in the same session: the
wall time of each and their ratio (what the second worker buys on this machine).

    python bench/batch.py [--lakes all] [--swaths 60,120] [--vehicle plane] [--radius 30]
                          [--time-limit 10] [--workers 1,2] [--endurance H]
                          [--name batch]

Each batch writes into its own temporary folder; the table has one row per worker count
(runs, ok, failed, wall s, runs per minute, speed-up against the first) and the per-run rows
of the last batch go to bench/results/<name>_runs.md. Writes bench/results/<name>.json/.md.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import print_table, shared_lakes, write_results


def _batch(lakes: list[Path], args: argparse.Namespace, workers: int) -> tuple[dict, list[dict]]:
    out = Path(tempfile.mkdtemp()) / "runs"
    argv = [sys.executable, "-m", "mission_planner.cli", "batch", *map(str, lakes)]
    argv += ["--swath-width", args.swaths, "--turn-radius", str(args.radius)]
    argv += ["--vehicle", args.vehicle, "--time-limit", str(args.time_limit)]
    if args.endurance is not None:
        argv += ["--endurance", args.endurance]
    argv += ["--workers", str(workers), "--out", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    print(done.stdout, flush=True)
    with open(out / "summary.csv", newline="") as f:
        runs = list(csv.DictReader(f))
    ok = sum(r["status"] == "ok" for r in runs)
    row = {
        "workers": workers,
        "runs": len(runs),
        "ok": ok,
        "failed": len(runs) - ok,
        "wall_s": wall,
        "runs_per_min": 60 * len(runs) / wall,
        "plan_s_sum": sum(float(r["plan_s"] or 0) for r in runs),
    }
    return row, runs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lakes", default="all")
    ap.add_argument("--swaths", default="60,120")
    ap.add_argument("--vehicle", default="plane")
    ap.add_argument("--radius", type=float, default=30.0)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--endurance", default=None, help="hours (a list runs each)")
    ap.add_argument("--name", default="batch")
    args = ap.parse_args()
    lakes = shared_lakes()
    if args.lakes != "all":
        wanted = set(args.lakes.split(","))
        lakes = [p for p in lakes if p.stem in wanted]
    rows, runs = [], []
    for workers in (int(w) for w in args.workers.split(",")):
        row, runs = _batch(lakes, args, workers)
        row["speedup"] = rows[0]["wall_s"] / row["wall_s"] if rows else 1.0
        print(row, flush=True)
        rows.append(row)
    table = print_table(
        rows,
        [
            ("workers", "workers", ""),
            ("runs", "runs", ""),
            ("ok", "ok", ""),
            ("failed", "failed", ""),
            ("wall_s", "wall s", ".0f"),
            ("runs_per_min", "runs / min", ".2f"),
            ("plan_s_sum", "sum of run s", ".0f"),
            ("speedup", "speed-up", ".2f"),
        ],
    )
    header = (
        f"{len(lakes)} lakes x swaths {args.swaths} m, {args.vehicle}, radius {args.radius:g} m, "
        f"--time-limit {args.time_limit:g} s; one batch per worker count, same machine, same run.\n"
    )
    write_results(args.name, rows, header + "\n" + table)
    runs_table = print_table(
        runs,
        [
            ("run", "run", ""),
            ("status", "status", ""),
            ("total_length_km", "km", ""),
            ("coverage", "coverage", ""),
            ("sorties", "sorties", ""),
            ("plan_s", "plan s", ""),
            ("error", "error", ""),
        ],
    )
    write_results(f"{args.name}_runs", runs, runs_table)


if __name__ == "__main__":
    main()
