"""The figures printed with every boat plan, computed from the path and the lake alone.

Nothing here trusts the planner: the path is sampled every metre and each sample is tested
against safe water (the lake less the shore margin) and measured to the real shoreline.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.boat.water import Water
from mission_planner.coverage.types import Path, sample_run

__all__ = ["BoatChecks", "boat_checks", "inside_share", "min_shore_distance", "sampled_xy"]

#: Samples along the path for the inside-safe-water test (metres).
INSIDE_SPACING_M = 1.0
#: Samples for the distance to shore (metres): the distance changes by at most this between two.
DISTANCE_SPACING_M = 5.0
#: The closest approach is searched first among the samples this near the shore (metres).
NEAR_SHORE_M = 50.0
#: Points sampled and tested at a time.
CHUNK_POINTS = 2_000_000


@dataclass(frozen=True)
class BoatChecks:
    """Independent safety and coverage figures of a boat plan."""

    inside_safe_fraction: float
    first_outside_xy: tuple[float, float] | None
    min_shore_distance_m: float
    reachable_coverage: float
    unreachable_area_m2: float


def boat_checks(water: Water, paths: tuple[Path, ...], missed: BaseGeometry) -> BoatChecks:
    """Share of path samples in safe water, closest approach to shore, reachable coverage.

    ``missed`` is the part of the lake the plan's verification found uncovered.
    """
    inside, first = inside_share(water, paths)
    closest = min(
        min_shore_distance(water.lake, xy) for xy in sampled_xy(paths, DISTANCE_SPACING_M)
    )
    reachable = water.reachable_lake
    missed_here = shapely.intersection(missed, reachable).area
    return BoatChecks(
        inside_safe_fraction=inside,
        first_outside_xy=first,
        min_shore_distance_m=closest,
        reachable_coverage=1.0 - missed_here / reachable.area if reachable.area > 0 else 0.0,
        unreachable_area_m2=float(sum(u.area_m2 for u in water.unreachable)),
    )


def inside_share(water: Water, paths: tuple[Path, ...]) -> tuple[float, tuple[float, float] | None]:
    """Share of the paths' 1 m samples inside the water's limit, and the first sample outside."""
    inside = total = 0
    first: tuple[float, float] | None = None
    for xy in sampled_xy(paths, INSIDE_SPACING_M):
        ok = water.inside(xy)
        inside, total = inside + int(ok.sum()), total + len(ok)
        outside = np.flatnonzero(~ok)
        if first is None and len(outside):
            first = (float(xy[outside[0], 0]), float(xy[outside[0], 1]))
    return inside / total if total else 1.0, first


def sampled_xy(paths: tuple[Path, ...], spacing_m: float) -> Iterator[np.ndarray]:
    """The paths' points every ``spacing_m`` (as ``Path.sample``), in chunks of at most about
    ``CHUNK_POINTS``: memory stays bounded on any survey (Saimaa's 164,000 km at 1 m is 164
    million points, and sampling them in one go peaked at 16 GB)."""
    for path in paths:
        segments = path.segments
        if not segments:
            continue
        reach = np.cumsum([s.length_m for s in segments]) / spacing_m
        bounds = np.searchsorted(reach, np.arange(CHUNK_POINTS, reach[-1], CHUNK_POINTS))
        cuts = np.unique(np.r_[0, bounds + 1, len(segments)].clip(0, len(segments)))
        for i, (lo, hi) in enumerate(itertools.pairwise(cuts)):
            xy = sample_run(segments[lo:hi], spacing_m)[:, :2]
            yield xy if i == 0 else xy[1:]  # a chunk's first point is the last one's end


def min_shore_distance(lake: Polygon | MultiPolygon, xy: np.ndarray) -> float:
    """Closest approach of the points (n, 2) to the shoreline (indexed, not n x edges).

    The points within ``NEAR_SHORE_M`` of an edge are searched first: the index then prunes
    every point far out on the water, most of a path (on Lake Murray's outline, 3.6 s -> 0.8 s
    for 426,000 points). Only when none is that close are all searched without a bound.
    """
    rings = shapely.get_rings(shapely.get_parts(lake))
    coords, ring_index = shapely.get_coordinates(rings, return_index=True)
    same_ring = ring_index[1:] == ring_index[:-1]
    edges = shapely.linestrings(np.stack([coords[:-1][same_ring], coords[1:][same_ring]], axis=1))
    tree = shapely.STRtree(edges)
    points = shapely.points(xy)
    _, dist = tree.query_nearest(
        points, return_distance=True, all_matches=False, max_distance=NEAR_SHORE_M
    )
    if len(dist) == 0:
        _, dist = tree.query_nearest(points, return_distance=True, all_matches=False)
    return float(np.min(dist))
