"""Bad fence options are refused before any planning, and nothing is written."""

from __future__ import annotations

import pytest

from mission_planner.cli import main
from tests.conftest import GEODATA

PLAN = ["plan", str(GEODATA / "sample_lake.geojson"), "--swath-width", "60", "--turn-radius", "25"]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--vehicle", "boat", "--fence-margin", "6"], "--fence-margin must be from 0 up to"),
        (["--vehicle", "boat", "--fence-margin", "5"], "the 5 m shore margin"),
        (["--vehicle", "boat", "--fence-points", "2"], "--fence-points must be at least 3"),
        (["--vehicle", "boat", "--rally-points", "-1"], "--rally-points must be >= 0"),
        (["--vehicle", "boat", "--fence-sd-kb", "0"], "--fence-sd-kb must be 1..64"),
        (["--vehicle", "boat", "--fence-sd-kb", "1", "--fence-points", "99"], "not both"),
        (["--vehicle", "plane", "--fence-margin", "1"], "--fence-margin is a boat's"),
    ],
)
def test_bad_fence_options_exit_2_before_any_work(tmp_path, capsys, options, message):
    out = tmp_path / "out"
    assert main([*PLAN, *options, "--out", str(out), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())


def test_a_microsd_fence_is_planned_for_and_its_parameter_written(tmp_path, capsys):
    out = tmp_path / "out"
    args = ["--vehicle", "boat", "--iterations", "300", "--fence-sd-kb", "1", "--out", str(out)]
    assert main([*PLAN, *args]) == 0
    table = capsys.readouterr().out
    assert "of 128 points" in table and "BRD_SD_FENCE 1" in table
    assert "BRD_SD_FENCE,1" in (out / "fence.param").read_text().splitlines()
