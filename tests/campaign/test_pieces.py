"""Passes too long for a sortie, cut into pieces: the same ground, driven in the same order."""

from __future__ import annotations

import itertools
import math

import pytest

from mission_planner.campaign.pieces import pass_pieces
from mission_planner.coverage.types import Arc, Pass, Pose, Straight, Tour, TourStep


def _tour(*steps: tuple[int, bool]) -> Tour:
    return Tour(Pose(0, 0, 0), tuple(TourStep(k, r) for k, r in steps), 0.0)


def test_a_pass_over_half_the_budget_becomes_pieces_of_a_quarter_driven_as_it_was():
    long = Pass(0, 0, (0.0, 0.0), (1000.0, 0.0), 60.0)
    short = Pass(1, 0, (0.0, 60.0), (200.0, 60.0), 60.0)
    pieces = pass_pieces([long, short], [_tour((0, True), (1, False))], budget_m=1000.0)
    # 1000 m > 250 m: four pieces of 250 m; 200 m is kept whole
    assert [p.index for p in pieces.passes] == [0, 1, 2, 3, 4] and pieces.origin == (0, 0, 0, 0, 1)
    assert [p.a for p in pieces.passes[:4]] == [(0, 0), (250, 0), (500, 0), (750, 0)]
    assert pieces.passes[3].b == (1000, 0) and pieces.passes[4] == Pass(
        4, 0, short.a, short.b, 60.0
    )
    # driven down as the pass was: the last piece first, each reversed; exits meet entries
    steps = pieces.tours[0].steps
    assert steps == tuple(TourStep(k, True) for k in (3, 2, 1, 0)) + (TourStep(4, False),)
    for a, b in itertools.pairwise(steps[:4]):
        out = pieces.passes[a.pass_index].exit(a.reverse)
        into = pieces.passes[b.pass_index].entry(b.reverse)
        assert (out.x_m, out.y_m, out.heading_rad) == pytest.approx(
            (into.x_m, into.y_m, into.heading_rad)
        )
    assert sum(p.length_m for p in pieces.passes[:4]) == pytest.approx(long.length_m)


def test_a_shoreline_pass_is_cut_between_its_straights_and_arcs():
    first = Straight(Pose(0, 0, 0), 300.0)
    arc = Arc(first.end, 50.0, 1, math.pi / 2)
    last = Straight(arc.end, 300.0)
    route = (first, arc, last)
    shore = Pass(0, 0, (0.0, 0.0), (last.end.x_m, last.end.y_m), 60.0, route=route)
    pieces = pass_pieces([shore], [_tour((0, False))], budget_m=1000.0)
    # 678.5 m > 250: three shares of 226 m, each ending at the segment end nearest its share
    assert [p.route for p in pieces.passes] == [(first,), (arc,), (last,)]
    assert sum(p.length_m for p in pieces.passes) == pytest.approx(shore.length_m)
    assert pieces.passes[1].a == pytest.approx((arc.start.x_m, arc.start.y_m))


def test_a_plane_pass_with_a_lead_in_is_kept_whole():
    lead = Pass(0, 0, (0.0, 0.0), (2000.0, 0.0), 60.0, lead_in_m=100.0)
    pieces = pass_pieces([lead], [_tour((0, False))], budget_m=1000.0)
    assert pieces.passes == (lead,) and pieces.tours[0].steps == (TourStep(0, False),)
