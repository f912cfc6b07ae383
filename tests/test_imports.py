"""The light commands stay light: no numba, OR-Tools, SciPy or matplotlib to print --help or
to download a mission (measured in a fresh interpreter, as a user's shell runs them)."""

from __future__ import annotations

import json
import subprocess
import sys

from mission_planner.sim.mock_autopilot import MockAutopilot
from tests.conftest import ROOT
from tests.link.link_support import FAST_CLI, FAST_MOCK

HEAVY = ("numba", "ortools", "scipy", "matplotlib")
_PROBE = """
import contextlib, io, json, sys
from mission_planner.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        rc = main(sys.argv[1:])
    except SystemExit as exc:
        rc = exc.code
print(json.dumps({"rc": rc, "heavy": [m for m in HEAVY if m in sys.modules]}))
""".replace("HEAVY", repr(HEAVY))


def _probe(*args: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *args], capture_output=True, text=True, cwd=ROOT, timeout=60
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_help_and_version_load_no_solver_or_plotting_library():
    for args in (["--help"], ["--version"], ["plan", "--help"], ["upload", "--help"]):
        found = _probe(*args)
        assert found == {"rc": 0, "heavy": []}, args


def test_download_loads_no_solver_or_plotting_library(tmp_path):
    with MockAutopilot("boat", timing=FAST_MOCK) as mock:
        out = tmp_path / "vehicle.plan"
        where = ["--connection", mock.udp_connection, "--out", str(out)]
        found = _probe("download", *where, *FAST_CLI)
    assert found == {"rc": 0, "heavy": []}
    assert json.loads(out.read_text())["fileType"] == "Plan"


def test_every_import_between_parts_goes_down_the_flow():
    """design.md's flow as layers: no part imports from a later one (lazy imports included)."""
    from mission_planner.testing.import_graph import edges_against_the_flow, part_edges

    edges = part_edges()
    assert edges["planner"] >= {"layout", "request", "summary", "coverage"}  # the scan works
    assert edges_against_the_flow(edges) == []
    # and the check can fail: an edge up the flow is reported
    assert edges_against_the_flow({"coverage": {"planner"}}) == [("coverage", "planner")]
