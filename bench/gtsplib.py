"""Native vs OR-Tools on the GTSPLIB and dubins/ reference instances, at equal time limits.

    python bench/gtsplib.py [--time-limit 10] [--max-clusters 200] [--instances a,b]
                            [--solvers native,ortools] [--seed 0] [--no-dubins]

Instances and best-known / optimal values come from ../shared/gtsplib (values.csv and
dubins/values.csv). For every instance with at most --max-clusters clusters, each solver runs
once in this process with the same time limit. Every run prints a JSON line. At the end come a
table of cost, gap to the reference value and time per solver, and the mean gaps. Everything
goes to bench/results/gtsplib.json/.md. Target (solver issue): native within 1 % of best known
on average up to ~200 clusters in 10 s. Runs share the machine, so times are wall clock
on whatever else it is doing.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from _common import ROOT, print_table, write_results

from mission_planner.coverage.solvers import SOLVERS, solve
from mission_planner.errors import MissionPlannerError
from mission_planner.testing.gtsplib import read_gtsp, read_values

GTSPLIB = ROOT.parent / "shared" / "gtsplib"


def instances(max_clusters: int, names: set[str] | None, dubins: bool) -> list[tuple[str, Path]]:
    """(name, path) of the instances to run, smallest first."""
    paths = sorted(GTSPLIB.glob("*.gtsp"))
    if dubins:
        paths += sorted((GTSPLIB / "dubins").glob("*.gtsp"))
    out = []
    for p in paths:
        if names is not None and p.stem not in names:
            continue
        m = _n_clusters(p)
        if m <= max_clusters:
            out.append((m, p.stem, p))
    return [(name, p) for _, name, p in sorted(out)]


def _n_clusters(path: Path) -> int:
    with path.open() as f:
        for line in f:
            if line.startswith("GTSP_SETS"):
                return int(line.split(":", 1)[1])
    raise ValueError(f"{path}: no GTSP_SETS line")


def run(name: str, path: Path, method: str, limit: float, seed: int, ref: tuple) -> dict:
    problem = read_gtsp(path)
    value, kind = ref
    row: dict[str, Any] = {
        "instance": name,
        "m": problem.n_clusters,
        "n": problem.n_vertices,
        "solver": method,
        "time_limit_s": limit,
        "reference": value,
        "reference_kind": kind,
    }
    t0 = time.perf_counter()
    try:
        sol = solve(problem, method, time_limit_s=limit, seed=seed)
    except MissionPlannerError as exc:
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["time_s"] = time.perf_counter() - t0
        return row
    row.update(
        cost=sol.cost,
        gap_pct=100.0 * (sol.cost - value) / value,
        time_s=time.perf_counter() - t0,
        status=sol.status,
        lower_bound=sol.lower_bound,
    )
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--time-limit", type=float, default=10.0, help="per run, s (default 10)")
    parser.add_argument("--max-clusters", type=int, default=200)
    parser.add_argument("--instances", help="comma-separated names (default: all that fit)")
    parser.add_argument("--solvers", default="native,ortools")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-dubins", action="store_true", help="GTSPLIB only")
    args = parser.parse_args()
    if not (GTSPLIB / "values.csv").is_file():
        raise SystemExit(f"bench needs the GTSPLIB instances in {GTSPLIB}")
    methods = args.solvers.split(",")
    unknown = [s for s in methods if s not in SOLVERS]
    if unknown:
        raise SystemExit(f"unknown solver(s) {unknown}; choose from {sorted(SOLVERS)}")
    values = read_values(GTSPLIB / "values.csv")
    values.update(read_values(GTSPLIB / "dubins" / "values.csv"))
    names = set(args.instances.split(",")) if args.instances else None

    # load (or compile) the native kernels before any clock starts
    solve(read_gtsp(GTSPLIB / "dubins" / "dubins_m8_0.gtsp"), "native", time_limit_s=0.1)
    rows = []
    for name, path in instances(args.max_clusters, names, not args.no_dubins):
        for method in methods:
            row = run(name, path, method, args.time_limit, args.seed, values[name])
            print(json.dumps(row), flush=True)
            rows.append(row)

    by_instance: dict[str, dict[str, Any]] = {}
    for r in rows:
        t = by_instance.setdefault(
            r["instance"],
            {"instance": r["instance"], "m": r["m"], "n": r["n"], "reference": r["reference"]},
        )
        t["kind"] = r["reference_kind"]
        t[f"{r['solver']}_cost"] = r.get("cost")
        t[f"{r['solver']}_gap"] = r.get("gap_pct")
        t[f"{r['solver']}_time"] = r.get("time_s")
        if "error" in r:
            t[f"{r['solver']}_cost"] = "no tour"
    table_rows = list(by_instance.values())
    summary: dict[str, Any] = {"instance": "**mean gap %**"}
    for method in methods:
        gaps = [r["gap_pct"] for r in rows if r["solver"] == method and "gap_pct" in r]
        failed = sum(1 for r in rows if r["solver"] == method and "error" in r)
        at_ref = sum(1 for g in gaps if g <= 1e-9)
        summary[f"{method}_gap"] = sum(gaps) / len(gaps) if gaps else None
        summary[f"{method}_cost"] = f"{at_ref}/{len(gaps)} at ref" + (
            f", {failed} no tour" if failed else ""
        )
    table_rows.append(summary)
    columns = [("instance", "instance", ""), ("m", "m", ""), ("reference", "best known", ".0f")]
    for method in methods:
        columns += [
            (f"{method}_cost", f"{method} cost", ""),
            (f"{method}_gap", f"{method} gap %", ".2f"),
            (f"{method}_time", f"{method} s", ".1f"),
        ]
    for r in table_rows:
        for method in methods:
            c = r.get(f"{method}_cost")
            if isinstance(c, float):
                r[f"{method}_cost"] = f"{c:.0f}"
    print()
    header = (
        f"GTSPLIB + dubins/, {args.time_limit:g} s per run, seed {args.seed}, "
        f"up to {args.max_clusters} clusters"
    )
    print(header)
    table = print_table(table_rows, columns)
    write_results("gtsplib", rows, header + "\n\n" + table)


if __name__ == "__main__":
    main()
