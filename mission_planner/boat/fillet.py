"""Polylines made drivable: every corner rounded by an arc of the vehicle's turning radius.

A corner turning by ``delta`` needs ``r * tan(|delta| / 2)`` of straight on each side for its
fillet. Where two neighbouring fillets do not fit on the edge between them, the edge is merged
into the corner its neighbours make (or, failing that, a corner is cut) and the test repeats:
the result follows the polyline with every remaining corner rounded.
The pieces are chained pose to pose, so the result joins exactly in position and heading.
"""

from __future__ import annotations

import math

import numpy as np

from mission_planner.coverage.types import Arc, Kind, Pose, Segment, Straight

__all__ = ["drivable_corners", "fillet_polyline", "turn_angles"]

# Points closer than this are one point (metres).
_SAME_M = 1e-6
# Corners that turn less than this are straight on (radians).
_STRAIGHT_RAD = 1e-9


def _dedupe(points: np.ndarray, closed: bool) -> np.ndarray:
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > _SAME_M
    pts = pts[keep]
    if closed and len(pts) > 1 and math.hypot(*(pts[-1] - pts[0])) <= _SAME_M:
        pts = pts[:-1]
    return pts


def turn_angles(points: np.ndarray, closed: bool) -> np.ndarray:
    """Signed turn at every vertex (radians, + is left); 0 at the two ends of an open line."""
    edges = np.roll(points, -1, axis=0) - points if closed else np.diff(points, axis=0)
    heading = np.arctan2(edges[:, 1], edges[:, 0])
    if closed:
        turn = heading - np.roll(heading, 1)
    else:
        turn = np.concatenate([[0.0], heading[1:] - heading[:-1], [0.0]])
    return (turn + math.pi) % (2 * math.pi) - math.pi


def drivable_corners(points: np.ndarray, radius_m: float, closed: bool) -> np.ndarray:
    """The polyline's vertices with the corners too tight for their fillets merged or cut.

    An edge too short for the fillets at both its ends is replaced by the point where its two
    neighbouring edges meet (a rounded corner, simplified to a few vertices, becomes the sharp
    corner it rounds, and the fillet rounds it again, without tilting the edges beside it).
    Where they meet far away (nearly parallel edges), the sharper corner is cut instead.
    """
    pts = _dedupe(points, closed)
    while len(pts) >= (3 if closed else 2):
        turn = turn_angles(pts, closed)
        need = radius_m * np.tan(np.abs(turn) / 2)
        lengths = np.hypot(*np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0).T)
        nxt = np.roll(need, -1)[: len(lengths)]
        short = np.flatnonzero(need[: len(lengths)] + nxt > lengths * (1 + 1e-9))
        if len(short) == 0:
            return pts
        pts = _fix_short_edge(pts, int(short[np.argmin(lengths[short])]), need, closed)
    return pts


def _fix_short_edge(pts: np.ndarray, i: int, need: np.ndarray, closed: bool) -> np.ndarray:
    """Merge edge i (vertices i, i+1) into the meeting point of its neighbours, or cut a corner."""
    n = len(pts)
    j = (i + 1) % n
    has_neighbours = (closed and n >= 4) or (not closed and i >= 1 and j <= n - 2)
    if has_neighbours:
        meet = _meeting_point(pts[(i - 1) % n], pts[i], pts[j], pts[(j + 1) % n])
        span = np.hypot(*(pts[j] - pts[i]))
        if meet is not None and np.hypot(*(meet - (pts[i] + pts[j]) / 2)) <= 2 * span:
            out = pts.copy()
            out[i] = meet
            return np.delete(out, j, axis=0)
    ends = (0, n - 1)
    drop = j if need[j] >= need[i] else i
    if not closed and drop in ends:
        drop = i if drop == j else j
    if not closed and drop in ends:
        return np.delete(pts, 1, axis=0) if n > 2 else pts[[0, -1]]
    return np.delete(pts, drop, axis=0)


def _meeting_point(
    a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray
) -> np.ndarray | None:
    """Where the line a0-a1 (extended beyond a1) meets the line b0-b1 (extended before b0)."""
    da, db = a1 - a0, b1 - b0
    denom = da[0] * db[1] - da[1] * db[0]
    if abs(denom) < 1e-12 * max(np.hypot(*da) * np.hypot(*db), 1e-300):
        return None
    t = ((b0[0] - a0[0]) * db[1] - (b0[1] - a0[1]) * db[0]) / denom
    return a0 + t * da


def fillet_polyline(
    points: np.ndarray, radius_m: float, kind: Kind, *, closed: bool = False
) -> tuple[Segment, ...]:
    """Straights and radius-``radius_m`` arcs along the polyline (its tight corners cut).

    An open line starts at its first point heading along its first edge and ends at its last
    point. A closed ring starts and ends at the middle of its longest edge.
    """
    pts = drivable_corners(points, radius_m, closed)
    if closed:
        if len(pts) < 3:
            return ()
        lengths = np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T)
        first = int(np.argmax(lengths))
        pts = np.roll(pts, -first, axis=0)
        middle = (pts[0] + pts[1]) / 2
        pts = np.vstack([middle, pts[1:], pts[:1], middle])
    if len(pts) < 2:
        return ()
    turn = turn_angles(pts, closed=False)
    edges = np.diff(pts, axis=0)
    headings = np.arctan2(edges[:, 1], edges[:, 0])
    pose = Pose(float(pts[0, 0]), float(pts[0, 1]), float(headings[0]))
    segments: list[Segment] = []
    for i in range(1, len(pts) - 1):
        delta = float(turn[i])
        tangent = radius_m * math.tan(abs(delta) / 2)
        along = _along(pose, pts[i]) - tangent
        pose = _straight(segments, pose, along, kind)
        if abs(delta) > _STRAIGHT_RAD:
            arc = Arc(pose, radius_m, 1 if delta > 0 else -1, abs(delta), kind)
            segments.append(arc)
            pose = arc.end
    _straight(segments, pose, _along(pose, pts[-1]), kind)
    return tuple(segments)


def _along(pose: Pose, point: np.ndarray) -> float:
    """How far ahead of ``pose`` the point lies, along its heading."""
    h = pose.heading_rad
    return (point[0] - pose.x_m) * math.cos(h) + (point[1] - pose.y_m) * math.sin(h)


def _straight(segments: list[Segment], pose: Pose, length_m: float, kind: Kind) -> Pose:
    if length_m <= _SAME_M:
        return pose
    seg = Straight(pose, length_m, kind)
    segments.append(seg)
    return seg.end
