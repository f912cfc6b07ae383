"""Polylines made drivable: every corner rounded by an arc of the vehicle's turning radius.

A corner turning by ``delta`` needs ``r * tan(|delta| / 2)`` of straight on each side for its
fillet. Where two neighbouring fillets do not fit on the edge between them, the edge is merged
into the corner its neighbours make (or, failing that, a corner is cut) and the test repeats:
the result follows the polyline with every remaining corner rounded.
The pieces are chained pose to pose, so the result joins exactly in position and heading.

Compiled (numba, cached on disk): a routed transit is filleted for every landing tried, and
in Python, with a Pose and a Segment per piece, it was 1 ms a route and the largest share of
Lake Murray's routing (issue 19's profile). :func:`fillet_rows` gives the pieces as rows
(:mod:`mission_planner.coverage.segment_rows`); :func:`fillet_polyline` as segments.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mission_planner.coverage.segment_rows import segments_from_rows
from mission_planner.coverage.types import Kind, Segment

__all__ = ["fillet_polyline", "fillet_rows"]

# Points closer than this are one point (metres).
_SAME_M = 1e-6
# Corners that turn less than this are straight on (radians).
_STRAIGHT_RAD = 1e-9


def fillet_polyline(
    points: np.ndarray, radius_m: float, kind: Kind, *, closed: bool = False
) -> tuple[Segment, ...]:
    """Straights and radius-``radius_m`` arcs along the polyline (its tight corners cut).

    An open line starts at its first point heading along its first edge and ends at its last
    point. A closed ring starts and ends at the middle of its longest edge.
    """
    return segments_from_rows(fillet_rows(points, radius_m, closed=closed), kind)


def fillet_rows(points: np.ndarray, radius_m: float, *, closed: bool = False) -> np.ndarray:
    """:func:`fillet_polyline` as (m, 6) rows."""
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    return _fillet(pts, float(radius_m), bool(closed))


@njit(cache=True)
def _delete(pts, k):  # pragma: no cover - compiled
    out = np.empty((len(pts) - 1, 2))
    out[:k] = pts[:k]
    out[k:] = pts[k + 1 :]
    return out


@njit(cache=True)
def _dedupe(points, closed):  # pragma: no cover - compiled
    n = len(points)
    keep = np.ones(n, dtype=np.bool_)
    for i in range(1, n):
        step = math.hypot(points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1])
        keep[i] = step > _SAME_M
    pts = points[keep]
    if (
        closed
        and len(pts) > 1
        and math.hypot(pts[-1, 0] - pts[0, 0], pts[-1, 1] - pts[0, 1]) <= _SAME_M
    ):
        pts = pts[:-1]
    return pts


@njit(cache=True)
def _turn_angles(pts, closed):  # pragma: no cover - compiled
    """Signed turn at every vertex (radians, + is left); 0 at the two ends of an open line."""
    n = len(pts)
    m = n if closed else n - 1
    heading = np.empty(m)
    for i in range(m):
        j = (i + 1) % n
        heading[i] = np.arctan2(pts[j, 1] - pts[i, 1], pts[j, 0] - pts[i, 0])
    turn = np.zeros(n)
    for i in range(n):
        if closed:
            turn[i] = heading[i] - heading[(i - 1) % n]
        elif 0 < i < n - 1:
            turn[i] = heading[i] - heading[i - 1]
        else:
            continue
        turn[i] = (turn[i] + math.pi) % (2 * math.pi) - math.pi
    return turn


@njit(cache=True)
def _meeting_point(a0, a1, b0, b1):  # pragma: no cover - compiled
    """Where the line a0-a1 (extended beyond a1) meets b0-b1 (extended before b0): x, y and
    whether they meet at all."""
    dax, day = a1[0] - a0[0], a1[1] - a0[1]
    dbx, dby = b1[0] - b0[0], b1[1] - b0[1]
    denom = dax * dby - day * dbx
    if abs(denom) < 1e-12 * max(math.hypot(dax, day) * math.hypot(dbx, dby), 1e-300):
        return 0.0, 0.0, False
    t = ((b0[0] - a0[0]) * dby - (b0[1] - a0[1]) * dbx) / denom
    return a0[0] + t * dax, a0[1] + t * day, True


@njit(cache=True)
def _fix_short_edge(pts, i, need, closed):  # pragma: no cover - compiled
    """Merge edge i (vertices i, i+1) into the meeting point of its neighbours, or cut a corner."""
    n = len(pts)
    j = (i + 1) % n
    has_neighbours = (closed and n >= 4) or (not closed and i >= 1 and j <= n - 2)
    if has_neighbours:
        x, y, found = _meeting_point(pts[(i - 1) % n], pts[i], pts[j], pts[(j + 1) % n])
        span = math.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1])
        mx, my = (pts[i, 0] + pts[j, 0]) / 2, (pts[i, 1] + pts[j, 1]) / 2
        if found and math.hypot(x - mx, y - my) <= 2 * span:
            out = pts.copy()
            out[i, 0], out[i, 1] = x, y
            return _delete(out, j)
    drop = j if need[j] >= need[i] else i
    if not closed and (drop == 0 or drop == n - 1):
        drop = i if drop == j else j
    if not closed and (drop == 0 or drop == n - 1):
        if n > 2:
            return _delete(pts, 1)
        out = np.empty((2, 2))
        out[0, 0], out[0, 1], out[1, 0], out[1, 1] = pts[0, 0], pts[0, 1], pts[-1, 0], pts[-1, 1]
        return out
    return _delete(pts, drop)


@njit(cache=True)
def _drivable_corners(points, radius_m, closed):  # pragma: no cover - compiled
    """The polyline's vertices with the corners too tight for their fillets merged or cut.

    An edge too short for the fillets at both its ends is replaced by the point where its two
    neighbouring edges meet (a rounded corner, simplified to a few vertices, becomes the sharp
    corner it rounds, and the fillet rounds it again, without tilting the edges beside it).
    Where they meet far away (nearly parallel edges), the sharper corner is cut instead.
    """
    pts = _dedupe(points, closed)
    while len(pts) >= (3 if closed else 2):
        n = len(pts)
        turn = _turn_angles(pts, closed)
        need = np.empty(n)
        for i in range(n):
            need[i] = radius_m * math.tan(abs(turn[i]) / 2)
        m = n if closed else n - 1
        best, best_len = -1, np.inf
        for i in range(m):
            j = (i + 1) % n
            length = math.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1])
            if need[i] + need[j] > length * (1 + 1e-9) and length < best_len:
                best, best_len = i, length
        if best < 0:
            return pts
        pts = _fix_short_edge(pts, best, need, closed)
    return pts


@njit(cache=True)
def _fillet(points, radius_m, closed):  # pragma: no cover - compiled
    pts = _drivable_corners(points, radius_m, closed)
    if closed:
        n = len(pts)
        if n < 3:
            return np.empty((0, 6))
        first, longest = 0, -1.0
        for i in range(n):
            j = (i + 1) % n
            length = math.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1])
            if length > longest:
                first, longest = i, length
        ring = np.empty((n + 2, 2))
        for k in range(n):
            src = (first + 1 + k) % n
            ring[k + 1, 0], ring[k + 1, 1] = pts[src, 0], pts[src, 1]
        nxt = (first + 1) % n
        for c in range(2):
            ring[0, c] = (pts[first, c] + pts[nxt, c]) / 2
            ring[n + 1, c] = ring[0, c]
        pts = ring
    n = len(pts)
    if n < 2:
        return np.empty((0, 6))
    turn = _turn_angles(pts, False)
    rows = np.empty((2 * n, 6))
    m = 0
    x, y = pts[0, 0], pts[0, 1]
    h = np.arctan2(pts[1, 1] - pts[0, 1], pts[1, 0] - pts[0, 0])
    for i in range(1, n):
        if i < n - 1:
            delta = turn[i]
            along = (pts[i, 0] - x) * math.cos(h) + (pts[i, 1] - y) * math.sin(h)
            along -= radius_m * math.tan(abs(delta) / 2)
        else:
            delta = 0.0
            along = (pts[i, 0] - x) * math.cos(h) + (pts[i, 1] - y) * math.sin(h)
        if along > _SAME_M:
            rows[m, 0], rows[m, 1], rows[m, 2], rows[m, 3] = 0.0, x, y, h
            rows[m, 4], rows[m, 5] = along, 0.0
            x, y = x + along * math.cos(h), y + along * math.sin(h)
            m += 1
        if i < n - 1 and abs(delta) > _STRAIGHT_RAD:
            d = 1.0 if delta > 0 else -1.0
            rows[m, 0], rows[m, 1], rows[m, 2], rows[m, 3] = 1.0, x, y, h
            rows[m, 4], rows[m, 5] = abs(delta), d * radius_m
            cx, cy = x - d * radius_m * math.sin(h), y + d * radius_m * math.cos(h)
            h = h + d * abs(delta)
            x, y = cx + d * radius_m * math.sin(h), cy - d * radius_m * math.cos(h)
            m += 1
    return rows[:m].copy()
