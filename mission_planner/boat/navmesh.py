"""Shortest water paths between two points: a triangulated polygon, a triangle route, a funnel.

The water a boat may route through is triangulated once (GEOS constrained Delaunay). A query
finds the triangle route by A* over the triangles' adjacency (compiled), then pulls
the route taut with the funnel algorithm (Lee & Preparata; the "simple stupid funnel"), which
gives the shortest path inside that chain of triangles: straight legs bending only at polygon
vertices. Written here because the visibility-graph library on PyPI (extremitypathfinder) pins
numpy < 2, which OR-Tools cannot run with; a triangulation also scales to the ~10^4-vertex
shorelines of real reservoirs, where an all-pairs visibility graph does not.
"""

from __future__ import annotations

import threading

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.boat.funnel import route_legs, taut_route, triangle_route

__all__ = ["NavMesh"]


class NavMesh:
    """The triangulated water of one polygon, answering shortest-path queries inside it."""

    def __init__(self, water: Polygon | MultiPolygon) -> None:
        triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(water))
        triangles = triangles[shapely.area(triangles) > 0]
        self._tree = shapely.STRtree(triangles)
        corners = shapely.get_coordinates(shapely.get_exterior_ring(triangles)).reshape(-1, 4, 2)
        self._xy = np.ascontiguousarray(corners[:, :3, :])  # (T, 3, 2)
        self._neighbours = _neighbours(self._xy)
        centroids = self._xy.mean(axis=1)
        self._centroids = np.ascontiguousarray(centroids)
        n = len(triangles)
        # A*'s scratch, one set per thread (queries run on two at once: the compiled search
        # and funnel release the GIL): a node is seen in a query only where its stamp is that
        # query's number
        self._scratch = threading.local()
        a = np.repeat(np.arange(len(self._xy)), 3)
        b = self._neighbours.ravel()
        a, b = a[b >= 0], b[b >= 0]
        weights = np.hypot(*(centroids[a] - centroids[b]).T) + 1e-9
        self._graph = coo_matrix((weights, (a, b)), shape=(n, n)).tocsr()

    def locate(self, xy: tuple[float, float]) -> int | None:
        """Index of a triangle holding the point, None if it is outside the water."""
        hits = self._tree.query(shapely.points(xy), predicate="intersects")
        return int(hits[0]) if len(hits) else None

    def distances_from(self, p: tuple[float, float], targets: np.ndarray) -> np.ndarray:
        """The length of the shortest water route from ``p`` to each target (n, 2), metres;
        inf where :meth:`legs_from` finds none. (Distances along the triangles' centroids
        would be one Dijkstra without the funnels, but on a coarse outline's long thin
        triangles they zigzag: 3.5-9x the route on Lake Saimaa.)"""
        return self.legs_from(p, targets)[0]

    def _triangles_of(self, points: np.ndarray) -> np.ndarray:
        """A triangle holding each point (n, 2), -1 where none does."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        hits = self._tree.query(shapely.points(points), predicate="intersects")
        tri = np.full(len(points), -1, dtype=np.int64)
        tri[hits[0][::-1]] = hits[1][::-1]  # the first triangle found for each point
        return tri

    def shortest_path(self, p: tuple[float, float], q: tuple[float, float]) -> np.ndarray | None:
        """Polyline (k, 2) from ``p`` to ``q`` inside the water, or None if no route joins them."""
        src, dst = self.locate(p), self.locate(q)
        if src is None or dst is None:
            return None
        if src == dst:
            return np.array([p, q], dtype=float)
        mine = self._scratch
        if not hasattr(mine, "stamp"):
            n = len(self._xy)
            mine.cost, mine.pred = np.zeros(n), np.full(n, -1, dtype=np.int64)
            mine.stamp, mine.queries = np.zeros(n, dtype=np.int64), 0
        mine.queries += 1
        found = triangle_route(
            src,
            dst,
            self._centroids,
            self._neighbours,
            mine.cost,
            mine.pred,
            mine.stamp,
            mine.queries,
        )
        if not found:
            return None
        return taut_route(mine.pred, src, dst, p, q, self._xy, self._neighbours)

    def legs_from(
        self, p: tuple[float, float], targets: np.ndarray, ends: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The shortest water routes from ``p`` to every target (n, 2), one Dijkstra for all,
        each then straight on to ``ends[k]`` (default: the target): a launch site's ways out to
        every pass end. Per route its length (inf where a target is outside the water or no
        route joins it), legs and last leg's bearing (``funnel.route_legs``)."""
        targets = np.asarray(targets, dtype=float).reshape(-1, 2)
        ends = targets if ends is None else np.asarray(ends, dtype=float).reshape(-1, 2)
        src = self.locate(p)
        if src is None:
            n = len(targets)
            return np.full(n, np.inf), np.zeros(n, dtype=np.int64), np.full(n, np.nan)
        _, pred = dijkstra(self._graph, indices=src, return_predecessors=True)
        tri = self._triangles_of(targets)
        return route_legs(pred, src, p, targets, ends, tri, self._xy, self._neighbours)


def _neighbours(xy: np.ndarray) -> np.ndarray:
    """(T, 3): the triangle across each triangle's edge k (corners k and k + 1), -1 if none."""
    flat = np.round(xy.reshape(-1, 2), 6)
    _, vid = np.unique(flat, axis=0, return_inverse=True)
    vid = vid.reshape(-1, 3)
    t = len(vid)
    ends = np.stack([vid, np.roll(vid, -1, axis=1)], axis=-1).reshape(-1, 2)  # edge k of t
    keys = np.sort(ends, axis=1)
    order = np.lexsort((keys[:, 1], keys[:, 0]))
    k = keys[order]
    pair = np.flatnonzero(np.all(k[1:] == k[:-1], axis=1))  # order[i], order[i + 1] share it
    out = np.full(3 * t, -1, dtype=np.int64)
    a, b = order[pair], order[pair + 1]
    out[a], out[b] = b // 3, a // 3
    return out.reshape(t, 3)
