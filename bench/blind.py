"""Benchmark of blind coverage: CCR, plan length, graph size and time, thesis vs greedy planner.

For each environment of ``geodata/blind`` and each θmax: the certainly covered fraction of W
and of the Theorem 3 bound, plan length (actions), graph size and times, for the thesis's
Algorithm 5 and for the lazy greedy + shortening, side by side (the ratio column compares
plan lengths in the same process), plus the Monte Carlo check's violations (must be 0).

    python bench/blind.py [--envs office,cave] [--thetas 0.5,1] [--mc-runs 1000]   # ~4 min
    python bench/blind.py --mc-runs 10000 --mc-runs-thesis 1000 --tag mc10k   # ~20 min

Prints one JSON line per (environment, θ) and a table; writes bench/results/blind.json and
bench/results/blind.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from mission_planner.blind import monte_carlo, plan_blind, prepare
from mission_planner.blind.environments import ENVIRONMENTS
from mission_planner.blind.files import load_environment, write_files

RESULTS = Path(__file__).resolve().parent / "results"
GEODATA = Path(__file__).resolve().parents[1] / "geodata" / "blind"


def _row(name: str, res, mc: dict, t_plan: float) -> dict:
    th, gr = res.plans["thesis"], res.plans["greedy"]
    return {
        "env": name,
        "theta_max_deg": res.theta_deg,
        "bound_fraction": round(res.bound_fraction, 4),
        "nodes": res.graph.nodes.size,
        "edges": res.graph.size,
        "graph_s": round(res.graph_time_s, 2),
        "thesis_ccr": round(th.ccr_fraction, 4),
        "thesis_ccr_of_bound": round(th.ccr_fraction_of_bound, 4),
        "thesis_actions": th.n_actions,
        "thesis_s": round(th.time_s, 2),
        "greedy_ccr": round(gr.ccr_fraction, 4),
        "greedy_ccr_of_bound": round(gr.ccr_fraction_of_bound, 4),
        "greedy_actions": gr.n_actions,
        "greedy_s": round(gr.time_s, 2),
        "length_ratio": round(gr.n_actions / max(th.n_actions, 1), 3),
        "total_s": round(t_plan, 2),
        **mc,
    }


def _mc(res, planner: str, runs: int, seed: int) -> tuple[int, int, float, float]:
    if runs <= 0:
        return 0, -1, 0.0, float("nan")
    t0 = time.perf_counter()
    rep = monte_carlo(
        res.cspace.boundary,
        res.graph,
        res.plans[planner].plan,
        res.start.xy_m,
        res.start.edge,
        res.radius_m,
        runs=runs,
        seed=seed,
        union_runs=2,
    )
    return runs, rep.violations, time.perf_counter() - t0, rep.max_coverage_excess_m


def _v(violations: int) -> str:
    """Violations, or a dash where the check was not run."""
    return "—" if violations < 0 else str(violations)


def _table(rows: list[dict]) -> str:
    head = (
        "| env | θ° | bound | nodes | edges | thesis CCR (of bound) | thesis actions | "
        "greedy CCR (of bound) | greedy actions | greedy/thesis length | MC runs g/t | "
        "violations g/t | time s (graph+plans / MC) |"
    )
    lines = [head, "|" + "---|" * 13]
    for r in rows:
        lines.append(
            f"| {r['env']} | {r['theta_max_deg']:g} | {r['bound_fraction']:.1%} | {r['nodes']} | "
            f"{r['edges']} | {r['thesis_ccr']:.1%} ({r['thesis_ccr_of_bound']:.1%}) | "
            f"{r['thesis_actions']} | {r['greedy_ccr']:.1%} ({r['greedy_ccr_of_bound']:.1%}) | "
            f"{r['greedy_actions']} | {r['length_ratio']:.2f} | "
            f"{r['mc_runs_greedy']}/{r['mc_runs_thesis']} | "
            f"{_v(r['violations_greedy'])}/{_v(r['violations_thesis'])} | "
            f"{r['total_s']:.1f} / {r['mc_s']:.1f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", default=",".join(ENVIRONMENTS))
    ap.add_argument("--thetas", default="0.5,1,1.5,2,2.5,3")
    ap.add_argument("--radius", type=float, default=0.3)
    ap.add_argument("--mc-runs", type=int, default=1_000, help="runs for each greedy plan")
    ap.add_argument(
        "--mc-runs-thesis", type=int, default=0, help="runs for each (long) thesis plan"
    )
    ap.add_argument("--tag", default="", help="write bench/results/blind-<tag>.* instead")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-write", action="store_true", help="do not write bench/results/blind*")
    args = ap.parse_args(argv)
    rows = []
    t_all = time.perf_counter()
    for name in args.envs.split(","):
        # The committed files, exactly as the CLI reads them.
        env = load_environment(GEODATA / f"{name}.geojson", radius_m=args.radius)
        start = tuple(env.properties["start_xy_m"])
        prepared = prepare(env.polygon, start, args.radius)
        for theta in (float(t) for t in args.thetas.split(",")):
            t0 = time.perf_counter()
            res = plan_blind(
                env.polygon,
                start,
                radius_m=args.radius,
                theta_deg=theta,
                prepared=prepared,
            )
            t_plan = time.perf_counter() - t0
            g_runs, g_bad, g_s, g_excess = _mc(res, "greedy", args.mc_runs, args.seed)
            t_runs, t_bad, t_s, t_excess = _mc(res, "thesis", args.mc_runs_thesis, args.seed)
            mc = {
                "mc_runs_greedy": g_runs,
                "violations_greedy": g_bad,
                "mc_runs_thesis": t_runs,
                "violations_thesis": t_bad,
                "mc_s": round(g_s + t_s, 1),
                "closest_approach_m": float(np.nanmax([g_excess, t_excess])),
            }
            row = _row(name, res, mc, t_plan)
            rows.append(row)
            print(json.dumps(row), flush=True)
    table = _table(rows)
    print(table)
    total = time.perf_counter() - t_all
    print(f"total {total:.0f} s on {os.cpu_count()} CPUs ({platform.processor() or 'cpu'})")
    if not args.no_write:
        meta = {
            "command": "python bench/blind.py "
            + " ".join(argv if argv is not None else sys.argv[1:]),
            "total_s": round(total, 1),
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
        }
        md = (
            "# Blind coverage benchmark\n\n"
            f"`{meta['command'].strip()}` — {meta['total_s']} s on {meta['cpus']} CPUs.\n"
            "CCR = certainly covered fraction of W (in brackets: of the Theorem 3 bound). "
            "Violations must be 0.\n\n" + table + "\n"
        )
        stem = f"blind-{args.tag}" if args.tag else "blind"
        doc = json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n"
        write_files(
            RESULTS,
            {
                f"{stem}.json": doc.encode(),
                f"{stem}.md": md.encode(),
            },
            overwrite=True,
        )
    bad = sum(max(r["violations_greedy"], 0) + max(r["violations_thesis"], 0) for r in rows)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
