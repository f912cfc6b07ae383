"""Shoreline passes: rings that follow the working-water edge, cut into pieces the tour can use.

Turns must stay in the water, so the straight passes stop a band short of the shore (see
``inner_region``); the band is covered by ``ring_count`` rings offset one swath apart from the
edge. Each ring is the offset curve opened and closed by the turning clearance (so neither a
headland nor a bay bends it tighter than the vehicle turns), rounded into straights and arcs
of the turn radius, and cut into pieces of about ``CHUNK_SWATHS`` swaths. Every piece is a
pass like any other, drivable both ways: the tour decides when to drive it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.boat.fillet import fillet_polyline
from mission_planner.boat.water import Water, clearance_radius
from mission_planner.coverage.types import COVERAGE, Arc, Pass, Segment, Straight
from mission_planner.coverage.verify import buffer_lines

__all__ = [
    "CHUNK_SWATHS",
    "SHORELINE_CELL",
    "inner_region",
    "pocket_offsets",
    "pocket_passes",
    "pocket_rings",
    "ring_count",
    "shoreline_passes",
    "split_route",
]

#: A shoreline piece is about this many swaths long.
CHUNK_SWATHS = 40.0
#: Turn room kept beyond a pass end's half swath, as a fraction of a swath, where it costs
#: no extra ring.
OVERLAP_SWATHS = 0.1
#: The rings' band overlaps the passes' region by this fraction of a swath (no seam gaps).
SEAM_SWATHS = 0.02
#: Ring 0's swath reaches this fraction of a swath past the shoreline.
SHORE_OVERLAP_SWATHS = 0.05
#: cell_index of a shoreline pass (it belongs to no boustrophedon cell).
SHORELINE_CELL = -1
_QUAD_SEGS = 8
# The closest a pocket ring comes to the safe-water edge, in turning clearances.
_POCKET_CLEARANCES = 2.0
# The shortest pocket pass worth driving, in turning clearances (or a swath, if shorter).
_POCKET_MIN_CLEARANCES = 4.0
# Uncovered pieces smaller than this many square swaths are not worth a pass.
_GAP_MIN_SWATHS2 = 0.01
# Ring vertices closer than this fraction of a swath to the line through their neighbours go:
# fewer corners, fewer mission items; the ring moves by at most this much.
_SIMPLIFY_SWATHS = 0.05


def ring_count(swath_width_m: float, turn_radius_m: float, shore_margin_m: float) -> int:
    """Rings needed so that their band meets the passes' region with every turn room kept."""
    least = clearance_radius(turn_radius_m) + 0.5 * swath_width_m  # a pass end's turn room
    reach = least + shore_margin_m + (SHORE_OVERLAP_SWATHS + SEAM_SWATHS) * swath_width_m
    return max(1, math.ceil(reach / swath_width_m - 1e-9))


def band_width(swath_width_m: float, turn_radius_m: float, shore_margin_m: float) -> float:
    """How far in from the safe-water edge the straight passes' region starts.

    A pass ends at most half a swath beyond its region (where the edge is oblique), and its
    turn needs the clearance beyond that; up to ``OVERLAP_SWATHS`` more is kept where the
    rings' band reaches that far, and the band overlaps the region by ``SEAM_SWATHS``.
    """
    rings = ring_count(swath_width_m, turn_radius_m, shore_margin_m)
    ring_reach = (rings - SHORE_OVERLAP_SWATHS - SEAM_SWATHS) * swath_width_m - shore_margin_m
    roomy = clearance_radius(turn_radius_m) + (0.5 + OVERLAP_SWATHS) * swath_width_m
    return min(roomy, ring_reach)


def ring_offset(k: int, swath_width_m: float, turn_radius_m: float, shore_margin_m: float) -> float:
    """Distance of ring ``k`` in from the safe-water edge: its swath reaches a little past the
    real shore (so a mission's chords, a hair inside the arcs, still reach it), unless the
    turning clearance keeps it further in."""
    wanted = (k + 0.5 - SHORE_OVERLAP_SWATHS) * swath_width_m - shore_margin_m
    return max(wanted, clearance_radius(turn_radius_m))


