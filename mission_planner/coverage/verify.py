"""Independent checks of a plan: what the path really covers, measured on the original outline."""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.coverage.types import (
    COVERAGE,
    Kind,
    Pass,
    Path,
    Segment,
    sample_runs,
)

__all__ = [
    "COVER_QUAD_SEGS",
    "buffer_lines",
    "coverage_fraction",
    "covered_region",
    "lines_coverage",
    "lines_covered",
    "pass_lines",
    "path_lines",
]

#: Segments per quarter circle of the half-swath buffer: one polygonal approximation for every
#: coverage check (plan, trim, missions), so their figures agree.
COVER_QUAD_SEGS = 16
#: Arcs are sampled this often for every coverage check (metres): chords within 4 mm of an
#: 8 m turn.
ARC_STEP_M = 0.5
#: Below this many lines per thread, one thread buffers them all.
_LINES_PER_THREAD = 500


def path_lines(
    path: Path, kind: Kind | None = COVERAGE, arc_step_m: float = ARC_STEP_M
) -> MultiLineString:
    """The path's runs of ``kind`` (all if None) as polylines; arcs sampled every arc_step_m.

    One polyline per run of consecutive segments, not per segment: a shoreline pass is
    hundreds of arcs, and buffering (then merging) each one alone costs minutes on a big lake.
    """
    runs = [
        segs
        for run_kind, segs in (path.runs() if kind is not None else [(None, path.segments)])
        if segs and (kind is None or run_kind == kind)
    ]
    lines = _polylines(runs, arc_step_m)
    return shapely.multilinestrings(lines) if len(lines) else MultiLineString()


def _polylines(runs: Sequence[Sequence[Segment]], arc_step_m: float) -> np.ndarray:
    """One polyline per run (none empty; arcs sampled every ``arc_step_m``), all sampled in
    one pass (the mission checks read every pass of a campaign this way)."""
    if not runs:
        return np.empty(0, dtype=object)
    poses, run = sample_runs(runs, arc_step_m, straights_whole=True)
    return shapely.linestrings(poses[:, :2], indices=run)


def pass_lines(passes: Sequence[Pass]) -> list[LineString]:
    """The ground each pass drives, one polyline per pass (curved ones sampled as above).

    Passes are separate lines until a tour joins them: one path of all of them would be one
    run, drawn through every gap.
    """
    out: list[LineString] = [LineString([p.a, p.b]) for p in passes]
    curved = [k for k, p in enumerate(passes) if p.route is not None]
    lines = _polylines([passes[k].segments(False) for k in curved], ARC_STEP_M)
    for k, line in zip(curved, lines, strict=True):
        out[k] = line
    return out


def buffer_lines(
    lines: BaseGeometry | Sequence[BaseGeometry], distance_m: float, quad_segs: int
) -> BaseGeometry:
    """Points within ``distance_m`` of any of the lines: each line buffered alone, then one
    cascaded union, in spatial slices on a thread per CPU (GEOS releases the GIL).

    The same region as buffering the whole multi-line at once, about ten times sooner: GEOS
    buffers a multi-geometry by noding every offset curve against every other (the boat's
    5,804 passes on Lake Murray, 216,000 vertices: 21.4 s at once, 2.4 s this way, and 2
    threads take a coverage check there from 4.8 to 3.0 s).
    """
    parts = shapely.get_parts(lines) if isinstance(lines, BaseGeometry) else np.asarray(lines)
    if len(parts) == 0:
        return Polygon()
    workers = min(os.cpu_count() or 1, len(parts) // _LINES_PER_THREAD)
    if workers <= 1:
        return _buffered_union(parts, distance_m, quad_segs)
    order = np.argsort(shapely.get_x(shapely.centroid(parts)), kind="stable")
    slices = np.array_split(parts[order], workers)
    with ThreadPoolExecutor(workers) as pool:
        pieces = list(pool.map(lambda p: _buffered_union(p, distance_m, quad_segs), slices))
    return shapely.union_all(pieces)


def _buffered_union(parts: np.ndarray, distance_m: float, quad_segs: int) -> BaseGeometry:
    return shapely.union_all(shapely.buffer(parts, distance_m, quad_segs=quad_segs))


def lines_covered(lines: BaseGeometry, swath_width_m: float) -> BaseGeometry:
    """Points within half a swath of ``lines`` (a polygonal under-estimate of the disc)."""
    return buffer_lines(lines, swath_width_m / 2.0, COVER_QUAD_SEGS)


def covered_region(path: Path, swath_width_m: float) -> BaseGeometry:
    """Points within half a swath of the coverage parts of ``path``."""
    return lines_covered(path_lines(path, COVERAGE), swath_width_m)


def coverage_fraction(
    lake: MultiPolygon | Polygon, path: Path, swath_width_m: float
) -> tuple[float, BaseGeometry]:
    """area(lake ∩ covered) / area(lake), and the uncovered part of the lake."""
    return lines_coverage(lake, path_lines(path, COVERAGE), swath_width_m)


def lines_coverage(
    lake: MultiPolygon | Polygon, lines: BaseGeometry, swath_width_m: float
) -> tuple[float, BaseGeometry]:
    """:func:`coverage_fraction` of lines that are not one path (e.g. passes before a tour)."""
    missed = shapely.difference(lake, lines_covered(lines, swath_width_m))
    return 1.0 - float(missed.area) / float(lake.area), missed
