"""Graph reductions (thesis 4.2): what each removes, and clear failures when no tour is left."""

from __future__ import annotations

import numpy as np
import pytest

from mission_planner.coverage.graph import build_problem
from mission_planner.coverage.reductions import parse_graph, reduce
from mission_planner.coverage.types import Pass
from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.planner import plan
from tests.conftest import GEODATA


@pytest.fixture
def problem():
    passes = [Pass(i, 0, (i * 10.0, 0.0), (i * 10.0, 100.0 + 7 * (i % 3)), 10.0) for i in range(6)]
    return build_problem(passes, (-20.0, -20.0), 15.0)


def _finite_between_passes(problem):
    w = problem.weights[1:, 1:]
    return np.isfinite(w)


def test_complete_keeps_everything(problem):
    assert np.array_equal(reduce(problem, "complete").weights, problem.weights)


def test_specified_fixes_each_direction(problem):
    finite = _finite_between_passes(reduce(problem, "specified"))
    usable = finite.any(axis=0) | finite.any(axis=1)
    # pass 0 (1st) down only, pass 1 (2nd) up only, ...
    assert usable.tolist() == [
        False,
        True,
        True,
        False,
        False,
        True,
        True,
        False,
        False,
        True,
        True,
        False,
    ]


def test_alternating_drops_same_direction_edges(problem):
    finite = _finite_between_passes(reduce(problem, "alternating"))
    up = np.arange(12) % 2 == 0
    assert not finite[np.ix_(up, up)].any() and not finite[np.ix_(~up, ~up)].any()
    off_diagonal = ~np.eye(12, dtype=bool)
    assert finite[np.ix_(up, ~up)][off_diagonal[np.ix_(up, ~up)]].all()


def test_restricted_drops_heavy_edges(problem):
    w = problem.weights[1:, 1:]
    finite = w[np.isfinite(w)]
    cut = finite.mean() + 0.5 * finite.std()
    reduced = reduce(problem, "restricted:0.5").weights[1:, 1:]
    assert np.all(np.isinf(reduced[w > cut])) and np.all(
        np.isfinite(reduced[np.isfinite(w) & (w <= cut)])
    )
    # the start vertex keeps all its edges
    assert np.all(np.isfinite(reduce(problem, "restricted:0").weights[0, 1:]))


def test_combination_is_both(problem):
    both = np.isfinite(reduce(problem, "specified+restricted:1").weights)
    one = np.isfinite(reduce(problem, "specified").weights)
    assert not (both & ~one).any()


def test_no_way_out_is_named(problem):
    with pytest.raises(
        InfeasiblePlan, match=r"restricted:-5 leaves pass \d+ with no edge.*larger Z"
    ):
        reduce(problem, "restricted:-5")


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("bogus", "unknown --graph 'bogus'"),
        ("restricted", "needs a number"),
        ("alternating:2", "takes no argument"),
    ],
)
def test_bad_spec(spec, message):
    with pytest.raises(InvalidOption, match=message):
        parse_graph(spec)


@pytest.mark.parametrize(
    "graph",
    [
        "specified",
        "alternating",
        "restricted:1",
        "specified+restricted:1",
        "alternating+restricted:1",
    ],
)
def test_reduced_plans_stay_valid_and_no_shorter_than_complete(graph):
    field = GEODATA / "thesis_two_holes.geojson"
    full = plan(
        field, swath_width=10, turn_radius=15, iterations=300, angle_deg=0.0, vehicle="plane"
    )
    reduced = plan(
        field,
        swath_width=10,
        turn_radius=15,
        iterations=300,
        angle_deg=0.0,
        graph=graph,
        vehicle="plane",
    )
    assert reduced.summary.coverage_fraction >= 0.995
    assert reduced.summary.graph == graph
    # a reduction only removes options; OR-Tools is a heuristic, so allow it a little slack
    assert reduced.summary.transit_length_m >= 0.97 * full.summary.transit_length_m
