"""The thesis's reduction experiments (Figures 4.8-4.11) on the two thesis-like fields.

    python bench/reductions.py [--solvers ortools,native] [--time-limit S]

For every graph reduction and solver: turn radius varied at footprint (swath) 10, and footprint
varied at turn radius 15; tour length and solve time. Prints a table, writes
bench/results/reductions.json/.md and reductions.png.
"""

from __future__ import annotations

import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from _common import RESULTS, ROOT, print_table, write_results

from mission_planner.coverage.solvers import SOLVERS
from mission_planner.planner import plan

FIELDS = ["thesis_wrap", "thesis_two_holes"]
GRAPHS = [
    "complete",
    "specified",
    "alternating",
    "restricted:1",
    "specified+restricted:1",
    "alternating+restricted:1",
]
RADII = [5.0, 10.0, 15.0, 20.0, 30.0]  # at footprint 10
FOOTPRINTS = [5.0, 10.0, 15.0, 20.0]  # at radius 15


def run_case(field: str, swath: float, radius: float, graph: str, solver: str, limit: float):
    row = {"field": field, "swath_m": swath, "radius_m": radius, "graph": graph, "solver": solver}
    try:
        result = plan(
            ROOT / "geodata" / f"{field}.geojson",
            swath_width=swath,
            turn_radius=radius,
            angle_deg=0.0,  # the thesis fixes the sweep direction
            graph=graph,
            solver=solver,
            time_limit_s=limit,
            vehicle="plane",
        )
    except Exception as exc:  # an infeasible reduction is a result, shown as such
        return row | {"error": f"{type(exc).__name__}: {exc}"}
    s = result.summary.to_dict()
    return row | {
        "passes": s["passes"],
        "tour_m": s["total_length_m"],
        "transit_m": s["transit_length_m"],
        "solve_s": s["solve_time_s"],
        "coverage": s["coverage_fraction"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "--solvers", default=",".join(k for k in ("ortools", "native") if k in SOLVERS)
    )
    parser.add_argument("--time-limit", type=float, default=2.0)
    args = parser.parse_args()
    rows = []
    cases = [(10.0, r) for r in RADII] + [(f, 15.0) for f in FOOTPRINTS if f != 10.0]
    for field in FIELDS:
        for swath, radius in cases:
            for graph in GRAPHS:
                for solver in args.solvers.split(","):
                    row = run_case(field, swath, radius, graph, solver, args.time_limit)
                    print(json.dumps(row), flush=True)
                    rows.append(row)
    table = print_table(
        rows,
        [
            ("field", "field", ""),
            ("swath_m", "footprint", ".0f"),
            ("radius_m", "radius", ".0f"),
            ("graph", "graph", ""),
            ("solver", "solver", ""),
            ("passes", "passes", ""),
            ("tour_m", "tour m", ".1f"),
            ("solve_s", "solve s", ".2f"),
            ("error", "error", ""),
        ],
    )
    write_results("reductions", rows, table)
    _plot(rows)


#: One colour per graph, one line style per solver: twelve series stay apart.
SOLVER_STYLE = {
    "native": {"linestyle": "-", "marker": "o"},
    "ortools": {"linestyle": "--", "marker": "s", "markerfacecolor": "none"},
}


def _plot(rows: list[dict]) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    for col, field in enumerate(FIELDS):
        for row_i, (vary, fixed_key, fixed) in enumerate(
            (("radius_m", "swath_m", 10.0), ("swath_m", "radius_m", 15.0))
        ):
            ax = axes[row_i, col]
            for colour, graph in enumerate(GRAPHS):
                for solver in sorted({r["solver"] for r in rows}):
                    pts = sorted(
                        (r[vary], r["tour_m"])
                        for r in rows
                        if r["field"] == field
                        and r["graph"] == graph
                        and r["solver"] == solver
                        and r[fixed_key] == fixed
                        and "tour_m" in r
                    )
                    if pts:
                        ax.plot(
                            *zip(*pts, strict=True),
                            color=f"C{colour}",
                            **SOLVER_STYLE.get(solver, {"marker": "o"}),
                            label=f"{graph} / {solver}",
                        )
            ax.set_title(f"{field}: {'radius' if vary == 'radius_m' else 'footprint'} varied")
            ax.set_xlabel("turn radius" if vary == "radius_m" else "footprint (swath)")
            ax.set_ylabel("tour length m")
    axes[0, 0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(RESULTS / "reductions.png", dpi=110)


if __name__ == "__main__":
    main()
