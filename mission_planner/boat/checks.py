"""The figures printed with every boat plan, computed from the path and the lake alone.

Nothing here trusts the planner: the path is sampled every metre and each sample is tested
against safe water (the lake less the shore margin) and measured to the real shoreline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.boat.water import Water
from mission_planner.coverage.types import Path

__all__ = ["BoatChecks", "boat_checks", "inside_share", "min_shore_distance"]

#: Samples along the path for the inside-safe-water test (metres).
INSIDE_SPACING_M = 1.0
#: Samples for the distance to shore (metres): the distance changes by at most this between two.
DISTANCE_SPACING_M = 5.0
#: The closest approach is searched first among the samples this near the shore (metres).
NEAR_SHORE_M = 50.0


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
    sparse = np.concatenate([line[:, :2] for p in paths for line in p.sample(DISTANCE_SPACING_M)])
    reachable = water.reachable_lake
    missed_here = shapely.intersection(missed, reachable).area
    return BoatChecks(
        inside_safe_fraction=inside,
        first_outside_xy=first,
        min_shore_distance_m=min_shore_distance(water.lake, sparse),
        reachable_coverage=1.0 - missed_here / reachable.area if reachable.area > 0 else 0.0,
        unreachable_area_m2=float(sum(u.area_m2 for u in water.unreachable)),
    )


def inside_share(water: Water, paths: tuple[Path, ...]) -> tuple[float, tuple[float, float] | None]:
    """Share of the paths' 1 m samples inside the water's limit, and the first sample outside."""
    dense = np.concatenate([line[:, :2] for p in paths for line in p.sample(INSIDE_SPACING_M)])
    inside = water.inside(dense)
    outside = np.flatnonzero(~inside)
    first = (
        None if len(outside) == 0 else (float(dense[outside[0], 0]), float(dense[outside[0], 1]))
    )
    return float(inside.mean()), first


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
