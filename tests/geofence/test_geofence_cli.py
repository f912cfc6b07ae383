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
        (["--vehicle", "plane", "--fence-margin", "1"], "--fence-margin is a boat's"),
    ],
)
def test_bad_fence_options_exit_2_before_any_work(tmp_path, capsys, options, message):
    out = tmp_path / "out"
    assert main([*PLAN, *options, "--out", str(out), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())
