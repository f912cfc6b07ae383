"""The path as lon/lat GeoJSON: one LineString feature per run of coverage or transit."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mission_planner.coverage.types import Arc, Path, sample_segment
from mission_planner.geo import Area

__all__ = ["arc_step_for", "path_feature_collection", "run_polylines"]


def arc_step_for(radius_m: float, chord_error_m: float) -> float:
    """Longest step along an arc whose chord stays within ``chord_error_m`` of the circle."""
    if chord_error_m >= radius_m:
        return radius_m
    return 2.0 * math.sqrt(2.0 * radius_m * chord_error_m - chord_error_m**2)


def run_polylines(path: Path, chord_error_m: float = 0.1) -> list[tuple[str, np.ndarray, float]]:
    """(kind, (N, 2) metres polyline, length) for every run of same-kind segments."""
    out = []
    for kind, segments in path.runs():
        pieces = []
        for seg in segments:
            step = arc_step_for(seg.radius_m, chord_error_m) if isinstance(seg, Arc) else None
            pts = sample_segment(seg, step) if step else seg.pose_at([0.0, seg.length_m])
            pieces.append(pts[:, :2] if not pieces else pts[1:, :2])
        out.append((kind, np.concatenate(pieces), float(sum(s.length_m for s in segments))))
    return out


def path_feature_collection(
    paths: list[Path] | tuple[Path, ...], area: Area, chord_error_m: float = 0.1
) -> dict[str, Any]:
    """GeoJSON FeatureCollection (lon/lat, 8 decimals): every vehicle's coverage/transit runs."""
    features = []
    runs = [(v, run) for v, path in enumerate(paths) for run in run_polylines(path, chord_error_m)]
    for i, (vehicle, (kind, xy, length)) in enumerate(runs):
        lon, lat = area.to_lonlat(xy[:, 0], xy[:, 1])
        coords = np.round(np.column_stack([lon, lat]), 8).tolist()
        if len(coords) == 1:
            coords.append(coords[0])
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": coords},
                "properties": {
                    "kind": kind,
                    "length_m": round(length, 3),
                    "vehicle": vehicle + 1,
                    "order": i,
                },
            }
        )
    return {"type": "FeatureCollection", "features": features}
