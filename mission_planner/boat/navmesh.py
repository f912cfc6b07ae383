"""Shortest water paths between two points: a triangulated polygon, a triangle route, a funnel.

The water a boat may route through is triangulated once (GEOS constrained Delaunay). A query
finds the triangle route by Dijkstra over the triangles' adjacency (scipy, in C), then pulls
the route taut with the funnel algorithm (Lee & Preparata; the "simple stupid funnel"), which
gives the shortest path inside that chain of triangles: straight legs bending only at polygon
vertices. Written here because the visibility-graph library on PyPI (extremitypathfinder) pins
numpy < 2, which OR-Tools cannot run with; a triangulation also scales to the ~10^4-vertex
shorelines of real reservoirs, where an all-pairs visibility graph does not.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import MultiPolygon, Polygon

__all__ = ["NavMesh"]


class NavMesh:
    """The triangulated water of one polygon, answering shortest-path queries inside it."""

    def __init__(self, water: Polygon | MultiPolygon) -> None:
        triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(water))
        triangles = triangles[shapely.area(triangles) > 0]
        self._tree = shapely.STRtree(triangles)
        corners = shapely.get_coordinates(shapely.get_exterior_ring(triangles)).reshape(-1, 4, 2)
        self._xy = corners[:, :3, :]  # (T, 3, 2)
        self._adjacent, self._shared = _adjacency(self._xy)
        centroids = self._xy.mean(axis=1)
        a, b = self._adjacent
        weights = np.hypot(*(centroids[a] - centroids[b]).T) + 1e-9
        n = len(triangles)
        self._graph = coo_matrix((weights, (a, b)), shape=(n, n)).tocsr()
        self._mean_step = float(weights.mean()) if len(weights) else 0.0

    def locate(self, xy: tuple[float, float]) -> int | None:
        """Index of a triangle holding the point, None if it is outside the water."""
        hits = self._tree.query(shapely.points(xy), predicate="intersects")
        return int(hits[0]) if len(hits) else None

    def shortest_path(self, p: tuple[float, float], q: tuple[float, float]) -> np.ndarray | None:
        """Polyline (k, 2) from ``p`` to ``q`` inside the water, or None if no route joins them."""
        src, dst = self.locate(p), self.locate(q)
        if src is None or dst is None:
            return None
        if src == dst:
            return np.array([p, q], dtype=float)
        pred = self._predecessors(src, dst, p, q)
        if pred is None:
            return None
        chain = [dst]
        while chain[-1] != src:
            chain.append(int(pred[chain[-1]]))
        chain.reverse()
        portals = [self._portal(a, b) for a, b in itertools.pairwise(chain)]
        return _funnel(np.asarray(p, dtype=float), np.asarray(q, dtype=float), portals)

    def _predecessors(
        self, src: int, dst: int, p: tuple[float, float], q: tuple[float, float]
    ) -> np.ndarray | None:
        """Dijkstra from ``src``, stopped early: most transits are short next to the lake."""
        straight = float(np.hypot(q[0] - p[0], q[1] - p[1]))
        for limit in (4.0 * straight + 4.0 * self._mean_step, np.inf):
            _, pred = dijkstra(self._graph, indices=src, return_predecessors=True, limit=limit)
            if pred[dst] >= 0:
                return pred
        return None

    def _portal(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
        """The edge shared by triangles a and b as (left, right), seen travelling a -> b."""
        u, v = self._shared[(a, b)]
        tri = self._xy[a]
        third = tri[3 - u - v]
        pu, pv = tri[u], tri[v]
        if _cross(pu - third, pv - third) > 0:
            return pv, pu
        return pu, pv


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _adjacency(xy: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], dict]:
    """Pairs of triangles sharing an edge, and for each ordered pair the shared corner indices."""
    flat = np.round(xy.reshape(-1, 2), 6)
    _, vid = np.unique(flat, axis=0, return_inverse=True)
    vid = vid.reshape(-1, 3)
    edges: dict[tuple[int, int], tuple[int, int, int]] = {}
    a_list: list[int] = []
    b_list: list[int] = []
    shared: dict[tuple[int, int], tuple[int, int]] = {}
    for t in range(len(vid)):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            key = (min(vid[t, i], vid[t, j]), max(vid[t, i], vid[t, j]))
            other = edges.get(key)
            if other is None:
                edges[key] = (t, i, j)
                continue
            s, si, sj = other
            # corner indices of the shared edge in each triangle, matched by vertex id
            mine = (i, j) if vid[t, i] == vid[s, si] else (j, i)
            shared[(s, t)] = (si, sj)
            shared[(t, s)] = mine
            a_list += [s, t]
            b_list += [t, s]
    return (np.array(a_list, dtype=int), np.array(b_list, dtype=int)), shared


def _funnel(
    start: np.ndarray, end: np.ndarray, portals: list[tuple[np.ndarray, np.ndarray]]
) -> np.ndarray:
    """Shortest path through a chain of portals (each a (left, right) pair), start to end."""
    gates = [(start, start), *portals, (end, end)]
    path = [start]
    apex, left, right = start, start, start
    apex_i = left_i = right_i = 0
    i = 1
    while i < len(gates):
        new_left, new_right = gates[i]
        # tighten the right side: the new right point must not be right of the current one
        if _cross(right - apex, new_right - apex) >= 0:
            if _same(apex, right) or _cross(left - apex, new_right - apex) < 0:
                right, right_i = new_right, i
            else:  # crossed over the left side: the left point is a corner of the path
                path.append(left)
                apex, apex_i = left, left_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        if _cross(left - apex, new_left - apex) <= 0:
            if _same(apex, left) or _cross(right - apex, new_left - apex) > 0:
                left, left_i = new_left, i
            else:
                path.append(right)
                apex, apex_i = right, right_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    if not _same(path[-1], end):
        path.append(end)
    return np.array(path)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(abs(a[0] - b[0]) < 1e-9 and abs(a[1] - b[1]) < 1e-9)
