"""Gap to the proven optimum on 20 seeded small coverage instances (<= 30 passes).

    python bench/optimality.py [--time-limit S] [--exact-time-limit S] [--count 20]

Each instance is a random wavy field with an island, decomposed and sliced like a lake, its
GTSP built with Dubins weights. The exact solver proves the optimum; native and OR-Tools run at
the same time limit. Prints a table, writes bench/results/optimality.json/.md.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from _common import print_table, write_results
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.graph import build_problem
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.solvers import SOLVERS, solve


def field(seed: int) -> MultiPolygon:
    """A wavy field about 300 m across with one island, seeded."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * math.pi, 60, endpoint=False)
    r = 150 + sum(30 / k * rng.normal() * np.cos(k * t + rng.uniform(0, 6)) for k in range(2, 6))
    hole_r = 25 + 10 * rng.random()
    c = rng.uniform(-40, 40, 2)
    hole = np.column_stack([c[0] + hole_r * np.cos(t), c[1] + hole_r * np.sin(t)])[::-1]
    return MultiPolygon([Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]), [hole])])


def instance(seed: int, max_passes: int = 30):
    rng = np.random.default_rng(1000 + seed)
    poly = field(seed)
    angle = rng.uniform(0, math.pi)
    swath = 12.0
    passes = make_passes(decompose(poly, angle), swath)
    while len(passes) > max_passes:
        swath *= 1.15
        passes = make_passes(decompose(poly, angle), swath)
    radius = float(rng.choice([10.0, 15.0, 25.0]))
    return build_problem(passes, (0.0, -200.0), radius), len(passes), swath, radius


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, default=20)
    parser.add_argument("--time-limit", type=float, default=2.0)
    parser.add_argument("--exact-time-limit", type=float, default=60.0)
    args = parser.parse_args()
    heuristics = [k for k in ("native", "ortools") if k in SOLVERS]
    rows = []
    for seed in range(args.count):
        problem, n, swath, radius = instance(seed)
        exact = solve(problem, "exact", time_limit_s=args.exact_time_limit, seed=seed)
        row = {
            "seed": seed,
            "passes": n,
            "swath_m": round(swath, 1),
            "radius_m": radius,
            "exact_m": exact.cost,
            "exact_status": exact.status,
            "exact_bound_m": exact.lower_bound,
            "exact_s": exact.solve_time_s,
        }
        for name in heuristics:
            sol = solve(problem, name, time_limit_s=args.time_limit, seed=seed)
            row[f"{name}_gap_pct"] = 100 * (sol.cost - exact.cost) / exact.cost
            row[f"{name}_s"] = sol.solve_time_s
        print(json.dumps(row), flush=True)
        rows.append(row)
    proven = [r for r in rows if r["exact_status"] == "optimal"]
    summary = {"seed": "mean (proven only)", "passes": len(proven)}
    for name in heuristics:
        gaps = [r[f"{name}_gap_pct"] for r in proven]
        summary[f"{name}_gap_pct"] = float(np.mean(gaps)) if gaps else None
        summary[f"{name}_at_opt"] = sum(g <= 1e-6 for g in gaps)
    columns = [
        ("seed", "seed", ""),
        ("passes", "passes", ""),
        ("radius_m", "radius", ".0f"),
        ("exact_m", "optimum m", ".1f"),
        ("exact_status", "status", ""),
        ("exact_s", "exact s", ".1f"),
    ]
    for name in heuristics:
        columns += [
            (f"{name}_gap_pct", f"{name} gap %", ".3f"),
            (f"{name}_at_opt", f"{name} at opt", ""),
        ]
    table = print_table([*rows, summary], columns)
    write_results("optimality", [*rows, summary], table)


if __name__ == "__main__":
    main()
