"""The navmesh's hot kernels, compiled: the triangle route (A*) and the funnel that pulls it taut.

``triangle_route`` finds the chain of triangles between two points (A* over the adjacency).
``taut_route(pred, src, dst, p, q, corners, neighbours)`` walks the route's predecessors from
``dst`` back to ``src``, takes the edge each pair of consecutive triangles shares as a portal
(left, right as seen travelling along the route) and runs the "simple stupid funnel" (Lee &
Preparata) through them: the shortest path inside that chain of triangles, bending only at
its corners. In Python, with a NumPy pair per point, it was 5 ms a transit and a third of a
boat plan's pricing (profile in issue 19's note); compiled it is a few microseconds.
``route_legs`` runs the funnel to many targets from one Dijkstra's predecessors and keeps only
what a campaign's ways need of each route (length, legs, last bearing): Lake Saimaa's 80
sites by ~100,000 pass ends were over 25 minutes as a Python loop of funnels. The kernels are
cached on disk (``cache=True``): the first run on a machine compiles them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["route_legs", "taut_route", "triangle_route"]

_EPS = 1e-9


def taut_route(
    pred: np.ndarray,
    src: int,
    dst: int,
    p: tuple[float, float],
    q: tuple[float, float],
    corners: np.ndarray,
    neighbours: np.ndarray,
) -> np.ndarray:
    """Polyline (k, 2) from ``p`` in triangle ``src`` to ``q`` in triangle ``dst``.

    ``pred`` are Dijkstra's predecessors from ``src`` (reaching ``dst``); ``corners`` (T, 3, 2)
    the triangles; ``neighbours`` (T, 3) the triangle across edge k (corners k and k + 1),
    or -1 on the boundary.
    """
    return _taut_route(
        np.asarray(pred, dtype=np.int64),
        src,
        dst,
        float(p[0]),
        float(p[1]),
        float(q[0]),
        float(q[1]),
        corners,
        neighbours,
    )


@njit(cache=True, nogil=True)
def _taut_route(pred, src, dst, px, py, qx, qy, corners, neighbours):  # pragma: no cover
    n = 1
    t = dst
    while t != src:
        t = pred[t]
        n += 1
    chain = np.empty(n, np.int64)
    t = dst
    for i in range(n - 1, -1, -1):
        chain[i] = t
        if i:
            t = pred[t]
    # gates: the start, one portal per pair of triangles (left, right), the end
    g = n + 1
    left = np.empty((g, 2))
    right = np.empty((g, 2))
    left[0, 0] = right[0, 0] = px
    left[0, 1] = right[0, 1] = py
    for i in range(n - 1):
        a, b = chain[i], chain[i + 1]
        k = 0
        while neighbours[a, k] != b:
            k += 1
        u, v, w = k, (k + 1) % 3, (k + 2) % 3
        ux, uy = corners[a, u, 0], corners[a, u, 1]
        vx, vy = corners[a, v, 0], corners[a, v, 1]
        tx, ty = corners[a, w, 0], corners[a, w, 1]
        if (ux - tx) * (vy - ty) - (uy - ty) * (vx - tx) > 0:
            left[i + 1, 0], left[i + 1, 1], right[i + 1, 0], right[i + 1, 1] = vx, vy, ux, uy
        else:
            left[i + 1, 0], left[i + 1, 1], right[i + 1, 0], right[i + 1, 1] = ux, uy, vx, vy
    left[g - 1, 0] = right[g - 1, 0] = qx
    left[g - 1, 1] = right[g - 1, 1] = qy
    return _funnel(left, right)


def route_legs(
    pred: np.ndarray,
    src: int,
    p: tuple[float, float],
    targets: np.ndarray,
    ends: np.ndarray,
    dst: np.ndarray,
    corners: np.ndarray,
    neighbours: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From ``p`` in triangle ``src``, the taut route to each target (n, 2) in triangle
    ``dst[k]`` and on straight to ``ends[k]``: its length (inf where ``dst`` is -1 or ``pred``
    does not reach it), its legs longer than a nanometre, and the last such leg's bearing
    (radians; nan where there are none)."""
    return _route_legs(
        np.asarray(pred, dtype=np.int64),
        src,
        float(p[0]),
        float(p[1]),
        np.ascontiguousarray(targets, dtype=np.float64),
        np.ascontiguousarray(ends, dtype=np.float64),
        np.asarray(dst, dtype=np.int64),
        corners,
        neighbours,
    )


@njit(cache=True, nogil=True)
def _route_legs(pred, src, px, py, targets, ends, dst, corners, neighbours):  # pragma: no cover
    n = len(targets)
    length = np.full(n, np.inf)
    legs = np.zeros(n, np.int64)
    bearing = np.full(n, np.nan)
    for k in range(n):
        d = dst[k]
        if d < 0 or (d != src and pred[d] < 0):
            continue
        qx, qy = targets[k, 0], targets[k, 1]
        if d == src:
            route = np.empty((2, 2))
            route[0, 0], route[0, 1], route[1, 0], route[1, 1] = px, py, qx, qy
        else:
            route = _taut_route(pred, src, d, px, py, qx, qy, corners, neighbours)
        total = 0.0
        count = 0
        for i in range(len(route)):
            ax, ay = route[i, 0], route[i, 1]
            if i + 1 < len(route):
                bx, by = route[i + 1, 0], route[i + 1, 1]
            else:
                bx, by = ends[k, 0], ends[k, 1]
            step = np.hypot(bx - ax, by - ay)
            if step > 1e-9:
                total += step
                count += 1
                bearing[k] = np.arctan2(by - ay, bx - ax)
        length[k] = total
        legs[k] = count
    return length, legs, bearing


