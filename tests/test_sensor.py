"""The swath from the sensor: QGroundControl's camera figures on its own worked example, the
multibeam fan, and the CLI that derives the swath (and the camera trigger) from them."""

from __future__ import annotations

import json
import math

import pytest

from mission_planner.cli import main
from mission_planner.errors import InvalidOption
from mission_planner.sensor import CAMERAS, camera_figures, multibeam_swath_m, parse_camera
from tests.conftest import GEODATA

SAMPLE = str(GEODATA / "sample_lake.geojson")


def test_qgc_s_worked_example_gives_its_figures():
    # QGC's plan-file documentation (CameraCalc): Sony ILCE-QX1 at 940.69 m, 25 cm/px, 70 % and
    # 70 % overlap: AdjustedFootprintSide 409.2 m, AdjustedFootprintFrontal 272.4 m
    figures = camera_figures(CAMERAS["sony-ilce-qx1"], 940.6896551724138, 0.70, 0.70)
    assert figures.gsd_cm_px == pytest.approx(25.0, rel=1e-12)
    assert figures.swath_m == pytest.approx(409.2, rel=1e-12)
    assert figures.trigger_m == pytest.approx(272.4, rel=1e-12)
    assert figures.footprint_side_m == pytest.approx(1364.0, rel=1e-12)


def test_portrait_swaps_the_footprint_and_a_spec_parses_as_the_named_camera():
    spec = parse_camera("23.2,16,5456,3632")
    land = camera_figures(spec, 100.0, 0.6, 0.8)
    portrait = camera_figures(
        type(spec)(spec.name, 23.2, 16.0, 5456, 3632, landscape=False), 100.0, 0.6, 0.8
    )
    assert land.swath_m == pytest.approx(
        camera_figures(CAMERAS["sony-ilce-qx1"], 100.0, 0.6, 0.8).swath_m
    )
    assert portrait.footprint_side_m == pytest.approx(land.footprint_frontal_m)
    assert parse_camera("23.2,16,5456").image_height_px is None
    assert camera_figures(parse_camera("23.2,16,5456"), 100.0).trigger_m is None


def test_multibeam_swath_is_twice_depth_times_half_angle_tangent():
    assert multibeam_swath_m(120.0, 10.0) == pytest.approx(20.0 * math.sqrt(3.0))
    assert multibeam_swath_m(90.0, 7.5) == pytest.approx(15.0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: parse_camera("sony"), "expected SENSOR_W_MM"),
        (lambda: parse_camera("23.2,16,5456.5"), "whole pixels"),
        (lambda: parse_camera("0,16,5456"), "> 0"),
        (lambda: camera_figures(CAMERAS["canon-s100"], 100.0, 0.9), "0-85 %"),
        (lambda: camera_figures(CAMERAS["canon-s100"], -5.0), "altitude"),
        (lambda: multibeam_swath_m(180.0, 10.0), "between 0 and 180"),
        (lambda: multibeam_swath_m(120.0, 0.0), "--depth"),
    ],
)
def test_bad_sensor_figures_are_refused(call, match):
    with pytest.raises(InvalidOption, match=match):
        call()


def test_the_cli_derives_swath_and_trigger_from_a_camera(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["plan", SAMPLE, "--vehicle", "plane", "--camera", "sony-ilce-qx1", "--altitude", "120"]
    assert main([*args, "--turn-radius", "40", "--iterations", "200", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    expected = camera_figures(CAMERAS["sony-ilce-qx1"], 120.0)
    assert f"swath {expected.swath_m:.1f} m" in text and "a photo every 34.7 m" in text
    plan = json.loads((out / "plan.json").read_text())
    assert plan["parameters"]["swath_width_m"] == pytest.approx(expected.swath_m)
    source = plan["parameters"]["swath_from"]  # what the swath was derived from, kept
    assert source["sensor"] == "camera" and source["name"] == CAMERAS["sony-ilce-qx1"].name
    assert source["altitude_m"] == 120 and source["sidelap"] == pytest.approx(0.7)
    assert source["swath_m"] == pytest.approx(expected.swath_m)
    assert source["camera_trigger_m"] == pytest.approx(expected.trigger_m)
    rows = [line.split("\t") for line in (out / "mission_1.waypoints").read_text().splitlines()[1:]]
    triggers = {float(r[4]) for r in rows if r[3] == "206"}
    assert sorted(triggers) == pytest.approx([0.0, expected.trigger_m], abs=1e-6)  # on, off


@pytest.mark.parametrize(
    "extra",
    [
        ["--swath-width", "60", "--camera", "canon-s100"],
        [],
        ["--camera", "canon-s100", "--vehicle", "boat"],
        ["--swath-angle", "120"],
        ["--swath-width", "60", "--depth", "10"],
    ],
)
def test_swath_options_that_do_not_add_up_exit_2_before_any_work(tmp_path, capsys, extra):
    out = tmp_path / "o"
    assert main(["plan", SAMPLE, "--turn-radius", "30", *extra, "--out", str(out)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_boat_s_swath_from_its_multibeam_fan_is_printed_and_kept(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["plan", SAMPLE, "--vehicle", "boat", "--swath-angle", "120", "--depth", "20"]
    assert main([*args, "--turn-radius", "8", "--iterations", "200", "--out", str(out)]) == 0
    width = multibeam_swath_m(120.0, 20.0)
    assert f"120 deg fan at 20 m depth: {width:.1f} m" in capsys.readouterr().out
    parameters = json.loads((out / "plan.json").read_text())["parameters"]
    assert parameters["swath_width_m"] == pytest.approx(width)
    assert parameters["swath_from"] == {
        "sensor": "multibeam", "fan_deg": 120.0, "depth_m": 20.0, "swath_m": width
    }  # fmt: skip
