"""Where a boat may drive: the lake less a shore margin, the part it can reach, and the rest.

``safe`` is the lake shrunk by the shore margin (GPS and map error): the path must stay inside
it. Narrow arms close up when shrunk, so it falls into pieces; the boat gets the piece of its
launch point. Inside that piece, ``working`` is the water where a turning circle of the
vehicle fits (the piece opened by the turning clearance): passes and shoreline passes are laid
there, and ``routing`` (the piece shrunk by the clearance) is where transits are routed, so
that a path around a headland keeps a turning circle's room from it. What is left out either
way is reported as unreachable, piece by piece, never planned through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon
from shapely.ops import nearest_points

from mission_planner.errors import InfeasiblePlan, InvalidOption

__all__ = ["UnreachableWater", "Water", "clearance_radius", "inside_point", "make_water"]

#: Turning clearance as a multiple of the turn radius: fillets of the radius then fit on the
#: buffer's polygonal arcs (which need 1/cos(half a chord's angle) ~ 1.005) with room to spare.
CLEARANCE_FACTOR = 1.1
#: Pieces of left-out water smaller than this many square swaths are slivers, not worth a line.
_REPORT_MIN_SWATHS2 = 0.25
_QUAD_SEGS = 8


def clearance_radius(turn_radius_m: float) -> float:
    """Room kept between a routed transit and the safe-water edge."""
    return CLEARANCE_FACTOR * turn_radius_m


@dataclass(frozen=True)
class UnreachableWater:
    """A piece of the lake the boat cannot get to, and why."""

    polygon: Polygon = field(repr=False)
    area_m2: float
    centroid_xy: tuple[float, float]
    reason: str


@dataclass(frozen=True)
class Water:
    """The boat's water: safe (the path's limit), working (passes), routing (transits)."""

    lake: Polygon | MultiPolygon = field(repr=False)
    shore_margin_m: float
    safe: Polygon = field(repr=False)
    routing: Polygon = field(repr=False)
    clearance_m: float
    turn_radius_m: float
    #: the pieces of safe water away from the launch's (cut off where the lake narrows)
    cut_off: tuple[UnreachableWater, ...] = field(repr=False)
    #: left-out water smaller than this is a sliver, not reported (m²)
    report_min_m2: float

    def __post_init__(self) -> None:
        shapely.prepare(self.safe)  # every transit priced is checked against it: 2x faster

    @cached_property
    def working(self) -> Polygon | MultiPolygon:
        """The safe water where a turning circle fits: the routing water dilated by the
        clearance (kept inside the safe water). Only figures need it (what is too narrow, the
        planning outline), so it is built on demand: Hartwell's 318,790 vertices take 2.3 s."""
        if self.clearance_m <= 0:
            return self.safe
        return shapely.intersection(self.routing.buffer(self.clearance_m, _QUAD_SEGS), self.safe)

    @cached_property
    def unreachable(self) -> tuple[UnreachableWater, ...]:
        """The water left out, piece by piece and why: cut off from the launch, or too narrow
        to turn in (safe water outside the working water); slivers are not reported."""
        narrow = shapely.difference(self.safe, self.working.buffer(1e-6))
        reason = f"too narrow to turn in with a {self.turn_radius_m:g} m turn radius"
        pieces = [*self.cut_off, *(_unreachable(p, reason) for p in _pieces(narrow))]
        return tuple(u for u in pieces if u.area_m2 >= self.report_min_m2)

    def inset(self, distance_m: float) -> Polygon | MultiPolygon:
        """The working water ``distance_m`` in from its edge (at least the turning clearance).

        The working water is the safe water opened by the clearance c, and an opening by c
        eroded by d >= c is the erosion by d (every point of a disc of radius d lies in a disc
        of radius c inside it); the safe water is the lake eroded by the margin. So this is
        the lake eroded by margin + d, its pieces in the routing water: the same region from
        the lake's outline instead of the working water's, whose buffered corners are arcs
        (Hartwell: 43,790 vertices against 318,790; each inset 3-4x sooner).
        """
        if distance_m < self.clearance_m:
            raise ValueError(f"inset {distance_m} m is under the clearance {self.clearance_m} m")
        eroded = self.lake.buffer(-(self.shore_margin_m + distance_m), _QUAD_SEGS)
        pieces = [g for g in shapely.get_parts(eroded) if isinstance(g, Polygon) and g.area > 0]
        inside = shapely.contains(self.routing, shapely.point_on_surface(pieces))
        kept = [g for g, keep in zip(pieces, inside, strict=True) if keep]
        return MultiPolygon(kept) if len(kept) != 1 else kept[0]

    def inside(self, xy: np.ndarray) -> np.ndarray:
        """Which points (n, 2) lie in safe water."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return shapely.contains_xy(self.safe, xy[:, 0], xy[:, 1])

    @cached_property
    def reachable_lake(self) -> Polygon | MultiPolygon:
        """The part of the lake a boat working this water covers: working water plus margin.

        The working water is the routing water dilated by the clearance (clipped to the safe
        water, which an opening lies in: the clip only trims the buffer's chords), so this is
        the routing water dilated by clearance plus margin, in the lake: one buffer, and the
        layout need not wait for the working water (Hartwell 5.5 -> 3.2 s, Murray 2.4 ->
        1.6 s; the region moves by 2,400 m² of 220 km² and 1,300 of 198, the chords of one
        buffer against two)."""
        grown = self.routing.buffer(self.clearance_m + self.shore_margin_m, _QUAD_SEGS)
        return shapely.intersection(self.lake, grown)


def make_water(
    lake: Polygon | MultiPolygon,
    shore_margin_m: float,
    turn_radius_m: float,
    swath_width_m: float,
    launch_xy: tuple[float, float] | None,
) -> Water:
    """The boat's water from the lake (metres), launched at (or nearest to) ``launch_xy``.

    Without a launch point the largest piece of safe water is worked, launched at its edge.
    """
    if not (math.isfinite(shore_margin_m) and shore_margin_m >= 0):
        raise InvalidOption(f"--shore-margin must be >= 0 m, got {shore_margin_m}")
    safe_all = lake.buffer(-shore_margin_m, _QUAD_SEGS) if shore_margin_m > 0 else lake
    pieces = _pieces(safe_all)
    if not pieces:
        raise InfeasiblePlan(
            f"no water is left once {shore_margin_m:g} m of shore margin is taken off the lake"
        )
    chosen = launch_xy is not None
    if launch_xy is None:
        edge = pieces[0].exterior.coords[0]
        launch_xy = (float(edge[0]), float(edge[1]))
    launch = Point(launch_xy)
    safe = min(pieces, key=lambda p: p.distance(launch))
    cut_off = tuple(
        _unreachable(p, "cut off from the launch where the lake narrows below twice the margin")
        for p in pieces
        if p is not safe
    )
    clearance = clearance_radius(turn_radius_m)
    routing_all = _pieces(safe.buffer(-clearance, _QUAD_SEGS)) if clearance > 0 else [safe]
    if not routing_all:
        raise InfeasiblePlan(
            f"the water at the launch is too narrow for a {turn_radius_m:g} m turn radius "
            f"inside a {shore_margin_m:g} m shore margin"
        )
    # no launch given: the largest water, not the scrap of it nearest an arbitrary shore point
    routing = min(routing_all, key=lambda p: p.distance(launch)) if chosen else routing_all[0]
    return Water(
        lake=lake,
        shore_margin_m=shore_margin_m,
        safe=safe,
        routing=routing,
        clearance_m=clearance,
        turn_radius_m=turn_radius_m,
        cut_off=cut_off,
        report_min_m2=_REPORT_MIN_SWATHS2 * swath_width_m**2,
    )


def _pieces(geom: object) -> list[Polygon]:
    parts = [g for g in shapely.get_parts(geom) if isinstance(g, Polygon) and g.area > 0]
    return sorted(parts, key=lambda p: -p.area)


def _unreachable(piece: Polygon, reason: str) -> UnreachableWater:
    c = piece.representative_point()
    return UnreachableWater(piece, float(piece.area), (float(c.x), float(c.y)), reason)


def inside_point(polygon: Polygon, point: Point) -> tuple[float, float]:
    """The point itself if it is inside, else the nearest point a hair inside the polygon."""
    if polygon.contains(point):
        return float(point.x), float(point.y)
    edge = nearest_points(polygon.boundary, point)[0]
    inner = polygon.buffer(-0.01)
    if not inner.is_empty:
        edge = nearest_points(inner, edge)[0]
    return float(edge.x), float(edge.y)
