"""Independent checks of a plan: what the path really covers, measured on the original outline."""

from __future__ import annotations

import shapely
from shapely.geometry import MultiLineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.coverage.types import COVERAGE, Arc, Kind, Path, sample_segment

__all__ = ["coverage_fraction", "covered_region", "path_lines"]


def path_lines(
    path: Path, kind: Kind | None = COVERAGE, arc_step_m: float = 0.5
) -> MultiLineString:
    """The path's segments of ``kind`` (all if None) as polylines; arcs sampled every arc_step_m."""
    lines = []
    for seg in path.segments:
        if kind is not None and seg.kind != kind:
            continue
        pts = (
            sample_segment(seg, arc_step_m)
            if isinstance(seg, Arc)
            else seg.pose_at([0.0, seg.length_m])
        )
        lines.append(pts[:, :2])
    return MultiLineString(lines)


def covered_region(path: Path, swath_width_m: float) -> BaseGeometry:
    """Points within half a swath of the coverage parts (a polygonal under-estimate of the disc)."""
    return shapely.buffer(path_lines(path, COVERAGE), swath_width_m / 2.0, quad_segs=16)


def coverage_fraction(
    lake: MultiPolygon | Polygon, path: Path, swath_width_m: float
) -> tuple[float, BaseGeometry]:
    """area(lake ∩ covered) / area(lake), and the uncovered part of the lake."""
    covered = covered_region(path, swath_width_m)
    missed = shapely.difference(lake, covered)
    return 1.0 - float(missed.area) / float(lake.area), missed
