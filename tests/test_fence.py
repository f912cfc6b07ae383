"""A plane's --fence: the whole path stays inside it, or nothing is planned."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from mission_planner.boat.fence import load_fence
from mission_planner.cli import main
from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.planner import plan
from tests.boat.lakes import area_from_metres, geojson_from_metres

# two arms joined at the top; 200 m of land between them
LAKE = box(0, 0, 1000, 1000).difference(box(400, 0, 600, 800))
FENCE = LAKE.buffer(60)  # the plane may fly 60 m past the shore, not over the middle of the land
ARGS = {"swath_width": 50, "turn_radius": 15, "angle_deg": 90, "vehicle": "plane"}


def _outside(result, fence) -> int:
    pts = np.concatenate([line[:, :2] for p in result.paths for line in p.sample(1.0)])
    return int((~shapely.contains_xy(fence.buffer(1e-6), pts[:, 0], pts[:, 1])).sum())


def test_transits_stay_inside_the_fence():
    area = area_from_metres(LAKE)
    fence = load_fence(geojson_from_metres(FENCE), area)
    free = plan(area, iterations=300, **ARGS)
    assert _outside(free, fence) > 0  # without the fence the tour hops across the land
    fenced = plan(area, iterations=300, fence=geojson_from_metres(FENCE), **ARGS)
    assert _outside(fenced, fence) == 0
    assert fenced.summary.fence.inside_fence_fraction == 1.0
    assert fenced.summary.coverage_fraction >= 0.9999
    assert fenced.summary.total_length_m >= free.summary.total_length_m


def test_a_fence_that_cuts_the_lake_is_refused():
    area = area_from_metres(LAKE)
    with pytest.raises(InfeasiblePlan, match="cuts the lake"):
        plan(area, iterations=300, fence=geojson_from_metres(box(-50, -50, 500, 1050)), **ARGS)


def test_a_boat_needs_no_fence():
    area = area_from_metres(LAKE)
    with pytest.raises(InvalidOption, match="fence is for planes"):
        plan(area, swath_width=50, turn_radius=15, vehicle="boat", fence=geojson_from_metres(FENCE))


def test_cli_fence_is_printed_and_a_bad_file_exits_2(tmp_path, capsys):
    lake = tmp_path / "lake.geojson"
    lake.write_text(json.dumps(geojson_from_metres(LAKE)))
    fence = tmp_path / "fence.geojson"
    fence.write_text(json.dumps(geojson_from_metres(FENCE)))
    args = ["plan", str(lake), "--vehicle", "plane", "--swath-width", "50", "--turn-radius", "15"]
    args += ["--angle", "0", "--iterations", "300", "--quiet"]  # compass: passes north-south
    assert main([*args, "--fence", str(fence), "--out", str(tmp_path / "o")]) == 0
    assert "inside fence         100.000 % of the path" in capsys.readouterr().out
    assert (
        main([*args, "--fence", str(tmp_path / "none.geojson"), "--out", str(tmp_path / "p")]) == 2
    )
    assert "none.geojson" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()
