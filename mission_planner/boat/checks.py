"""The figures printed with every boat plan, computed from the path and the lake alone.

Nothing here trusts the planner: the path is sampled every metre and each sample is tested
against safe water (the lake less the shore margin), the samples of a straight whose whole
line is inside by that one exact test, and measured to the real shoreline.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.boat.water import Water
from mission_planner.coverage.types import Path, Segment, Straight, sample_run_indexed

__all__ = ["BoatChecks", "boat_checks", "inside_share", "map_samples", "min_shore_distance"]

#: Samples along the path for the inside-safe-water test (metres).
INSIDE_SPACING_M = 1.0
#: Samples for the distance to shore (metres): the distance changes by at most this between two.
DISTANCE_SPACING_M = 5.0
#: The closest approach is searched first among the samples this near the shore (metres).
NEAR_SHORE_M = 50.0
#: Segments a quarter circle of the shrunk-water buffers (a stretch makes up for the chords).
_DEEP_QUAD_SEGS = 8
#: Before any other, the samples within this much past the shore margin are searched: a boat's
#: path keeps the margin, so its closest approach is nearly always among them (metres).
_BAND_PAST_MARGIN_M = 1.0
#: Points sampled and tested at a time (per thread).
CHUNK_POINTS = 2_000_000

T = TypeVar("T")


@dataclass(frozen=True)
class BoatChecks:
    """Independent safety and coverage figures of a boat plan."""

    inside_safe_fraction: float
    first_outside_xy: tuple[float, float] | None
    min_shore_distance_m: float
    reachable_coverage: float
    unreachable_area_m2: float


def boat_checks(
    water: Water, paths: tuple[Path, ...], missed: Callable[[], BaseGeometry]
) -> BoatChecks:
    """Share of path samples in safe water, closest approach to shore, reachable coverage.

    ``missed()`` is the part of the lake the plan's verification found uncovered, asked for
    after the path's own checks (so the caller can compute it meanwhile, on another thread).
    """
    inside, first = inside_share(water, paths)
    closest = _closest_approach(water, paths)
    reachable = water.reachable_lake
    missed_here = shapely.intersection(missed(), reachable).area
    return BoatChecks(
        inside_safe_fraction=inside,
        first_outside_xy=first,
        min_shore_distance_m=float(closest),
        reachable_coverage=1.0 - missed_here / reachable.area if reachable.area > 0 else 0.0,
        unreachable_area_m2=float(sum(u.area_m2 for u in water.unreachable)),
    )


def inside_share(water: Water, paths: tuple[Path, ...]) -> tuple[float, tuple[float, float] | None]:
    """Share of the paths' 1 m samples inside the water's limit, and the first sample outside."""

    # tested here, not in the threads: GEOS builds a prepared geometry's index on first use,
    # and two threads doing so at once crash the process
    whole = [_straights_inside(water, p.segments) for p in paths]

    def count(
        xy: np.ndarray, path: int, on: np.ndarray
    ) -> tuple[int, int, tuple[float, float] | None]:
        ok = whole[path][on]  # every sample of such a straight is inside
        rest = np.flatnonzero(~ok)
        ok[rest] = water.inside(xy[rest])
        outside = np.flatnonzero(~ok)
        first = (float(xy[outside[0], 0]), float(xy[outside[0], 1])) if len(outside) else None
        return int(ok.sum()), len(ok), first

    counts = _map_chunks(count, paths, INSIDE_SPACING_M)
    inside, total = sum(c[0] for c in counts), sum(c[1] for c in counts)
    first = next((c[2] for c in counts if c[2] is not None), None)
    return inside / total if total else 1.0, first


def map_samples(
    fn: Callable[[np.ndarray], T], paths: tuple[Path, ...], spacing_m: float
) -> list[T]:
    """``fn`` of the paths' points every ``spacing_m`` (as ``Path.sample``), chunk by chunk
    in path order, on a thread per CPU (numpy's sampling and shapely's tests release the GIL:
    2x on 2 cores). Chunks of about ``CHUNK_POINTS`` keep memory bounded on any survey
    (Saimaa's 164,000 km at 1 m is 164 million points: in one go, 16 GB)."""
    return _map_chunks(lambda xy, _path, _on: fn(xy), paths, spacing_m)


def _map_chunks(
    fn: Callable[[np.ndarray, int, np.ndarray], T], paths: tuple[Path, ...], spacing_m: float
) -> list[T]:
    """:func:`map_samples` with, per chunk, its path's index and, per point, the index in
    that path of the segment it is on."""
    chunks = []
    for k, path in enumerate(paths):
        segments = path.segments
        if not segments:
            continue
        reach = np.cumsum([s.length_m for s in segments]) / spacing_m
        bounds = np.searchsorted(reach, np.arange(CHUNK_POINTS, reach[-1], CHUNK_POINTS))
        cuts = np.unique(np.r_[0, bounds + 1, len(segments)].clip(0, len(segments)))
        # a later chunk's first point is the end of the chunk before
        chunks += [(k, lo, hi, i > 0) for i, (lo, hi) in enumerate(itertools.pairwise(cuts))]

    def run(chunk: tuple[int, int, int, bool]) -> T:
        k, lo, hi, later = chunk
        poses, on = sample_run_indexed(paths[k].segments[lo:hi], spacing_m)
        skip = 1 if later else 0
        return fn(poses[skip:, :2], k, lo + on[skip:])

    with ThreadPoolExecutor(min(os.cpu_count() or 1, max(len(chunks), 1))) as pool:
        return list(pool.map(run, chunks))


def _straights_inside(water: Water, segments: tuple[Segment, ...]) -> np.ndarray:
    """Per segment: a straight whose whole line lies in the interior of safe water (one
    prepared test instead of one a metre); arcs are False, to be tested point by point."""
    inside = np.zeros(len(segments), dtype=bool)
    straight = [k for k, seg in enumerate(segments) if isinstance(seg, Straight)]
    if straight:
        x, y, h, length = np.array(
            [
                (seg.start.x_m, seg.start.y_m, seg.start.heading_rad, seg.length_m)
                for seg in (segments[k] for k in straight)
            ]
        ).T
        ends = np.stack(
            [
                np.column_stack([x, y]),
                np.column_stack([x + length * np.cos(h), y + length * np.sin(h)]),
            ],
            axis=1,
        )
        inside[straight] = shapely.contains_properly(water.safe, shapely.linestrings(ends))
    return inside


def min_shore_distance(lake: Polygon | MultiPolygon, xy: np.ndarray) -> float:
    """Closest approach of the points (n, 2) to the shoreline (indexed, not n x edges)."""
    return _nearest(_shore_edges(lake), xy)


def _shore_edges(lake: Polygon | MultiPolygon) -> shapely.STRtree:
    """The lake's boundary edges, indexed."""
    rings = shapely.get_rings(shapely.get_parts(lake))
    coords, ring_index = shapely.get_coordinates(rings, return_index=True)
    same_ring = ring_index[1:] == ring_index[:-1]
    edges = shapely.linestrings(np.stack([coords[:-1][same_ring], coords[1:][same_ring]], axis=1))
    return shapely.STRtree(edges)


def _closest_approach(water: Water, paths: tuple[Path, ...]) -> float:
    """The paths' closest approach to the shore, from their samples every
    ``DISTANCE_SPACING_M``: first among the samples within the shore margin plus
    ``_BAND_PAST_MARGIN_M`` of the shore (every other sample is farther, so one found there
    is the answer: Lake Murray's 5.15 m in 1.6-2.0 s instead of 5.4-6.1 s, Hartwell's 5.04 m
    in 1.8-2.6 s instead of 7.9-8.0 s, alternated in one process on a loaded machine); only
    when none is that close, all of them (:func:`_nearest`)."""
    shore = _shore_edges(water.lake)
    band = water.shore_margin_m + _BAND_PAST_MARGIN_M
    beyond = _water_beyond(water.lake, band)

    closest = min(
        map_samples(
            lambda xy: _nearest_within(shore, xy, beyond, 2 * band), paths, DISTANCE_SPACING_M
        ),
        default=np.inf,
    )
    if closest <= band:
        return closest
    deep = _deep_water(water.lake)
    return min(
        map_samples(lambda xy: _nearest(shore, xy, deep), paths, DISTANCE_SPACING_M),
        default=np.inf,
    )


def _water_beyond(lake: Polygon | MultiPolygon, distance_m: float) -> BaseGeometry:
    """Water at least ``distance_m`` from every shore, prepared (and used once here: the
    sample threads then share its index). The buffer's arcs are chords between points on the
    true offset, so they cut into it: the distance is stretched to make up for them."""
    stretched = distance_m / np.cos(np.pi / (4 * _DEEP_QUAD_SEGS)) + 1e-3
    beyond = lake.buffer(-stretched, _DEEP_QUAD_SEGS)
    shapely.prepare(beyond)
    shapely.contains_xy(beyond, 0.0, 0.0)
    return beyond


def _deep_water(lake: Polygon | MultiPolygon) -> BaseGeometry:
    """Water farther than ``NEAR_SHORE_M`` from every shore (see :func:`_water_beyond`)."""
    return _water_beyond(lake, NEAR_SHORE_M)


def _nearest(tree: shapely.STRtree, xy: np.ndarray, deep: BaseGeometry | None = None) -> float:
    """Closest approach of the points (n, 2) to the indexed edges.

    The points within ``NEAR_SHORE_M`` of an edge are searched first: the index then prunes
    every point far out on the water, most of a path (on Lake Murray's outline, 3.6 s -> 0.8 s
    for 426,000 points), and points in ``deep`` water (:func:`_deep_water`) are not searched
    at all. Only when none is that close are all searched without a bound.
    """
    if len(xy) == 0:
        return np.inf
    near = _nearest_within(tree, xy, deep, NEAR_SHORE_M)
    if near < np.inf:
        return near
    _, dist = tree.query_nearest(shapely.points(xy), return_distance=True, all_matches=False)
    return float(np.min(dist))


def _nearest_within(
    tree: shapely.STRtree, xy: np.ndarray, skip: BaseGeometry | None, max_distance_m: float
) -> float:
    """Closest approach of the points (n, 2) outside ``skip`` that lie within
    ``max_distance_m`` of an indexed edge; inf if none does."""
    near = xy if skip is None else xy[~shapely.contains_xy(skip, xy[:, 0], xy[:, 1])]
    if len(near) == 0:
        return np.inf
    _, dist = tree.query_nearest(
        shapely.points(near), return_distance=True, all_matches=False, max_distance=max_distance_m
    )
    return float(np.min(dist)) if len(dist) else np.inf
