"""Fence zones in the lake's metres: one inclusion polygon in a band, exclusions round islands.

The inclusion polygon ``P`` must satisfy ``inner ⊆ P ⊆ outer``: ``outer`` is where the fence
may be (a boat's water less the fence margin), ``inner`` what it must hold (the missions'
tracks plus the clearance). An exclusion ``E`` must hold its island plus the fence margin and
stay off ``inner``. Both are simplified by :func:`.band.fewest_chords` along a chain drawn in
the middle of the band, then checked as whole polygons; a zone that fails its check is never
returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.geofence.band import fewer_vertices, fewest_chords

__all__ = [
    "CIRCLE_WRITTEN_GROWTH",
    "INCLUSION_REACHES_M",
    "MetreZone",
    "exclusion_zone",
    "inclusion_zone",
]

#: Slack of the containment checks (metres): chords end on the band's own edges.
_EPS_M = 1e-3
_QUAD_SEGS = 4
#: How far past the inner region the chain may run where the band is wide (metres): farther
#: lets chords cut across open water, nearer follows the path. Both are tried.
INCLUSION_REACHES_M = (100.0, 20.0)
#: A circle is written this much larger than drawn: the metres of a UTM zone are at most
#: 0.1 % off the ground's, and the circle must still hold its island (``net._lonlat_zone``).
CIRCLE_WRITTEN_GROWTH = 1.001
#: The merges of :func:`.band.fewer_vertices` are tried on a polygon over its target of at
#: most this many times the target: they took at most two thirds off the greedy walk's
#: vertices on Lake Jocassee's sortie fences (29 -> 11), and a whole lake's fence far over
#: the storage would cost seconds of merges only to be dropped for one fence a sortie.
_MERGE_WITHIN = 3
#: How far inside the band's edges its edge vertices are taken as merge candidates (metres).
_EDGE_INSET_M = 0.02
#: The edges are thinned first (Douglas-Peucker, metres: the vertices kept are the edge's
#: own): on 40 of Hartwell's 8 h sortie fences, whose shore has a vertex every few metres,
#: the merges took 24.0 s against 39.8 for 0.4 % more vertices (1 m: 21.5 s, +1.2 %).
_EDGE_THINNING_M = 0.25


@dataclass(frozen=True)
class MetreZone:
    """A fence polygon (``polygon``) or circle (``center``, ``radius_m``) in metres."""

    inclusion: bool
    polygon: Polygon | None = None
    center: tuple[float, float] | None = None
    radius_m: float = 0.0

    @property
    def items(self) -> int:
        return 1 if self.polygon is None else len(self.polygon.exterior.coords) - 1

    @property
    def shape(self) -> BaseGeometry:
        """The polygon, or a polygon just round the circle (its edges touch it)."""
        if self.polygon is not None:
            return self.polygon
        assert self.center is not None
        return Point(self.center).buffer(self.radius_m / math.cos(math.pi / 64), 16)


def inclusion_zone(
    outer: Polygon, inner: Polygon, band_m: float, target: int = 0
) -> MetreZone | None:
    """The inclusion polygon with the fewest vertices found between ``inner`` and ``outer``
    (``band_m``: the band's nominal width); None when ``inner`` is not inside ``outer``.
    The greedy walk runs along a chain out to each of ``INCLUSION_REACHES_M`` past ``inner``
    while the best has more than ``target`` vertices; a best still over ``target`` has pairs
    of its vertices merged into points of the band's edges (:func:`.band.fewer_vertices`).
    (The walk from four places round the chain, as before the merges, found on Lake
    Jocassee's sortie fences the same six over 84 points in 1.4x the time: the merges undo
    what a walk's start decides.)"""
    allowed = outer.buffer(_EPS_M, _QUAD_SEGS)
    if not allowed.contains(inner):
        return None
    half = band_m / 2
    best: Polygon | None = None
    for reach in INCLUSION_REACHES_M:
        if best is not None and _count(best) <= target:
            break
        mid = shapely.intersection(outer.buffer(-half, _QUAD_SEGS), inner.buffer(reach, _QUAD_SEGS))
        near = shapely.intersection(inner.buffer(min(half, reach) / 2, _QUAD_SEGS), outer)
        chain_region = _largest(shapely.union(mid, near))
        if chain_region is None:
            continue
        chain = np.asarray(chain_region.exterior.coords)[:-1]
        kept = fewest_chords(chain, allowed, inner)
        if len(kept) < 3:  # chords on one side of ``inner``: there and back, no polygon
            continue
        candidate = Polygon(chain[kept])
        if _holds(candidate, inner, allowed) and (best is None or _count(candidate) < _count(best)):
            best = candidate
    if best is None:
        best = Polygon(outer.exterior)  # the unsimplified band edge always holds
    elif target < _count(best) <= _MERGE_WITHIN * max(target, 1):
        edges = [
            *shapely.get_parts(outer.buffer(-_EDGE_INSET_M, _QUAD_SEGS)),
            inner.buffer(_EDGE_INSET_M, _QUAD_SEGS),
        ]
        candidates = _vertices(list(shapely.simplify(edges, _EDGE_THINNING_M)))
        merged = _merged(best, candidates, allowed, inner, inner)
        if _holds(merged, inner, allowed):
            best = merged
    return MetreZone(True, shapely.normalize(best))


def exclusion_zone(
    island: Polygon, keep_clear: BaseGeometry, clearance_m: float
) -> MetreZone | None:
    """The cheapest exclusion holding ``island`` (its margin included) and off ``keep_clear``:
    a circle (one item) where one fits, else a simplified polygon; None if even the island
    itself meets ``keep_clear``."""
    gap = float(shapely.distance(island, keep_clear))
    if not gap > _EPS_M:
        return None
    circle = shapely.minimum_bounding_circle(island)
    center = circle.centroid
    radius = float(shapely.minimum_bounding_radius(island)) + _EPS_M
    # written 0.1 % larger (CIRCLE_WRITTEN_GROWTH), it must still keep off the tracks: on a
    # large island (Lake Saimaa's 23.7 km circle) that is 24 m, more than the gap may be
    if shapely.distance(center, keep_clear) > radius * CIRCLE_WRITTEN_GROWTH + _EPS_M:
        return MetreZone(False, center=(center.x, center.y), radius_m=radius)
    grow = min(gap / 2, max(clearance_m, np.sqrt(island.area)))
    forbidden = shapely.union(keep_clear, island.buffer(-_EPS_M, _QUAD_SEGS))
    region = _largest(shapely.difference(island.buffer(grow, _QUAD_SEGS), keep_clear))
    if region is None:
        return None
    chain = np.asarray(Polygon(region.exterior).exterior.coords)[:-1]
    kept = fewest_chords(chain, None, forbidden)
    candidate = Polygon(chain[kept]) if len(kept) >= 3 else None  # else there and back
    if candidate is None or not _excludes(candidate, island, keep_clear):
        candidate = Polygon(island.exterior)
    elif _count(candidate) > 3:
        edges = _vertices([island.buffer(_EDGE_INSET_M, _QUAD_SEGS)])
        merged = _merged(candidate, np.concatenate([chain, edges]), None, forbidden, island)
        if _excludes(merged, island, keep_clear):
            candidate = merged
    return MetreZone(False, shapely.normalize(candidate))


def _excludes(candidate: Polygon, island: Polygon, keep_clear: BaseGeometry) -> bool:
    return (
        candidate.is_valid
        and len(candidate.exterior.coords) >= 4
        and candidate.buffer(_EPS_M).contains(island)
        and not candidate.intersects(keep_clear)
    )


def _merged(
    polygon: Polygon,
    candidates: np.ndarray,
    allowed: BaseGeometry | None,
    forbidden: BaseGeometry,
    held: Polygon,
) -> Polygon:
    """``polygon`` with pairs of its vertices merged into ``candidates``, still round
    ``held`` (see :func:`.band.fewer_vertices`)."""
    ring = np.asarray(polygon.exterior.coords)[:-1]
    inside = held.representative_point()
    return Polygon(fewer_vertices(ring, candidates, allowed, forbidden, (inside.x, inside.y)))


def _vertices(polygons: list[BaseGeometry]) -> np.ndarray:
    """The exterior vertices of ``polygons`` (Polygons; anything else is skipped), (n, 2)."""
    rings = [
        np.asarray(p.exterior.coords)[:-1]
        for p in polygons
        if isinstance(p, Polygon) and not p.is_empty
    ]
    return np.concatenate(rings) if rings else np.empty((0, 2))


def _holds(candidate: Polygon, inner: Polygon, allowed: BaseGeometry) -> bool:
    return (
        candidate.is_valid
        and len(candidate.exterior.coords) >= 4
        and candidate.buffer(_EPS_M).contains(inner)
        and allowed.contains(candidate)
    )


def _largest(geom: BaseGeometry) -> Polygon | None:
    parts = [g for g in shapely.get_parts(geom) if isinstance(g, Polygon) and not g.is_empty]
    return max(parts, key=lambda g: g.area) if parts else None


def _count(p: Polygon) -> int:
    return len(p.exterior.coords) - 1
