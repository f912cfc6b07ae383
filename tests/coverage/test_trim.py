"""Coverage target: trimmed passes are shorter, verified coverage never below the target."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString

import mission_planner.coverage.trim as trim
from mission_planner.cli import main
from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.trim import passes_coverage, trim_passes
from mission_planner.coverage.verify import coverage_fraction
from mission_planner.errors import InvalidOption
from mission_planner.geo import load_area
from mission_planner.planner import plan
from mission_planner.testing.checks import check_path_drives_passes
from tests.conftest import GEODATA, shared_lake

SWATH, RADIUS = 60.0, 25.0


@pytest.fixture(scope="module")
def sample():
    area = load_area(GEODATA / "sample_lake.geojson")
    sweep = 0.3
    passes = make_passes(decompose(area.simplified(SWATH / 10), sweep), SWATH)
    return area, passes


def _length(passes) -> float:
    return sum(p.length_m for p in passes)


@pytest.mark.parametrize("target", [0.999, 0.995, 0.98])
def test_trimmed_passes_are_shorter_and_verified(sample, target):
    area, passes = sample
    out = trim_passes(passes, area.polygon, SWATH, RADIUS, target)
    assert passes_coverage(out, area.polygon, SWATH) >= target
    assert _length(out) < _length(passes)
    assert [p.index for p in out] == list(range(len(out)))
    # every trimmed pass lies on an original one, inside it, in the same direction
    lines = [LineString([p.a, p.b]) for p in passes]
    for p in out:
        seg = LineString([p.a, p.b])
        host = min(lines, key=lambda line: line.distance(seg))
        assert host.buffer(1e-6).contains(seg)
        assert p.length_m >= min(trim.MIN_LENGTH_M, host.length) - 1e-9


def test_a_lower_target_saves_more(sample):
    area, passes = sample
    lengths = [_length(trim_passes(passes, area.polygon, SWATH, RADIUS, t)) for t in (0.999, 0.99)]
    assert lengths[1] < lengths[0]


def test_target_one_leaves_the_passes_unchanged(sample):
    area, passes = sample
    assert trim_passes(passes, area.polygon, SWATH, RADIUS, 1.0) == passes
    exact = plan(area, swath_width=SWATH, turn_radius=RADIUS, iterations=300, vehicle="plane")
    same = plan(
        area,
        swath_width=SWATH,
        turn_radius=RADIUS,
        iterations=300,
        coverage_target=1,
        vehicle="plane",
    )
    assert same.passes == exact.passes
    assert same.summary.trim is None and same.summary.coverage_target == 1.0


@pytest.mark.parametrize("bad", [0.0, -0.5, 1.0001, 2.0, math.nan, math.inf])
def test_invalid_targets_are_refused(sample, bad):
    area, passes = sample
    with pytest.raises(InvalidOption, match="--coverage-target"):
        trim_passes(passes, area.polygon, SWATH, RADIUS, bad)
    with pytest.raises(InvalidOption, match="--coverage-target"):
        plan(area, swath_width=SWATH, turn_radius=RADIUS, coverage_target=bad, vehicle="plane")


def test_cli_refuses_a_bad_target_in_one_line(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["plan", str(GEODATA / "sample_lake.geojson"), "--swath-width", "60"]
    assert main([*args, "--turn-radius", "25", "--coverage-target", "nan", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "--coverage-target" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_an_overspent_budget_is_backed_off_until_verified(sample, monkeypatch):
    area, passes = sample
    monkeypatch.setattr(trim, "BUDGET_MARGIN", 4.0)  # the model's first answer misses
    out = trim_passes(passes, area.polygon, SWATH, RADIUS, 0.995)
    assert passes_coverage(out, area.polygon, SWATH) >= 0.995
    assert _length(out) < _length(passes)


def test_no_spare_area_means_no_trim(sample):
    area, passes = sample
    bigger = area.polygon.buffer(3 * SWATH)  # the passes leave most of this uncovered
    assert passes_coverage(passes, bigger, SWATH) < 0.9
    assert trim_passes(passes, bigger, SWATH, RADIUS, 0.95) == list(passes)


def test_planned_with_a_target_the_path_is_shorter_and_verified(sample):
    area, _ = sample
    kw = {
        "swath_width": SWATH,
        "turn_radius": RADIUS,
        "vehicle": "plane",
        "iterations": 300,
        "seed": 3,
    }
    exact = plan(area, **kw)
    cut = plan(area, coverage_target=0.995, **kw)
    s = cut.summary
    assert s.coverage_fraction >= 0.995 and s.coverage_target == 0.995
    again, _ = coverage_fraction(area.polygon, cut.path, SWATH)
    assert again == pytest.approx(s.coverage_fraction)
    check_path_drives_passes(cut.path, cut.tour, cut.passes)
    assert s.coverage_length_m < exact.summary.coverage_length_m
    assert s.total_length_m < exact.summary.total_length_m
    assert s.trim.passes_untrimmed == exact.summary.passes >= s.passes


def test_several_vehicles_get_the_trimmed_passes(sample):
    area, _ = sample
    result = plan(
        area,
        swath_width=SWATH,
        turn_radius=RADIUS,
        iterations=300,
        vehicles=2,
        coverage_target=0.99,
        vehicle="plane",
    )
    assert result.summary.coverage_fraction >= 0.99
    visited = sorted(s.pass_index for t in result.tours for s in t.steps)
    assert visited == list(range(len(result.passes)))
    assert result.summary.trim.passes_untrimmed >= len(result.passes)


def test_a_real_lake_at_a_coarse_swath():
    lake = shared_lake("lake_monticello_sc")
    kw = {"swath_width": 200.0, "turn_radius": 60.0, "vehicle": "plane", "iterations": 300}
    exact = plan(lake, **kw)
    cut = plan(lake, coverage_target=0.995, **kw)
    assert cut.summary.coverage_fraction >= 0.995
    assert cut.summary.total_length_m < exact.summary.total_length_m
    saved = exact.summary.coverage_length_m - cut.summary.coverage_length_m
    assert saved > 0.01 * exact.summary.coverage_length_m
    assert np.isfinite(cut.summary.total_length_m)


def test_passes_coverage_is_what_the_plan_verifies(sample):
    area, _ = sample
    result = plan(area, swath_width=SWATH, turn_radius=RADIUS, iterations=300, vehicle="plane")
    assert passes_coverage(result.passes, area.polygon, SWATH) == pytest.approx(
        result.summary.coverage_fraction, abs=1e-9
    )
