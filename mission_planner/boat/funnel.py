"""The navmesh's hot kernel: a triangle route pulled taut by the funnel algorithm, compiled.

``taut_route(pred, src, dst, p, q, corners, neighbours)`` walks Dijkstra's predecessors from
``dst`` back to ``src``, takes the edge each pair of consecutive triangles shares as a portal
(left, right as seen travelling along the route) and runs the "simple stupid funnel" (Lee &
Preparata) through them: the shortest path inside that chain of triangles, bending only at
its corners. In Python, with a NumPy pair per point, it was 5 ms a transit and a third of a
boat plan's pricing (profile in issue 19's note); compiled it is a few microseconds. The
kernel is cached on disk (``cache=True``): the first run on a machine compiles it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["taut_route"]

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
        pred.astype(np.int64),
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
