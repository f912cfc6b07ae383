"""Passes too long for a sortie, cut into pieces that sorties can share.

A sortie drives its ways out and back besides its passes, all within its length budget, and
the campaign's split cuts a tour only between passes. On a large lake a single pass can take
most of the budget: on Lake Saimaa at 60 m swath a 62.8 km pass, 11.6 km by water from the
nearest of 64 launch sites, against the 69.1 km a 12 h sortie may drive. A pass longer than
a quarter of the budget is therefore cut into equal pieces of at most that, driven one after
another as the tour drove the pass: together they cover its strip, and each piece's exit is
the next one's entry, so the tour through them is the same path; the split may then end a
sortie between two pieces. Shorter passes are kept whole (a campaign of them is what it was
before).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from mission_planner.coverage.types import Pass, Segment, Tour, TourStep

__all__ = ["PassPieces", "pass_pieces"]

#: Passes longer than this share of a sortie's budget are cut into pieces no longer.
PIECE_SHARE = 0.25


@dataclass(frozen=True)
class PassPieces:
    """The passes a campaign's sorties drive (the plan's, long ones cut) and its tours on them."""

    passes: tuple[Pass, ...]
    tours: tuple[Tour, ...]
    #: the plan's pass each of ``passes`` is (a piece of)
    origin: tuple[int, ...]


def pass_pieces(passes: Sequence[Pass], tours: Sequence[Tour], budget_m: float) -> PassPieces:
    """``passes`` with those longer than ``PIECE_SHARE`` x ``budget_m`` cut into pieces (see
    the module docstring), renumbered in order, and ``tours`` driving the pieces."""
    longest = PIECE_SHARE * budget_m
    out: list[Pass] = []
    origin: list[int] = []
    pieces_of: list[range] = []
    for p in passes:
        parts = [p] if p.lead_in_m else _cut(p, math.ceil(p.length_m / longest))
        first = len(out)
        out += [replace(q, index=first + k) for k, q in enumerate(parts)]
        origin += [p.index] * len(parts)
        pieces_of.append(range(first, len(out)))
    new_tours = tuple(replace(tour, steps=tuple(_driven(tour.steps, pieces_of))) for tour in tours)
    return PassPieces(tuple(out), new_tours, tuple(origin))


def _driven(steps: Sequence[TourStep], pieces_of: list[range]) -> list[TourStep]:
    """Each step as the steps over its pass's pieces, in the order it drove them."""
    driven = []
    for step in steps:
        pieces = pieces_of[step.pass_index]
        order = reversed(pieces) if step.reverse else pieces
        driven += [TourStep(k, step.reverse) for k in order]
    return driven


def _cut(p: Pass, n: int) -> list[Pass]:
    """``p`` as ``n`` consecutive pieces driven up (a -> b): a straight pass in equal lengths,
    a shoreline pass between the straights and arcs of its route nearest equal lengths."""
    if n <= 1:
        return [p]
    if p.route is None:
        (ax, ay), (bx, by) = p.a, p.b
        ends = [(ax + (bx - ax) * k / n, ay + (by - ay) * k / n) for k in range(n + 1)]
        return [replace(p, a=ends[k], b=ends[k + 1]) for k in range(n)]
    groups = _route_groups(p.route, n)
    return [replace(p, a=_xy(g[0].start), b=_xy(g[-1].end), route=tuple(g)) for g in groups if g]


def _route_groups(route: Sequence[Segment], n: int) -> list[list[Segment]]:
    """The route's segments in ``n`` consecutive groups, each ending at the segment end
    nearest its share of the length (fewer groups where segments are longer than a share)."""
    total = sum(s.length_m for s in route)
    groups: list[list[Segment]] = [[]]
    done = 0.0
    for s in route:
        if groups[-1] and done + s.length_m / 2 > total * len(groups) / n:
            groups.append([])
        groups[-1].append(s)
        done += s.length_m
    return groups


def _xy(pose: object) -> tuple[float, float]:
    return (pose.x_m, pose.y_m)  # type: ignore[attr-defined]