@njit(cache=True, nogil=True, inline="always")
def _cross(ox, oy, ax, ay, bx, by):  # pragma: no cover - compiled
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True, nogil=True, inline="always")
def _same(ax, ay, bx, by):  # pragma: no cover - compiled
    return abs(ax - bx) < _EPS and abs(ay - by) < _EPS


@njit(cache=True, nogil=True)
def _funnel(left, right):  # pragma: no cover - compiled
    """Shortest path through gates (left[i], right[i]), from gate 0 (a point) to the last."""
    g = len(left)
    out = np.empty((g + 1, 2))
    out[0, 0], out[0, 1] = left[0, 0], left[0, 1]
    k = 1
    ax, ay = left[0, 0], left[0, 1]
    lx, ly, rx, ry = ax, ay, ax, ay
    apex_i = left_i = right_i = 0
    i = 1
    while i < g:
        nlx, nly = left[i, 0], left[i, 1]
        nrx, nry = right[i, 0], right[i, 1]
        # tighten the right side: the new right point must not be right of the current one
        if _cross(ax, ay, rx, ry, nrx, nry) >= 0:
            if _same(ax, ay, rx, ry) or _cross(ax, ay, lx, ly, nrx, nry) < 0:
                rx, ry, right_i = nrx, nry, i
            else:  # crossed over the left side: the left point is a corner of the path
                out[k, 0], out[k, 1] = lx, ly
                k += 1
                ax, ay, apex_i = lx, ly, left_i
                rx, ry, left_i, right_i = ax, ay, apex_i, apex_i
                i = apex_i + 1
                continue
        if _cross(ax, ay, lx, ly, nlx, nly) <= 0:
            if _same(ax, ay, lx, ly) or _cross(ax, ay, rx, ry, nlx, nly) > 0:
                lx, ly, left_i = nlx, nly, i
            else:
                out[k, 0], out[k, 1] = rx, ry
                k += 1
                ax, ay, apex_i = rx, ry, right_i
                lx, ly, left_i, right_i = ax, ay, apex_i, apex_i
                i = apex_i + 1
                continue
        i += 1
    ex, ey = left[g - 1, 0], left[g - 1, 1]
    if not _same(out[k - 1, 0], out[k - 1, 1], ex, ey):
        out[k, 0], out[k, 1] = ex, ey
        k += 1
    return out[:k].copy()


@njit(cache=True, nogil=True)
def triangle_route(  # pragma: no cover - compiled
    src, dst, centroids, neighbours, cost, pred, stamp, generation
):
    """A* over the triangles' adjacency from ``src`` to ``dst``; True if a route joins them.

    Steps cost the distance between centroids, and the straight distance to ``dst``'s centroid
    is the heuristic (admissible and consistent), so the route is the one Dijkstra finds, with
    only the triangles towards ``dst`` expanded instead of the lake's (a full Dijkstra over
    Lake Murray's routing water was 4 ms a transit). ``cost``, ``pred`` and ``stamp`` are the
    caller's scratch arrays (T,): a node counts as seen in this query only where ``stamp``
    equals ``generation``, so nothing is cleared between queries. ``pred`` then holds the
    route for :func:`taut_route`.
    """
    tx, ty = centroids[dst, 0], centroids[dst, 1]
    heap_f = np.empty(64)
    heap_n = np.empty(64, np.int64)
    size = 0
    stamp[src] = generation
    cost[src] = 0.0
    pred[src] = -1
    heap_f[0] = np.hypot(centroids[src, 0] - tx, centroids[src, 1] - ty)
    heap_n[0] = src
    size = 1
    while size:
        f, node = heap_f[0], heap_n[0]
        size -= 1
        if size:  # move the last entry to the root and sift it down
            lf, ln = heap_f[size], heap_n[size]
            i = 0
            while True:
                c = 2 * i + 1
                if c >= size:
                    break
                if c + 1 < size and heap_f[c + 1] < heap_f[c]:
                    c += 1
                if heap_f[c] >= lf:
                    break
                heap_f[i], heap_n[i] = heap_f[c], heap_n[c]
                i = c
            heap_f[i], heap_n[i] = lf, ln
        if node == dst:
            return True
        g = cost[node]
        h = np.hypot(centroids[node, 0] - tx, centroids[node, 1] - ty)
        if f > g + h + 1e-9:  # a stale entry: the node was reached more cheaply since
            continue
        for k in range(3):
            nb = neighbours[node, k]
            if nb < 0:
                continue
            dx = centroids[nb, 0] - centroids[node, 0]
            step = np.hypot(dx, centroids[nb, 1] - centroids[node, 1])
            new = g + step + 1e-9
            if stamp[nb] == generation and cost[nb] <= new:
                continue
            stamp[nb] = generation
            cost[nb] = new
            pred[nb] = node
            if size == len(heap_f):  # grow the heap
                heap_f = np.concatenate((heap_f, np.empty(size)))
                heap_n = np.concatenate((heap_n, np.empty(size, np.int64)))
            fn = new + np.hypot(centroids[nb, 0] - tx, centroids[nb, 1] - ty)
            i = size
            size += 1
            while i:  # sift up
                parent = (i - 1) // 2
                if heap_f[parent] <= fn:
                    break
                heap_f[i], heap_n[i] = heap_f[parent], heap_n[parent]
                i = parent
            heap_f[i], heap_n[i] = fn, nb
    return False
