"""The ``blind`` subcommand end to end (small settings): outputs, refusals, lon/lat input."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import shape

from mission_planner.blind.cli import add_blind_command
from mission_planner.errors import InvalidGeometry, InvalidOption

from .test_files import _lonlat, _write

BRICK = Path(__file__).resolve().parents[2] / "geodata" / "blind" / "brick.geojson"


def _parse(argv):
    ap = argparse.ArgumentParser(prog="mission-planner")
    add_blind_command(ap.add_subparsers(dest="command", required=True))
    return ap.parse_args(argv)


def _run(argv):
    args = _parse(argv)
    return args.func(args)


def test_writes_every_output_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "out"
    argv = [
        "blind",
        str(BRICK),
        "--theta-max",
        "2,3",
        "--start",
        "4,0.3",
        "--out",
        str(out),
        "--mc-runs",
        "40",
        "--quiet",
    ]
    assert _run(argv) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(
        ["coverage.csv", "coverage.png"]
        + [
            f"{k}-{t}.{x}"
            for t in ("2", "3")
            for k, x in (("plan", "json"), ("ccr", "geojson"), ("heatmap", "png"))
        ]
    )
    plan = json.loads((out / "plan-2.json").read_text())
    for key in (
        "theta_max_deg",
        "radius",
        "start",
        "actions_deg",
        "ccr_fraction",
        "bound_fraction",
    ):
        assert key in plan
    assert plan["theta_max_deg"] == 2 and plan["radius"] == 0.3 and plan["start"] == [4, 0.3]
    assert len(plan["actions_deg"]) == plan["n_actions"] > 0
    assert all(0 <= a < 360 for a in plan["actions_deg"])
    assert 0 < plan["ccr_fraction"] <= plan["bound_fraction"] <= 1
    assert plan["monte_carlo"]["violations"] == 0 and plan["monte_carlo"]["runs"] == 40
    assert set(plan["planners"]) == {"greedy", "thesis"}
    ccr = shape(json.loads((out / "ccr-2.geojson").read_text())["features"][0]["geometry"])
    env = shape(json.loads(BRICK.read_text())["features"][0]["geometry"])
    assert ccr.area / env.area == pytest.approx(plan["ccr_fraction"], rel=1e-9)
    assert (out / "heatmap-2.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = (out / "coverage.csv").read_text().splitlines()
    assert rows[0].startswith("theta_max_deg,") and len(rows) == 3
    assert "theta 2: CCR" in capsys.readouterr().out
    before = (out / "plan-2.json").read_bytes()
    with pytest.raises(InvalidOption, match="--overwrite"):
        _run(argv)
    assert (out / "plan-2.json").read_bytes() == before
    rerun = [*argv[:3], "3", *argv[4:-1], "--overwrite", "--mc-runs", "0", "--quiet"]
    assert _run(rerun) == 0
    assert (out / "plan-2.json").read_bytes() == before  # only the θ = 3 files were replaced


def test_lonlat_environment_round_trips(tmp_path, brick):
    ll = _lonlat(brick.polygon)
    path = _write(tmp_path, "brick_ll.geojson", ll)
    start = _lonlat(shapely.Point(brick.start_xy_m))
    out = tmp_path / "ll"
    assert (
        _run(
            [
                "blind",
                str(path),
                "--theta-max",
                "3",
                "--start",
                f"{start.x},{start.y}",
                "--out",
                str(out),
                "--mc-runs",
                "20",
                "--quiet",
            ]
        )
        == 0
    )
    plan = json.loads((out / "plan-3.json").read_text())
    assert plan["frame"] == "lonlat"
    ccr = shape(json.loads((out / "ccr-3.geojson").read_text())["features"][0]["geometry"])
    assert ll.buffer(1e-7).contains(ccr)  # degrees, inside the lake-sized brick
    assert np.allclose(plan["start_on_boundary"], [start.x, start.y], atol=1e-8)


@pytest.mark.parametrize(
    ("extra", "error", "match"),
    [
        (["--theta-max", "0"], InvalidOption, "theta"),
        (["--theta-max", "1,x"], InvalidOption, "numbers"),
        (["--start", "7,3.5"], InvalidOption, "within r"),
        (["--start", "1"], InvalidOption, "X,Y"),
        (["--radius", "-1"], InvalidOption, "radius"),
        (["--radius", "5"], InvalidGeometry, "smaller --radius"),
        (["--layers", "1:0.5,2"], InvalidOption, "LENGTH:MAX_OFFSET"),
        (["--layers", "1:0"], InvalidOption, "max_offset"),
    ],
)
def test_bad_arguments_raise_the_error_family(tmp_path, extra, error, match):
    argv = [
        "blind",
        str(BRICK),
        "--out",
        str(tmp_path / "o"),
        "--quiet",
        "--mc-runs",
        "0",
        "--theta-max",
        "3",
        *extra,
    ]
    with pytest.raises(error, match=match):
        _run(argv)
    assert not (tmp_path / "o").exists()


def test_layers_option_parses_into_layers():
    from mission_planner.blind.cli import _layers
    from mission_planner.blind.graph import Layer

    assert _layers(None) is None
    assert _layers("3:2,0.25:0.1:0.3") == (Layer(3.0, 2.0), Layer(0.25, 0.1, 0.3))
