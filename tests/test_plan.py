"""The library's front door, plan(), end to end on the sample lakes and a real one."""

from __future__ import annotations

import json
import math

import pytest

from mission_planner import InvalidGeometry, InvalidOption
from mission_planner.coverage.verify import coverage_fraction
from mission_planner.geo import load_area
from mission_planner.planner import angle_cost_estimate, choose_sweep_angle, plan
from mission_planner.testing.checks import (
    check_path,
    check_path_drives_passes,
    check_tour_visits_every_pass,
)
from tests.conftest import GEODATA, shared_lake


def _check_plan(result, swath, radius):
    check_tour_visits_every_pass(result.tour, result.passes)
    check_path(result.path, radius)
    check_path_drives_passes(result.path, result.tour, result.passes)
    s = result.summary
    assert s.coverage_fraction >= 0.995
    assert s.total_length_m == pytest.approx(s.coverage_length_m + s.transit_length_m)
    assert s.passes == len(result.passes) and s.cells == len(result.cells)
    # the figure printed is the independent check, recomputed here from scratch
    again, _ = coverage_fraction(result.area.polygon, result.path, swath)
    assert again == pytest.approx(s.coverage_fraction)


@pytest.mark.parametrize("name", ["sample_lake", "thesis_wrap", "thesis_two_holes"])
def test_sample_lakes_plan_and_verify(name):
    swath, radius = (60.0, 25.0) if name == "sample_lake" else (10.0, 15.0)
    result = plan(
        GEODATA / f"{name}.geojson",
        swath_width=swath,
        turn_radius=radius,
        iterations=300,
        vehicle="plane",
    )
    _check_plan(result, swath, radius)


def test_fixed_angle_gives_passes_in_that_direction():
    result = plan(
        GEODATA / "sample_lake.geojson",
        swath_width=60,
        turn_radius=25,
        angle_deg=30.0,
        iterations=300,
        vehicle="plane",
    )
    for p in result.passes[:5]:
        h = math.degrees(p.heading_up_rad) % 180.0
        assert h == pytest.approx(30.0, abs=1e-6)


def test_auto_angle_minimises_the_estimate_over_a_scan():
    area = load_area(GEODATA / "sample_lake.geojson")
    chosen = math.degrees(choose_sweep_angle(area, 60.0, 25.0))
    coarse = area.simplified(30.0)
    best = angle_cost_estimate(coarse, 60.0, 25.0, chosen)
    assert all(best <= angle_cost_estimate(coarse, 60.0, 25.0, a) + 1e-6 for a in range(0, 180, 10))


def test_start_point_is_used():
    result = plan(
        GEODATA / "sample_lake.geojson",
        swath_width=60,
        turn_radius=25,
        start_lonlat=(-81.40, 34.245),
        iterations=300,
        vehicle="plane",
    )
    lon, lat = result.area.to_lonlat([result.path.start.x_m], [result.path.start.y_m])
    assert (lon[0], lat[0]) == pytest.approx((-81.40, 34.245), abs=1e-9)


def test_plan_accepts_geojson_dict():
    data = json.loads((GEODATA / "thesis_wrap.geojson").read_text())
    result = plan(data, swath_width=10, turn_radius=15, iterations=300, vehicle="plane")
    assert result.summary.passes > 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"swath_width": 0, "turn_radius": 10}, "swath-width must be > 0"),
        ({"swath_width": -5, "turn_radius": 10}, "swath-width must be > 0"),
        ({"swath_width": 60, "turn_radius": -1}, "turn-radius must be >= 0"),
        ({"swath_width": 60, "turn_radius": 1e7}, "absurd"),
        ({"swath_width": 50_000, "turn_radius": 10}, "wider than the lake"),
        ({"swath_width": 60, "turn_radius": 10, "speed_m_s": 0}, "speed must be > 0"),
        ({"swath_width": 60, "turn_radius": 10, "solver": "magic"}, "unknown solver 'magic'"),
    ],
)
def test_bad_parameters(kwargs, message):
    with pytest.raises(InvalidOption, match=message):
        plan(GEODATA / "sample_lake.geojson", vehicle="plane", **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"vehicle": "boat", "fence": {"type": "Polygon"}}, "--fence is for planes"),
        ({"vehicle": "boat", "turn_radius": 0.0}, "must be > 0 m for a boat"),
        ({"graph": "specified", "vehicles": 2}, "apply to one vehicle"),
        ({"vehicle": "submarine"}, "'plane' or 'boat'"),
        ({"vehicle": None}, "there is no default"),
    ],
)
def test_option_combinations_are_refused_before_the_lake_is_even_read(kwargs, message):
    """The lake file does not exist: the refusal comes first, before any work."""
    options = {"swath_width": 60.0, "turn_radius": 10.0, "vehicle": "plane"} | kwargs
    with pytest.raises(InvalidOption, match=message):
        plan(GEODATA / "nope.geojson", **options)


def test_speed_defaults_to_the_vehicle_profile_as_on_the_command_line():
    from mission_planner.mission import get_profile
    from mission_planner.request import PlanRequest

    for vehicle in ("plane", "boat"):
        request = PlanRequest(swath_width=60, turn_radius=25, vehicle=vehicle)
        assert request.speed_m_s == get_profile(vehicle).speed_m_s
    assert (
        PlanRequest(swath_width=60, turn_radius=25, vehicle="boat", speed_m_s=1.5).speed_m_s == 1.5
    )


def test_missing_file():
    with pytest.raises(InvalidGeometry, match="no such file"):
        plan(GEODATA / "nope.geojson", swath_width=60, turn_radius=10, vehicle="plane")


def test_real_lake_murray_at_thesis_swath():
    """Lake Murray, full 13,500-vertex outline, at the thesis's 285 m swath."""
    result = plan(
        shared_lake("lake_murray_sc"),
        swath_width=285,
        turn_radius=30,
        iterations=300,
        vehicle="plane",
    )
    _check_plan(result, 285.0, 30.0)


def test_the_typed_summary_is_plan_json_flat_with_only_the_groups_it_has():
    """plan.json's summary keeps its flat keys; a plane at target 1 has no boat, fence or
    trim keys, and every value is plain JSON."""
    result = plan(
        GEODATA / "sample_lake.geojson",
        swath_width=60,
        turn_radius=25,
        iterations=100,
        vehicle="plane",
    )
    flat = result.summary.to_dict()
    assert json.loads(json.dumps(flat)) == flat
    assert flat["total_length_m"] == result.summary.total_length_m
    assert flat["solver_status"] == result.summary.solve.solver_status
    for absent in ("inside_safe_water_fraction", "inside_fence_fraction", "trim_status"):
        assert absent not in flat
    assert "per_vehicle" not in flat and "mission_share_coverage" not in flat
