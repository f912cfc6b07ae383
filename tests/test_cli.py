"""The `mission-planner plan` command: outputs, summary, and refusals with exit code 2."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest

from mission_planner.cli import main
from mission_planner.mission import MISSION_SUFFIXES
from tests.conftest import GEODATA

SAMPLE = str(GEODATA / "sample_lake.geojson")
# The thesis model (a plane): boat plans have their own tests in tests/boat.
FAST = [
    "--vehicle",
    "plane",
    "--swath-width",
    "60",
    "--turn-radius",
    "25",
    "--iterations",
    "300",
    "--quiet",
]


def test_plan_writes_every_output(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", SAMPLE, *FAST, "--out", str(out)]) == 0
    table = capsys.readouterr().out
    for label in (
        "area",
        "cells",
        "passes",
        "coverage length",
        "transit length",
        "total length",
        "estimated time",
        "verified coverage",
        "mission coverage",
    ):
        assert label in table
    doc = json.loads((out / "plan.json").read_text())
    # Over the plane's 655 items and 1 h battery: sorties, said in one line, every file there.
    campaign = doc["summary"]["campaign"]
    assert "sorties" in table and campaign["reason"] in table
    n = len(campaign["sorties"])
    missions = [f"mission_{k}{suffix}" for k in range(1, n + 1) for suffix in MISSION_SUFFIXES]
    geofence = doc["summary"]["geofence"]
    nets = (
        [
            f"{f['missions'][0]}.{kind}.waypoints"
            for f in geofence["fences"]
            for kind in ("fence", "rally")
        ]
        if geofence["per_mission"]
        else ["fence.waypoints", "rally.waypoints"]
    )
    assert n >= 2 and sorted(p.name for p in out.iterdir()) == sorted(
        ["path.geojson", "plan.json", "plan.png", "plan.html", "fence.param", *nets, *missions]
    )
    assert "geofence" in table and "rally points" in table
    assert [f for s in campaign["sorties"] for f in s["files"]] == missions
    for key in (
        "total_length_m",
        "coverage_length_m",
        "transit_length_m",
        "coverage_fraction",
        "cells",
        "passes",
        "solve_time_s",
    ):
        assert key in doc["summary"]
    assert doc["summary"]["mission_share_coverage"] >= 0.999
    assert doc["summary"]["coverage_target"] == 1.0
    assert doc["crs"] == "EPSG:32617"
    fc = json.loads((out / "path.geojson").read_text())
    kinds = {f["properties"]["kind"] for f in fc["features"]}
    assert kinds == {"coverage", "transit"}
    for f in fc["features"]:
        assert f["geometry"]["type"] == "LineString"
        lon, lat = f["geometry"]["coordinates"][0]
        assert -82 < lon < -81 and 34 < lat < 35
    cover = sum(
        f["properties"]["length_m"] for f in fc["features"] if f["properties"]["kind"] == "coverage"
    )
    assert cover == pytest.approx(doc["summary"]["coverage_length_m"], rel=1e-6)
    assert (out / "plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_json_rebuilds_the_path(tmp_path):
    from mission_planner.output import read_plan_json
    from mission_planner.testing.checks import check_path

    out = tmp_path / "o"
    assert main(["plan", SAMPLE, *FAST, "--out", str(out)]) == 0
    paths, epsg, doc = read_plan_json(out / "plan.json")
    assert epsg == 32617 and len(paths) == 1
    path = paths[0]
    assert path.length_m == pytest.approx(doc["summary"]["total_length_m"], rel=1e-9)
    check_path(path, 25.0)


def test_existing_outputs_are_not_overwritten(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "plan.json").write_text("mine")
    assert main(["plan", SAMPLE, *FAST, "--out", str(out)]) == 2
    assert "would overwrite plan.json" in capsys.readouterr().err
    assert (out / "plan.json").read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]
    assert main(["plan", SAMPLE, *FAST, "--out", str(out), "--overwrite"]) == 0


def test_an_out_that_cannot_be_created_is_refused_before_planning(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("mine")
    assert main(["plan", SAMPLE, *FAST, "--out", str(blocker / "sub"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{blocker} is not a directory" in err and "Traceback" not in err
    assert main(["--version"]) == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--swath-width", "0", "--turn-radius", "10"], "swath-width must be > 0"),
        (["--swath-width", "60", "--turn-radius", "-3"], "turn-radius must be >= 0"),
        (["--swath-width", "90000", "--turn-radius", "10"], "wider than the lake"),
        (
            ["--swath-width", "60", "--turn-radius", "10", "--time-limit", "0"],
            "time-limit must be > 0",
        ),
    ],
)
def test_bad_parameters_exit_2_with_one_line(tmp_path, capsys, args, message):
    out = tmp_path / "o"
    assert main(["plan", SAMPLE, *args, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_bad_geometry_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.geojson"
    bad.write_text(
        json.dumps(
            {
                "type": "Polygon",
                "coordinates": [
                    [[-81.4, 34.1], [-81.39, 34.11], [-81.39, 34.1], [-81.4, 34.11], [-81.4, 34.1]]
                ],
            }
        )
    )
    out = tmp_path / "o"
    assert main(["plan", str(bad), *FAST, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "self-intersection at lon/lat" in err
    assert not out.exists()


def test_unparseable_json_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json")
    assert main(["plan", str(bad), *FAST, "--out", str(tmp_path / "o")]) == 2
    assert "not valid JSON (line 1" in capsys.readouterr().err


def test_argparse_errors_exit_2(capsys):
    assert main(["plan", SAMPLE, "--swath-width", "abc", "--turn-radius", "1"]) == 2
    assert main(["plan", SAMPLE, "--swath-width", "60", "--turn-radius", "5", "--start", "x"]) == 2


def test_console_script_runs(tmp_path):
    """The installed entry point, as a user runs it."""
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mission_planner.cli",
            "plan",
            str(GEODATA / "thesis_wrap.geojson"),
            "--vehicle",
            "plane",
            "--swath-width",
            "10",
            "--turn-radius",
            "15",
            "--time-limit",
            "1",
            "--quiet",
            "--json",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["coverage_fraction"] >= 0.995


def test_several_vehicles(tmp_path, capsys):
    out = tmp_path / "fleet"
    args = ["plan", SAMPLE, *FAST, "--out", str(out), "--vehicles", "3", "--clustering", "area"]
    assert main(args) == 0
    table = capsys.readouterr().out
    assert "vehicle 3" in table and "makespan" in table and "min separation" in table
    doc = json.loads((out / "plan.json").read_text())
    s = doc["summary"]
    assert s["vehicles"] == 3 and len(doc["vehicles"]) == 3 and s["clustering"] == "area"
    assert s["makespan_m"] == pytest.approx(max(v["total_length_m"] for v in s["per_vehicle"]))
    assert s["coverage_fraction"] >= 0.995
    passes = sorted(step["pass"] for v in doc["vehicles"] for step in v["tour"])
    assert passes == list(range(s["passes"]))
    fc = json.loads((out / "path.geojson").read_text())
    assert {f["properties"]["vehicle"] for f in fc["features"]} == {1, 2, 3}
    # every vehicle's mission file set, each checked against its own share
    for v in (1, 2, 3):
        assert all((out / f"vehicle-{v}{suffix}").is_file() for suffix in MISSION_SUFFIXES)
    assert all(v["mission_share_coverage"] >= 0.999 for v in s["per_vehicle"])
    assert table.count("mission covers") == 3
    assert s["stagger_s"] == 0.0 and "all leaving together" in table


def test_staggered_start_is_reported(tmp_path, capsys):
    out = tmp_path / "fleet"
    args = ["plan", SAMPLE, *FAST, "--out", str(out), "--vehicles", "2", "--stagger-s", "600"]
    args += ["--vehicle", "plane"]
    assert main([*args, "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["stagger_s"] == 600.0
    longest_late = max(v["estimated_time_s"] + 600.0 * i for i, v in enumerate(s["per_vehicle"]))
    assert s["fleet_finish_s"] == pytest.approx(longest_late)
    assert main([*args, "--overwrite"]) == 0
    table = capsys.readouterr().out
    assert "vehicle k leaving (k - 1) x 600 s after vehicle 1" in table
    assert "fleet finish" in table
    assert main([*args, "--overwrite", "--stagger-s", "-5"]) == 2
    assert "--stagger-s" in capsys.readouterr().err


def test_a_vehicle_mission_missing_its_share_writes_nothing(tmp_path, capsys, monkeypatch):
    import mission_planner.missions as stage

    real = stage.whole_mission
    calls = []

    def lose_the_middle(path, *args, **kwargs):
        m = real(path, *args, **kwargs)
        calls.append(1)
        if len(calls) < 2:
            return m
        n = len(m.items)  # vehicle 2: half its waypoints gone, as a builder bug would do
        kept = [it for i, it in enumerate(m.items) if not (n // 4 <= i < 3 * n // 4)]
        items = tuple(it.with_seq(k) for k, it in enumerate(kept))
        return dataclasses.replace(m, items=items)

    monkeypatch.setattr(stage, "whole_mission", lose_the_middle)
    out = tmp_path / "fleet"
    args = ["plan", SAMPLE, *FAST, "--out", str(out), "--vehicles", "2", "--vehicle", "plane"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "vehicle 2" in err and "mission items cover only" in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def _without_timings(value):
    if isinstance(value, dict):
        return {
            k: _without_timings(v)
            for k, v in value.items()
            if "time_s" not in k and k not in ("timings_s", "solve_time_s")
        }
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


@pytest.mark.parametrize("vehicle", ["plane", "boat"])
def test_a_seed_and_iterations_give_the_same_plan_twice(tmp_path, vehicle):
    """Bounded by work, not time: the same plan.json (timings apart) and mission files."""
    args = ["plan", SAMPLE, "--swath-width", "60", "--turn-radius", "25", "--quiet"]
    args += ["--vehicle", vehicle, "--iterations", "200", "--time-limit", "60"]
    docs, missions = [], []
    for run in ("a", "b"):
        out = tmp_path / run
        assert main([*args, "--out", str(out)]) == 0
        docs.append(_without_timings(json.loads((out / "plan.json").read_text())))
        missions.append([p.read_bytes() for p in sorted(out.glob("mission*.plan"))])
    assert docs[0] == docs[1] and docs[0]["summary"]["iterations"] == 200
    assert missions[0] == missions[1] and len(missions[0]) >= 1


def test_turn_headroom_plans_turns_above_the_vehicle_s_radius_and_says_so(tmp_path, capsys):
    out = tmp_path / "o"
    loud = [a for a in FAST if a != "--quiet"]
    argv = ["plan", SAMPLE, *loud, "--turn-headroom", "0.2"]
    assert main([*argv, "--out", str(out)]) == 0
    parameters = json.loads((out / "plan.json").read_text())["parameters"]
    vehicle = parameters["vehicle_turn_radius_m"]
    assert parameters["turn_headroom"] == 0.2
    assert parameters["turn_radius_m"] == pytest.approx(1.2 * vehicle)
    assert f"turns planned at  {1.2 * vehicle:g} m: the vehicle's {vehicle:g} m" in (
        capsys.readouterr().out
    )
    bad = tmp_path / "bad"
    assert main([*argv[:-1], "-0.1", "--out", str(bad)]) == 2
    assert "--turn-headroom must be a share from 0 to 2" in capsys.readouterr().err
    assert not bad.exists()


@pytest.mark.parametrize(
    "argv",
    [["plan", "lake.geojson", "--turn-radius", "25"], ["blind", "lake.geojson", "--out", "o"]],
)
def test_quiet_has_the_short_form_upload_has(argv):
    """``upload -q`` works; ``plan -q`` and ``blind -q`` did not ("unrecognized arguments")."""
    from mission_planner.cli import build_parser

    assert build_parser().parse_args([*argv, "-q"]).quiet is True
