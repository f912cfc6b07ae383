"""Light imports and a readable pipeline: the figures issue 15 asked for, on this checkout.

Prints and writes ``bench/results/imports.{json,md}``:
* statements in ``planner.plan`` and ``planner.plan_request`` (AST, nested ones counted);
* wall time of ``mission-planner --help`` and of ``import mission_planner.planner`` in a fresh
  interpreter (median of 5), and which heavy libraries ``--help`` loads;
* every import edge between the package's parts, and those against the flow
  (``mission_planner.testing.import_graph.LAYERS``).
Run ``python bench/imports.py [--ref REV]``: with ``--ref``, the same figures for that commit
(checked out in a temporary worktree) on the same machine, side by side.
"""

from __future__ import annotations

import argparse
import ast
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench._common import print_table, write_results
from mission_planner.testing.import_graph import edges_against_the_flow, part_edges

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numba", "ortools", "scipy", "matplotlib")
_HELP = (
    "import contextlib, io, sys\n"
    "from mission_planner.cli import main\n"
    "with contextlib.redirect_stdout(io.StringIO()):\n"
    "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
    f"print([m for m in {HEAVY!r} if m in sys.modules])\n"
)


def _statements(tree: ast.AST, name: str) -> int | None:
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return sum(isinstance(n, ast.stmt) for n in ast.walk(node)) - 1
    return None


def _median_run(code: str, cwd: Path) -> tuple[float, str]:
    times, out = [], ""
    for _ in range(5):
        t0 = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-c", code],
            cwd=cwd,
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONPATH": str(cwd), "PATH": ""},
        )
        times.append(time.perf_counter() - t0)
        out = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ""
    return statistics.median(times), out


def measure(tree_root: Path) -> dict:
    planner = ast.parse((tree_root / "mission_planner" / "planner.py").read_text())
    help_s, heavy = _median_run(_HELP, tree_root)
    import_s, _ = _median_run("import mission_planner.planner", tree_root)
    edges = part_edges(tree_root / "mission_planner")
    graph = {"edges": {k: sorted(v) for k, v in sorted(edges.items())}}
    graph["against"] = edges_against_the_flow(edges)
    return {
        "plan_statements": _statements(planner, "plan"),
        "plan_request_statements": _statements(planner, "plan_request"),
        "help_s": help_s,
        "help_loads": heavy,
        "import_planner_s": import_s,
        "edges": graph,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", help="also measure this commit (a temporary worktree)")
    args = ap.parse_args()
    trees = {"this checkout": ROOT}
    tmp = None
    if args.ref:
        tmp = tempfile.mkdtemp(prefix="mp-ref-")
        subprocess.run(["git", "worktree", "add", "-q", tmp, args.ref], cwd=ROOT, check=True)
        trees = {f"at {args.ref}": Path(tmp), **trees}
    try:
        found = {label: measure(path) for label, path in trees.items()}
    finally:
        if tmp:
            subprocess.run(["git", "worktree", "remove", "--force", tmp], cwd=ROOT, check=False)
    rows = []
    for label, m in found.items():
        graph = m["edges"]
        edges = graph.get("edges", {})
        rows.append(
            {
                "tree": label,
                "plan() statements": m["plan_statements"],
                "plan_request statements": m["plan_request_statements"],
                "--help s": round(m["help_s"], 3),
                "--help loads": ", ".join(json.loads(m["help_loads"].replace("'", '"')) or [])
                or "none",
                "import planner s": round(m["import_planner_s"], 3),
                "part edges": sum(len(v) for v in edges.values()),
                "against the flow": len(graph.get("against", [])),
            }
        )
    table = print_table(rows, [(k, k, "") for k in rows[0]])
    edges = found["this checkout"]["edges"]["edges"]
    lines = [f"- {src} -> {', '.join(dst)}" for src, dst in edges.items()]
    print("\nimport edges between parts (this checkout):\n" + "\n".join(lines))
    write_results("imports", [*rows, {"edges": edges}], table + "\n\n" + "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
