"""`mission-planner plan --vehicle boat`: the checks printed, and an unsafe path refused."""

from __future__ import annotations

import json

from mission_planner.boat.transits import WaterTransits
from mission_planner.cli import main
from mission_planner.coverage.dubins import dubins_path
from tests.conftest import GEODATA

SAMPLE = str(GEODATA / "sample_lake.geojson")
BOAT = [
    "--vehicle",
    "boat",
    "--swath-width",
    "60",
    "--turn-radius",
    "10",
    "--iterations",
    "300",
    "--max-items",
    "3000",
]


def test_boat_plan_prints_its_safety_checks(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["plan", SAMPLE, *BOAT, "--quiet", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "inside safe water" in text and "100.000 % of the path (5 m margin)" in text
    assert "closest to shore" in text and "reachable coverage" in text
    summary = json.loads((out / "plan.json").read_text())["summary"]
    assert summary["vehicle"] == "boat" and summary["inside_safe_water_fraction"] == 1.0
    assert summary["min_shore_distance_m"] >= 5.0


def test_shore_margin_is_passed_through(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["plan", SAMPLE, *BOAT, "--shore-margin", "15", "--quiet", "--json"]
    assert main([*args, "--out", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out.split("\nwrote")[0])
    assert summary["shore_margin_m"] == 15.0 and summary["min_shore_distance_m"] >= 15.0


def test_a_negative_margin_exits_2(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["plan", SAMPLE, *BOAT, "--shore-margin", "-1", "--quiet", "--out", str(out)]) == 2
    assert "shore-margin" in capsys.readouterr().err
    assert not out.exists()


def test_a_path_that_leaves_safe_water_writes_nothing(tmp_path, capsys, monkeypatch):
    # transits that ignore the shore: the independent check must catch them
    def straight_through(self, a, b):
        return dubins_path(a, b, self.turn_radius_m)

    monkeypatch.setattr(WaterTransits, "path", straight_through)
    monkeypatch.setattr(WaterTransits, "length", lambda self, a, b: 0.0)
    out = tmp_path / "o"
    assert main(["plan", SAMPLE, *BOAT, "--quiet", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "leaves safe water" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
