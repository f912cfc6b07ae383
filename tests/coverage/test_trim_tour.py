"""Tour-aware trimming: once the tour says which pass ends meet in U-turns, trim again for it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.tour import tour_to_path, tour_transit_m
from mission_planner.coverage.trim import Trimmer, passes_coverage, tour_turns
from mission_planner.coverage.trim_tour import MAX_TRIMS, _Candidate, _carried
from mission_planner.coverage.types import Pass, Pose, Tour, TourStep
from mission_planner.planner import plan
from mission_planner.testing.checks import check_path, check_path_drives_passes
from tests.conftest import GEODATA

SWATH, RADIUS = 50.0, 15.0
START = (-100.0, -100.0)


@pytest.fixture(scope="module")
def slanted():
    """A field whose top shore slants across the passes: their top ends make a staircase."""
    field = Polygon([(0, 0), (1500, 0), (1500, 900), (0, 300)])
    sweep = math.pi / 2
    return field, make_passes(decompose(field, sweep), SWATH)


def _first_round(field, passes, target=0.99):
    trimmer = Trimmer(passes, field, SWATH, RADIUS, target)
    trimmed, kept = trimmer.trim()
    solved = solve_tour(trimmed, START, RADIUS, solver="native", iterations=300, seed=1)
    return trimmer, trimmed, kept, solved


def test_u_turns_are_found_by_pass_end(slanted):
    field, passes = slanted
    trimmer, trimmed, kept, solved = _first_round(field, passes)
    turns = tour_turns(solved.tour, trimmed, kept, trimmer, RADIUS)
    linked = np.flatnonzero((turns.partner >= 0).any(axis=1))
    assert len(linked) >= len(passes) - 2  # a boustrophedon: every pass turns into a neighbour
    for i, end in zip(*np.nonzero(turns.partner >= 0), strict=True):
        j, j_end = turns.partner[i, end], turns.partner_end[i, end]
        assert turns.partner[j, j_end] == i and turns.partner_end[j, j_end] == end
        assert j_end == end and abs(int(j) - int(i)) == 1  # same side, next pass over
    on_tour = [kept[s.pass_index] for s in solved.tour.steps]
    assert np.isfinite(turns.drop_gain[on_tour]).all()


def test_the_tour_aware_trim_shortens_the_same_tour(slanted):
    field, passes = slanted
    trimmer, trimmed, kept, solved = _first_round(field, passes)
    first_path = tour_to_path(solved.tour, trimmed, RADIUS)
    assert trimmer.error != 1.0 and trimmer.error > 0  # the first trim measured the model
    turns = tour_turns(solved.tour, trimmed, kept, trimmer, RADIUS)
    again, kept_again = trimmer.trim(turns)
    assert passes_coverage(again, field, SWATH) >= 0.99
    carried = _carried(_Candidate(trimmed, kept, solved, 0.0, 1), again, kept_again)
    assert carried is not None
    path = tour_to_path(carried.solved.tour, again, RADIUS)
    check_path(path, RADIUS)
    check_path_drives_passes(path, carried.solved.tour, again)
    assert tour_transit_m(carried.solved.tour, again, RADIUS) == pytest.approx(
        path.transit_length_m
    )
    # the staircase's U-turns get shorter by more than the coverage grows
    assert path.transit_length_m < first_path.transit_length_m - 50.0
    assert path.length_m < first_path.length_m


def test_drop_gain_is_the_detour_through_the_pass():
    passes = [Pass(i, 0, (100.0 * i, 0.0), (100.0 * i, 400.0), 100.0) for i in range(3)]
    steps = (TourStep(0, False), TourStep(1, True), TourStep(2, False))
    trimmer = Trimmer(passes, Polygon([(-50, 0), (250, 0), (250, 400), (-50, 400)]), 100, 20, 0.9)
    for closed in (True, False):
        tour = Tour(Pose(-200.0, 0.0, 0.0), steps, 0.0, closed=closed)
        gains = tour_turns(tour, passes, [0, 1, 2], trimmer, 20.0).drop_gain

        def length(a: Pose, b: Pose) -> float:
            return float(dubins_lengths(a.as_array()[None], b.as_array()[None], 20.0)[0])

        ins = [passes[s.pass_index].entry(s.reverse) for s in steps]
        outs = [passes[s.pass_index].exit(s.reverse) for s in steps]
        start = (-200.0, 0.0)
        home = arrival_pose(outs[1], start)
        middle = length(outs[0], ins[1]) + length(outs[1], ins[2]) - length(outs[0], ins[2])
        last = length(outs[1], ins[2]) - length(outs[1], home)
        if closed:
            last += length(outs[2], arrival_pose(outs[2], start))
        else:
            last = length(outs[1], ins[2])
        first = (
            length(departure_pose(start, ins[0]), ins[0])
            + length(outs[0], ins[1])
            - length(departure_pose(start, ins[1]), ins[1])
        )
        assert gains[[0, 1, 2]] == pytest.approx([first, middle, last])


def test_plan_at_a_target_trims_for_its_tour_and_verifies():
    kw = {
        "swath_width": 60.0,
        "turn_radius": 25.0,
        "vehicle": "plane",
        "iterations": 300,
        "seed": 2,
    }
    result = plan(GEODATA / "sample_lake.geojson", coverage_target=0.99, **kw)
    s = result.summary
    assert 1 <= s.solve.trim_rounds <= MAX_TRIMS and s.coverage_fraction >= 0.99
    check_path(result.path, 25.0)
    check_path_drives_passes(result.path, result.tour, result.passes)
    assert s.total_length_m == pytest.approx(result.path.length_m)
    assert s.solve.lower_bound_m <= s.transit_length_m


def test_a_graph_reduction_trims_once():
    """Renumbered passes would break a reduction's parity rules: no tour-aware rounds there."""
    kw = {"swath_width": 60.0, "turn_radius": 25.0, "vehicle": "plane", "iterations": 300}
    result = plan(GEODATA / "sample_lake.geojson", coverage_target=0.99, graph="specified", **kw)
    assert result.summary.solve.trim_rounds is None
    assert result.summary.coverage_fraction >= 0.99
    check_path_drives_passes(result.path, result.tour, result.passes)
