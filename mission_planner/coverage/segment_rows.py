"""A path as a numeric array: one row per straight or arc, for compiled kernels.

Row layout (float64): ``is_arc, x, y, heading, amount, signed_radius``, where (x, y, heading)
is the piece's start pose, ``amount`` a straight's length or an arc's swept angle, and
``signed_radius`` an arc's radius times its turn (+1 left, -1 right; 0 for a straight). The
safety kernels read rows, and the fillet and Dubins kernels write them: Python segments are
built only for the transits a tour drives.
"""

from __future__ import annotations

import math

import numpy as np

from mission_planner.coverage.types import Arc, Kind, Pose, Segment, Straight

__all__ = ["row_end", "rows_length", "segment_rows", "segments_from_rows"]


def segment_rows(segments: tuple[Segment, ...]) -> np.ndarray:
    """(m, 6) rows of the segments."""
    rows = np.empty((len(segments), 6))
    for i, s in enumerate(segments):
        p = s.start
        if isinstance(s, Arc):
            rows[i] = (1.0, p.x_m, p.y_m, p.heading_rad, s.angle_rad, s.turn * s.radius_m)
        else:
            rows[i] = (0.0, p.x_m, p.y_m, p.heading_rad, s.length_m, 0.0)
    return rows


def segments_from_rows(rows: np.ndarray, kind: Kind) -> tuple[Segment, ...]:
    """The segments of (m, 6) rows, tagged ``kind``."""
    out: list[Segment] = []
    for is_arc, x, y, h, amount, signed_r in np.asarray(rows).reshape(-1, 6).tolist():
        start = Pose(x, y, h)
        if is_arc:
            out.append(Arc(start, abs(signed_r), 1 if signed_r > 0 else -1, amount, kind))
        else:
            out.append(Straight(start, amount, kind))
    return tuple(out)


def rows_length(rows: np.ndarray) -> float:
    """Length of the path (metres): straights' lengths, arcs' radius x angle."""
    rows = np.asarray(rows).reshape(-1, 6)
    return float(np.sum(np.where(rows[:, 0] > 0, rows[:, 4] * np.abs(rows[:, 5]), rows[:, 4])))


def row_end(row: np.ndarray) -> np.ndarray:
    """The pose (x, y, heading) where a row's piece ends (as ``Straight.end``/``Arc.end``)."""
    is_arc, x, y, h, amount, signed_r = (float(v) for v in row)
    if not is_arc:
        return np.array([x + amount * math.cos(h), y + amount * math.sin(h), h])
    d, r = (1.0 if signed_r > 0 else -1.0), abs(signed_r)
    cx, cy = x - d * r * math.sin(h), y + d * r * math.cos(h)
    phi = h + d * amount
    return np.array([cx + d * r * math.sin(phi), cy - d * r * math.cos(phi), phi])