def inner_region(
    water: Water, swath_width_m: float, turn_radius_m: float, shore_margin_m: float
) -> Polygon | MultiPolygon:
    """The water left to the straight passes: every turn at their ends fits in the water."""
    return water.inset(band_width(swath_width_m, turn_radius_m, shore_margin_m))


def shoreline_passes(
    water: Water,
    swath_width_m: float,
    turn_radius_m: float,
    rings: int,
    shore_margin_m: float,
    first_index: int,
) -> list[Pass]:
    """The shoreline rings as passes, numbered from ``first_index``."""
    clearance = clearance_radius(turn_radius_m)
    passes: list[Pass] = []
    for k in range(rings):
        offset = ring_offset(k, swath_width_m, turn_radius_m, shore_margin_m)
        for ring in _offset_rings(water, offset, clearance):
            xy = shapely.get_coordinates(shapely.simplify(ring, _SIMPLIFY_SWATHS * swath_width_m))
            route = fillet_polyline(xy, turn_radius_m, COVERAGE, closed=True)
            for piece in split_route(route, CHUNK_SWATHS * swath_width_m):
                passes.append(_curved_pass(first_index + len(passes), piece, swath_width_m))
    return passes


def _curved_pass(index: int, route: tuple[Segment, ...], swath_width_m: float) -> Pass:
    """A shoreline or pocket pass: its route, from its first pose to its last."""
    a, b = route[0].start, route[-1].end
    return Pass(
        index=index,
        cell_index=SHORELINE_CELL,
        a=(a.x_m, a.y_m),
        b=(b.x_m, b.y_m),
        width_m=swath_width_m,
        route=route,
    )


def pocket_offsets(
    swath_width_m: float, turn_radius_m: float, shore_margin_m: float
) -> list[float]:
    """The ring offsets :func:`pocket_passes` tries in turn: half the first shoreline ring's,
    a quarter..., down to two turning clearances."""
    closest = _POCKET_CLEARANCES * clearance_radius(turn_radius_m)
    offset = ring_offset(0, swath_width_m, turn_radius_m, shore_margin_m)
    offsets = []
    while offset > closest:
        offset = max(offset / 2, closest)
        offsets.append(offset)
    return offsets


def pocket_rings(water: Water, offset_m: float, turn_radius_m: float) -> list:
    """The rings of one of the :func:`pocket_offsets` (whole-water buffers: the costly part,
    which needs nothing but the water, so a caller may build them ahead)."""
    return _offset_rings(water, offset_m, clearance_radius(turn_radius_m))


def pocket_passes(
    rings: Sequence[list],
    reachable: Polygon | MultiPolygon,
    covered: Polygon | MultiPolygon,
    swath_width_m: float,
    turn_radius_m: float,
    first_index: int,
) -> list[Pass]:
    """Passes into the arms and coves the rings do not reach: rings closer to the shore, clipped.

    A ring half a swath in from the shore cannot enter an arm narrower than a swath. The rings
    at half, a quarter, ... of that offset (down to two turning clearances, which leaves the
    boat room to turn where a pass ends) can; the parts of
    them that run through water still uncovered become open passes: each goes up one side of
    the arm, rounds its head at no less than the turn radius, and comes back down the other.
    ``rings``: :func:`pocket_rings` at each of the :func:`pocket_offsets`, in order (the
    costly part, built ahead by the caller).
    """
    clearance = clearance_radius(turn_radius_m)
    shortest = min(swath_width_m, _POCKET_MIN_CLEARANCES * clearance)  # a cove's in and out
    passes: list[Pass] = []
    gaps = _gaps(reachable, covered, swath_width_m)
    for level, here in enumerate(rings):
        if gaps.is_empty:
            break
        near = _near_gaps(gaps.buffer(swath_width_m / 2, _QUAD_SEGS))
        new_lines = []
        for ring in here:
            for piece in shapely.get_parts(near(ring)):
                if piece.geom_type != "LineString" or piece.length < shortest:
                    continue
                simple = shapely.simplify(piece, _SIMPLIFY_SWATHS * swath_width_m)
                xy = shapely.get_coordinates(simple)
                route = fillet_polyline(xy, turn_radius_m, COVERAGE)
                if not route:
                    continue
                passes.append(_curved_pass(first_index + len(passes), route, swath_width_m))
                new_lines.append(piece)
        if new_lines and level < len(rings) - 1:  # the gaps left matter to a next level only
            strips = buffer_lines(new_lines, swath_width_m / 2, _QUAD_SEGS)
            covered = shapely.union(covered, strips)
            gaps = _gaps(reachable, covered, swath_width_m)
    return passes


