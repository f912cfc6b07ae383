"""Boat plans that never leave the water (issue: shore margin, turns, shoreline, transits).

``layout_boat`` replaces the plane's "decompose the whole lake" step: it shrinks the lake by
the shore margin (:mod:`.water`), lays straight passes in the water left once a shoreline band
is taken off (so every turn at a pass end fits), covers that band with shoreline passes
(:mod:`.shoreline`), and gives the solver a transit model (:mod:`.transits`) that prices each
transit the tour uses as a path that stays in the water. :mod:`.checks` measures the result.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.boat.checks import BoatChecks, boat_checks
from mission_planner.boat.shoreline import (
    inner_region,
    pocket_offsets,
    pocket_passes,
    pocket_rings,
    ring_count,
    shoreline_passes,
)
from mission_planner.boat.transits import CHECK_SPACING_M, WaterTransits
from mission_planner.boat.water import UnreachableWater, Water, make_water
from mission_planner.coverage.decomposition import MonotoneCell, decompose
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.types import Pass, sample_runs
from mission_planner.coverage.verify import buffer_lines, pass_lines
from mission_planner.defaults import DEFAULT_SHORE_MARGIN_M

__all__ = [
    "DEFAULT_SHORE_MARGIN_M",
    "BoatChecks",
    "BoatLayout",
    "UnreachableWater",
    "Water",
    "WaterTransits",
    "boat_checks",
    "layout_boat",
]

# Inner-region outline tolerance, as a fraction of the swath (far below the footprint).
_SIMPLIFY_SWATHS = 0.01
_QUAD_SEGS = 8


@dataclass(frozen=True)
class BoatLayout:
    """The boat's water, its cells and passes (straight ones first, then shoreline ones), and
    the transit model that prices the ways between them."""

    water: Water = field(repr=False)
    cells: list[MonotoneCell] = field(repr=False)
    passes: list[Pass] = field(repr=False)
    straight_passes: int
    rings: int
    transits: WaterTransits = field(repr=False)
    #: the straight passes' direction (radians CCW from east)
    sweep_angle_rad: float


def layout_boat(
    lake: Polygon | MultiPolygon,
    swath_width_m: float,
    turn_radius_m: float,
    sweep_angle_rad: float | Callable[[], float],
    shore_margin_m: float,
    launch_xy: tuple[float, float] | None,
) -> BoatLayout:
    """Water, straight passes, shoreline passes and transits of a boat plan (all in metres).

    Every step after the water needs only the water, and GEOS (like the numba kernels)
    releases the GIL, so the steps run on threads, the longest chain first (GEOS is called
    through shapely's functions here, ``shapely.intersection(a, b)`` not ``a.intersection(b)``:
    shapely 2.2 gives a geometry's methods a scalar path that keeps the GIL): the reachable
    lake (which the pocket passes wait for); the shoreline rings and the pockets' rings; the
    transits' navigation mesh. The straight passes, then the strips everything covers, are
    the main thread's. Only the straight passes need the sweep angle: given as a function
    (the planner's estimate from the lake), it is chosen on a thread of its own beside the
    water. The water left out is only reported: the planner has it built while the tour is
    solved (``Water.unreachable``).
    The curved passes are numbered from 0 here and renumbered once checked
    (``_inside_safe_water``).
    """
    rings = ring_count(swath_width_m, turn_radius_m, shore_margin_m)
    with ThreadPoolExecutor(3) as pool:
        angle_job = pool.submit(sweep_angle_rad) if callable(sweep_angle_rad) else None
        water = make_water(lake, shore_margin_m, turn_radius_m, swath_width_m, launch_xy)
        reachable_job = pool.submit(lambda: water.reachable_lake)
        shore_job = pool.submit(
            shoreline_passes, water, swath_width_m, turn_radius_m, rings, shore_margin_m, 0
        )
        ring_jobs = [
            pool.submit(pocket_rings, water, offset, turn_radius_m)
            for offset in pocket_offsets(swath_width_m, turn_radius_m, shore_margin_m)
        ]
        transits_job = pool.submit(WaterTransits, water, turn_radius_m)
        inner = inner_region(water, swath_width_m, turn_radius_m, shore_margin_m)
        inner = shapely.simplify(inner, _SIMPLIFY_SWATHS * swath_width_m)
        parts = [g for g in shapely.get_parts(inner) if isinstance(g, Polygon) and g.area > 0]
        sweep = float(sweep_angle_rad) if angle_job is None else angle_job.result()
        cells = decompose(MultiPolygon(parts), sweep) if parts else []
        straight = make_passes(cells, swath_width_m) if cells else []
        shore = shore_job.result()
        covered = _strips(straight + shore, swath_width_m)
        pockets = pocket_passes(
            [job.result() for job in ring_jobs],
            reachable_job.result(),
            covered,
            swath_width_m,
            turn_radius_m,
            len(shore),
        )
        curved = _inside_safe_water(shore + pockets, water, len(straight))
        transits = transits_job.result()
    return BoatLayout(water, cells, straight + curved, len(straight), rings, transits, sweep)


def _inside_safe_water(passes: list[Pass], water: Water, first_index: int) -> list[Pass]:
    """The curved passes whose every metre lies in safe water, renumbered from ``first_index``.

    Corner merging in the fillets can push a ring a little outwards; a piece that then touches
    the margin is left out (its strip is small) rather than driven. The samples of a pass whose
    polyline through them lies in the interior of safe water are all inside (one prepared test
    a pass: 1.0-2.0 s -> 0.5-0.7 s for Lake Murray's 1,681); only the others are tested point
    by point.
    """
    if not passes:
        return []
    # every pass sampled in one vectorised pass (Hartwell's 2,676 shoreline passes: 0.5 s
    # one by one), one polyline each
    poses, owner = sample_runs([p.route for p in passes], CHECK_SPACING_M)
    xy = poses[:, :2]
    lines = shapely.linestrings(xy, indices=owner)
    whole = shapely.contains_properly(water.safe, lines)
    starts = np.searchsorted(owner, np.arange(len(passes) + 1))
    kept = [
        p
        for k, (p, inside) in enumerate(zip(passes, whole, strict=True))
        if inside or water.inside(xy[starts[k] : starts[k + 1]]).all()
    ]
    return [dataclasses.replace(p, index=first_index + i) for i, p in enumerate(kept)]


def _strips(passes: list[Pass], swath_width_m: float) -> Polygon | MultiPolygon:
    """What the passes cover (their centre lines buffered by half a swath)."""
    return buffer_lines(pass_lines(passes), swath_width_m / 2, _QUAD_SEGS)
