"""Exact "does this path touch the shore?" for transits: a grid of the water's edges, compiled.

Pricing a boat's transits asks, for every Dubins word and routed candidate, whether it stays in
safe water. Sampling every metre through shapely cost ~0.4 ms a candidate, a third of Lake
Murray's pricing (issue 19's profile). Here the boundary edges of the water are bucketed once
into a uniform grid; a path is safe when its first point is inside and none of its straights
or arcs meets an edge in the grid cells it passes (segment-segment and circle-segment
intersections, touching counted as meeting). That is exact where sampling could step over a
corner narrower than its spacing, so it is never less strict than the 1 m checks that verify
the finished plan.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numba import njit
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.coverage.dubins import word_rows
from mission_planner.coverage.segment_rows import segment_rows
from mission_planner.coverage.types import Segment

__all__ = ["ShoreIndex"]

#: Grid cells per side at most (memory: 4 bytes a cell for the bucket offsets).
_MAX_CELLS = 4_000_000
#: Smallest grid cell (metres): finer grids index more cells than they save tests.
_MIN_CELL_M = 10.0
#: Tolerance of the intersection tests, in the edges' parameter (touching counts as meeting).
_EPS = 1e-9


class ShoreIndex:
    """The edges of one polygon's boundary, bucketed in a grid, for exact crossing tests."""

    def __init__(self, water: Polygon | MultiPolygon) -> None:
        rings = shapely.get_rings(shapely.get_parts(water))
        coords, ring = shapely.get_coordinates(rings, return_index=True)
        same = ring[1:] == ring[:-1]
        edges = np.column_stack([coords[:-1][same], coords[1:][same]])
        self._edges = np.ascontiguousarray(edges)
        x0, y0 = coords.min(axis=0)
        x1, y1 = coords.max(axis=0)
        mean_edge = float(np.mean(np.hypot(edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1])))
        cell = max(_MIN_CELL_M, 2.0 * mean_edge, math.sqrt((x1 - x0) * (y1 - y0) / _MAX_CELLS))
        self._grid = np.array([x0, y0, cell])
        self._shape = (int((x1 - x0) // cell) + 1, int((y1 - y0) // cell) + 1)
        self._ptr, self._ids = _bucket(self._edges, self._grid, *self._shape)
        self._stamp = np.zeros(len(edges), dtype=np.int64)
        self._queries = np.zeros(1, dtype=np.int64)
        # what every kernel takes after its own arguments: the grid and its scratch
        self._index = (
            self._edges,
            self._grid,
            self._shape[0],
            self._shape[1],
            self._ptr,
            self._ids,
            self._stamp,
            self._queries,
        )

    def first_safe_words(
        self, words: np.ndarray, starts: np.ndarray, radius_m: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """For each pair, the shortest of its Dubins words (``words``: (n, 6, 3) from
        ``dubins_words``, from poses ``starts`` (n, 3)) that meets no edge, and its length
        (metres): word -1 and length inf where every word does. The words are tried shortest
        first, ties in ``WORDS`` order, as ``dubins_paths`` lists them. Whether the start
        itself is in the water is the caller's test (one per pair, not per word).

        Thread-safe, and without the GIL: the kernel gets scratch of its own (the other
        kernels share the index's and hold the GIL), so a part's transits are priced ahead
        on one thread while the tour of the part before is priced on another."""
        stamp, queries = np.zeros_like(self._stamp), np.zeros_like(self._queries)
        return _first_safe_words(
            np.ascontiguousarray(words, dtype=np.float64),
            np.ascontiguousarray(starts, dtype=np.float64),
            float(radius_m),
            *self._index[:-2],
            stamp,
            queries,
        )

    def lines_cross(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """For each straight line p[i] -> q[i] ((n, 2) each), whether it meets an edge."""
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        q = np.asarray(q, dtype=float).reshape(-1, 2)
        d = q - p
        rows = np.zeros((len(p), 1, 6))
        rows[:, 0, 1:3] = p
        rows[:, 0, 3] = np.arctan2(d[:, 1], d[:, 0])
        rows[:, 0, 4] = np.hypot(d[:, 0], d[:, 1])
        return _paths_cross(
            rows,
            *self._index,
        )

    def crosses(self, segments: tuple[Segment, ...]) -> bool:
        """Whether any straight or arc of the path meets an edge of the boundary."""
        return self.rows_cross(segment_rows(segments))

    def rows_cross(self, rows: np.ndarray) -> bool:
        """:meth:`crosses` of a path given as rows (see ``coverage.segment_rows``)."""
        return bool(
            _path_crosses(
                np.ascontiguousarray(rows, dtype=np.float64),
                *self._index,
            )
        )


@njit(cache=True)
def _cell_range(lo, hi, origin, cell, n):  # pragma: no cover - compiled
    a = math.floor((lo - origin) / cell)
    b = math.floor((hi - origin) / cell)
    return max(a, 0), min(b, n - 1)


@njit(cache=True)
def _edge_cells(e, grid, nx, ny):  # pragma: no cover - compiled
    """Column and row ranges of the cells an edge's bounding box overlaps."""
    ax, bx = _cell_range(min(e[0], e[2]), max(e[0], e[2]), grid[0], grid[2], nx)
    ay, by = _cell_range(min(e[1], e[3]), max(e[1], e[3]), grid[1], grid[2], ny)
    return ax, bx, ay, by


@njit(cache=True)
def _bucket(edges, grid, nx, ny):  # pragma: no cover - compiled
    """CSR buckets: the edges whose bounding box overlaps each grid cell (cell = ix * ny + iy)."""
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for e in range(len(edges)):
        ax, bx, ay, by = _edge_cells(edges[e], grid, nx, ny)
        for ix in range(ax, bx + 1):
            for iy in range(ay, by + 1):
                counts[ix * ny + iy + 1] += 1
    ptr = np.cumsum(counts)
    fill = ptr[:-1].copy()
    ids = np.empty(ptr[-1], dtype=np.int64)
    for e in range(len(edges)):
        ax, bx, ay, by = _edge_cells(edges[e], grid, nx, ny)
        for ix in range(ax, bx + 1):
            for iy in range(ay, by + 1):
                ids[fill[ix * ny + iy]] = e
                fill[ix * ny + iy] += 1
    return ptr, ids


@njit(cache=True)
def _meets_straight(e, px, py, qx, qy):  # pragma: no cover - compiled
    """Segment p-q meets edge e (touching or collinear overlap included)."""
    rx, ry = qx - px, qy - py
    sx, sy = e[2] - e[0], e[3] - e[1]
    wx, wy = e[0] - px, e[1] - py
    d = rx * sy - ry * sx
    scale = (abs(rx) + abs(ry)) * (abs(sx) + abs(sy))
    if abs(d) <= 1e-12 * scale:  # parallel: meets only if collinear and overlapping
        if abs(wx * ry - wy * rx) > 1e-9 * (abs(rx) + abs(ry)) * (1.0 + abs(wx) + abs(wy)):
            return False
        rr = rx * rx + ry * ry
        if rr == 0.0:
            return False
        t0 = (wx * rx + wy * ry) / rr
        t1 = ((e[2] - px) * rx + (e[3] - py) * ry) / rr
        return max(t0, t1) >= -_EPS and min(t0, t1) <= 1.0 + _EPS
    t = (wx * sy - wy * sx) / d
    u = (wx * ry - wy * rx) / d
    return -_EPS <= t <= 1.0 + _EPS and -_EPS <= u <= 1.0 + _EPS


@njit(cache=True)
def _meets_arc(e, cx, cy, r, start, sweep):  # pragma: no cover - compiled
    """The arc (centre, radius, start angle about the centre, signed sweep) meets edge e."""
    sx, sy = e[2] - e[0], e[3] - e[1]
    fx, fy = e[0] - cx, e[1] - cy
    a = sx * sx + sy * sy
    b = 2.0 * (fx * sx + fy * sy)
    c = fx * fx + fy * fy - r * r
    disc = b * b - 4.0 * a * c
    if a == 0.0 or disc < 0.0:
        return False
    root = math.sqrt(disc)
    for u in ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a)):
        if u < -_EPS or u > 1.0 + _EPS:
            continue
        if abs(sweep) >= 2.0 * math.pi:
            return True
        phi = math.atan2(fy + u * sy, fx + u * sx)
        along = (phi - start) if sweep >= 0 else (start - phi)
        along = along % (2.0 * math.pi)
        if along <= abs(sweep) + 1e-9 or along >= 2.0 * math.pi - 1e-9:
            return True
    return False


@njit(cache=True)
def _path_crosses(rows, edges, grid, nx, ny, ptr, ids, stamp, queries):  # pragma: no cover
    """Any row's straight or arc meets an edge bucketed in the cells it passes.

    ``stamp`` (one per edge) and ``queries`` (the count so far, one element) keep an edge that
    lies in several cells from being tested twice against one row, without clearing anything.
    """
    x0, y0, cell = grid[0], grid[1], grid[2]
    for k in range(len(rows)):
        queries[0] += 1
        query = queries[0]
        is_arc, px, py, h, length, signed_r = rows[k]
        if is_arc:
            r = abs(signed_r)
            turn = 1.0 if signed_r > 0 else -1.0
            cx, cy = px - turn * r * math.sin(h), py + turn * r * math.cos(h)
            start = math.atan2(py - cy, px - cx)
            sweep = turn * length
            ax, bx = _cell_range(cx - r, cx + r, x0, cell, nx)
            ay, by = _cell_range(cy - r, cy + r, y0, cell, ny)
            for ix in range(ax, bx + 1):
                for iy in range(ay, by + 1):
                    piece = (cx, cy, r, start, sweep)
                    if _cell_meets(ix * ny + iy, True, piece, edges, ptr, ids, stamp, query):
                        return True
            continue
        qx, qy = px + length * math.cos(h), py + length * math.sin(h)
        ax, bx = _cell_range(min(px, qx), max(px, qx), x0, cell, nx)
        for ix in range(ax, bx + 1):
            # the part of the straight inside this column of cells, and the rows it spans
            lo_x = max(min(px, qx), x0 + ix * cell)
            hi_x = min(max(px, qx), x0 + (ix + 1) * cell)
            if abs(qx - px) > 1e-12:
                ya = py + (lo_x - px) * (qy - py) / (qx - px)
                yb = py + (hi_x - px) * (qy - py) / (qx - px)
            else:
                ya, yb = py, qy
            ay, by = _cell_range(min(ya, yb) - 1e-9, max(ya, yb) + 1e-9, y0, cell, ny)
            for iy in range(ay, by + 1):
                piece = (px, py, qx, qy, 0.0)
                if _cell_meets(ix * ny + iy, False, piece, edges, ptr, ids, stamp, query):
                    return True
    return False


@njit(cache=True)
def _cell_meets(c, is_arc, piece, edges, ptr, ids, stamp, query):  # pragma: no cover
    """Whether the piece (an arc's centre, radius, start angle and sweep, or a straight's two
    ends) meets an edge of grid cell ``c`` not yet tested for this row."""
    for j in range(ptr[c], ptr[c + 1]):
        e = ids[j]
        if stamp[e] == query:
            continue
        stamp[e] = query
        if is_arc:
            if _meets_arc(edges[e], piece[0], piece[1], piece[2], piece[3], piece[4]):
                return True
        elif _meets_straight(edges[e], piece[0], piece[1], piece[2], piece[3]):
            return True
    return False


@njit(cache=True)
def _paths_cross(paths, edges, grid, nx, ny, ptr, ids, stamp, queries):  # pragma: no cover
    """:func:`_path_crosses` of each path (n, m, 6) of ``m`` rows."""
    out = np.empty(len(paths), dtype=np.bool_)
    for i in range(len(paths)):
        out[i] = _path_crosses(paths[i], edges, grid, nx, ny, ptr, ids, stamp, queries)
    return out


@njit(cache=True, nogil=True)
def _first_safe_words(  # pragma: no cover - compiled
    words, starts, r, edges, grid, nx, ny, ptr, ids, stamp, queries
):
    n = len(words)
    best = np.full(n, -1, dtype=np.int64)
    length = np.full(n, np.inf)
    rows = np.empty((3, 6))
    totals = np.empty(6)
    for i in range(n):
        for k in range(6):
            t, p, q = words[i, k, 0], words[i, k, 1], words[i, k, 2]
            totals[k] = r * (t + p + q) if math.isfinite(t) else np.inf
        for k in np.argsort(totals, kind="mergesort"):
            if not math.isfinite(totals[k]):
                break
            m = word_rows(words[i, k], k, starts[i, 0], starts[i, 1], starts[i, 2], r, rows)
            if not _path_crosses(rows[:m], edges, grid, nx, ny, ptr, ids, stamp, queries):
                best[i], length[i] = k, totals[k]
                break
    return best, length