def _near_gaps(near: Polygon | MultiPolygon) -> Callable[[BaseGeometry], BaseGeometry]:
    """``ring -> ring ∩ near``, each ring against only the pieces of ``near`` it meets (an
    index of them): Hartwell's 110 rings against all 1,931 pieces (264,000 vertices) took
    1.23 s, against their own 0.12 s."""
    pieces = shapely.get_parts(near)
    index = shapely.STRtree(pieces)

    def clip(ring: BaseGeometry) -> BaseGeometry:
        met = np.sort(index.query(ring, predicate="intersects"))
        if len(met) == 0:
            return LineString()
        return shapely.intersection(
            ring, pieces[met[0]] if len(met) == 1 else MultiPolygon(list(pieces[met]))
        )

    return clip


def _gaps(
    reachable: Polygon | MultiPolygon, covered: Polygon | MultiPolygon, swath_width_m: float
) -> Polygon | MultiPolygon:
    """Uncovered reachable water, less slivers (under a hundredth of a square swath): the
    parts of one difference, so disjoint already (a union of them took Hartwell 0.4 s)."""
    parts = shapely.get_parts(shapely.difference(reachable, covered))
    keep = parts[shapely.area(parts) >= _GAP_MIN_SWATHS2 * swath_width_m**2]
    return MultiPolygon(list(keep)) if len(keep) else Polygon()


def _offset_rings(water: Water, offset_m: float, clearance_m: float) -> list:
    """Boundary rings of the working water ``offset_m`` in from its edge, smoothed by the
    clearance: opened (eroded and dilated) then closed (dilated and eroded). The erosions
    add up, and so do the dilations: the inset by offset + clearance, dilated by twice the
    clearance, eroded by it (three buffers instead of five)."""
    if clearance_m > 0:
        region = water.inset(offset_m + clearance_m).buffer(2 * clearance_m, _QUAD_SEGS)
        region = region.buffer(-clearance_m, _QUAD_SEGS)
    else:
        region = water.inset(offset_m)
    rings = []
    for poly in shapely.get_parts(region):
        if isinstance(poly, Polygon) and not poly.is_empty:
            rings.append(poly.exterior)
            rings.extend(poly.interiors)
    return rings


def split_route(route: tuple[Segment, ...], target_m: float) -> list[tuple[Segment, ...]]:
    """The route cut into pieces of equal length, about ``target_m`` each."""
    total = sum(s.length_m for s in route)
    if total <= 0:
        return []
    count = max(1, round(total / target_m))
    cuts = [total * i / count for i in range(1, count)]
    pieces: list[tuple[Segment, ...]] = []
    current: list[Segment] = []
    done = 0.0
    for seg in route:
        while cuts and done + seg.length_m > cuts[0]:
            head, seg = _split_segment(seg, cuts[0] - done)
            done += head.length_m
            current.append(head)
            pieces.append(tuple(current))
            current = []
            cuts.pop(0)
        current.append(seg)
        done += seg.length_m
    pieces.append(tuple(current))
    return [p for p in pieces if sum(s.length_m for s in p) > 0]


def _split_segment(seg: Segment, at_m: float) -> tuple[Segment, Segment]:
    at_m = min(max(at_m, 0.0), seg.length_m)
    if isinstance(seg, Straight):
        head = Straight(seg.start, at_m, seg.kind)
        return head, Straight(head.end, seg.length_m - at_m, seg.kind)
    angle = at_m / seg.radius_m
    head = Arc(seg.start, seg.radius_m, seg.turn, angle, seg.kind)
    return head, Arc(head.end, seg.radius_m, seg.turn, max(seg.angle_rad - angle, 0.0), seg.kind)
