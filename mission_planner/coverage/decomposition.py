"""Boustrophedon cell decomposition of a polygon with holes, at any sweep angle.

The polygon is rotated so that passes run along +y and the sweep line moves along x. Cutting it
at every vertex's x gives slabs in which each connected piece is a trapezoid bounded by two edges
(no vertex inside a slab). Trapezoids of neighbouring slabs that connect one-to-one belong to the
same cell; wherever the connectivity splits or merges (a critical point of the sweep), a new cell
starts. The result is the boustrophedon decomposition: cells monotone in x, not overlapping,
whose union is the polygon. Working on edges with numpy, not shapely cuts, keeps this robust and
fast on outlines of tens of thousands of vertices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.coverage.types import Cell

__all__ = ["MonotoneCell", "decompose", "rotate_xy"]


@dataclass(frozen=True)
class MonotoneCell:
    """A cell in the rotated frame: breakpoints ``x`` with the bottom and top boundary heights.

    Between consecutive breakpoints both boundaries are straight, so ``bottom`` and ``top`` at
    the breakpoints describe the cell exactly.
    """

    index: int
    x: np.ndarray
    bottom: np.ndarray
    top: np.ndarray

    @property
    def area(self) -> float:
        return float(np.trapezoid(self.top - self.bottom, self.x))

    def polygon(self) -> Polygon:
        ring = np.concatenate(
            [np.column_stack([self.x, self.bottom]), np.column_stack([self.x, self.top])[::-1]]
        )
        return Polygon(ring)


def rotate_xy(xy: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotate (n, 2) points counter-clockwise by ``angle_rad`` about the origin."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return xy @ np.array([[c, s], [-s, c]])


def decompose(polygon: MultiPolygon | Polygon, sweep_angle_rad: float) -> list[MonotoneCell]:
    """Boustrophedon cells of ``polygon`` for passes at ``sweep_angle_rad`` (CCW from +x).

    Cells are returned in the rotated frame (passes along +y); rotate points back with
    ``rotate_xy(xy, sweep_angle_rad - pi/2)``. Cells are ordered left to right by their first x.
    """
    rotated = shapely.transform(polygon, lambda xy: rotate_xy(xy, math.pi / 2 - sweep_angle_rad))
    edges = _edges(rotated)
    xs = np.unique(np.concatenate([edges[:, 0], edges[:, 2]]))
    slabs = _slab_trapezoids(edges, xs)
    return _chain_cells(xs, slabs)


def _edges(geometry: MultiPolygon | Polygon) -> np.ndarray:
    """Non-vertical edges as rows (x_left, y_at_left, x_right, y_at_right)."""
    rings = shapely.get_rings(shapely.get_parts(geometry))
    parts = []
    for ring in rings:
        xy = shapely.get_coordinates(ring)
        parts.append(np.column_stack([xy[:-1], xy[1:]]))
    e = np.concatenate(parts)
    flip = e[:, 0] > e[:, 2]
    e[flip] = e[flip][:, [2, 3, 0, 1]]
    return e[e[:, 0] < e[:, 2]]


def _y_at(edges: np.ndarray, x: float | np.ndarray) -> np.ndarray:
    t = (x - edges[:, 0]) / (edges[:, 2] - edges[:, 0])
    return edges[:, 1] + t * (edges[:, 3] - edges[:, 1])


def _slab_trapezoids(edges: np.ndarray, xs: np.ndarray) -> list[np.ndarray]:
    """For each slab (xs[i], xs[i+1]): rows (y_bl, y_tl, y_br, y_tr) of its trapezoids, bottom up.

    Edges spanning the slab are found with a sorted sweep; sorted by height at the slab's middle
    they alternate bottom/top boundary, because the interior lies between pairs (even-odd).
    """
    order = np.argsort(edges[:, 0], kind="stable")
    e = edges[order]
    starts = np.searchsorted(xs, e[:, 0])
    ends = np.searchsorted(xs, e[:, 2])
    n_slabs = len(xs) - 1
    spans = ends - starts
    edge_ids = np.repeat(np.arange(len(e)), spans)
    first = np.repeat(np.cumsum(spans) - spans, spans)
    slab_ids = starts[edge_ids] + np.arange(len(edge_ids)) - first
    by_slab = np.argsort(slab_ids, kind="stable")
    bounds = np.searchsorted(slab_ids[by_slab], np.arange(n_slabs + 1))
    slab_edges = [edge_ids[by_slab[bounds[k] : bounds[k + 1]]] for k in range(n_slabs)]
    out: list[np.ndarray] = []
    for k in range(n_slabs):
        active = e[slab_edges[k]]
        xl, xr = xs[k], xs[k + 1]
        mid = _y_at(active, 0.5 * (xl + xr))
        active = active[np.argsort(mid, kind="stable")]
        yl, yr = _y_at(active, xl), _y_at(active, xr)
        out.append(np.column_stack([yl[0::2], yl[1::2], yr[0::2], yr[1::2]]))
    return out


def _chain_cells(xs: np.ndarray, slabs: list[np.ndarray]) -> list[MonotoneCell]:
    """Chain trapezoids across slab borders into cells, one trapezoid per slab per cell.

    Where the sweep splits or merges, plain boustrophedon starts new cells on every branch. A
    chain stays x-monotone as long as it takes one trapezoid per slab, so here one branch (the
    one sharing the longest border) continues the cell and only the others start new ones:
    about half the cells, hence fewer short passes, with the same guarantees.
    """
    cells: list[list[tuple[int, np.ndarray]]] = []
    previous_cell: np.ndarray = np.zeros(0, dtype=np.int64)
    previous: np.ndarray = np.zeros((0, 4))
    for k, traps in enumerate(slabs):
        current_cell = np.full(len(traps), -1, dtype=np.int64)
        i_links, j_links, shared = _overlaps(previous[:, 2:4], traps[:, 0:2])
        continued = np.zeros(len(previous), dtype=bool)
        for n in np.argsort(-shared, kind="stable"):
            i, j = i_links[n], j_links[n]
            if not continued[i] and current_cell[j] < 0:
                continued[i] = True
                current_cell[j] = previous_cell[i]
        for j in range(len(traps)):
            if current_cell[j] < 0:
                current_cell[j] = len(cells)
                cells.append([])
            cells[current_cell[j]].append((k, traps[j]))
        previous_cell, previous = current_cell, traps
    out = []
    for index, pieces in enumerate(cells):
        ks = np.array([k for k, _ in pieces])
        t = np.array([row for _, row in pieces])
        # breakpoints: both ends of every trapezoid (a jump at a branch shows as a repeated x)
        x = np.column_stack([xs[ks], xs[ks + 1]]).ravel()
        bottom = t[:, [0, 2]].ravel()
        top = t[:, [1, 3]].ravel()
        keep = np.ones(len(x), dtype=bool)
        same = (
            (x[1:-1:2] == x[2::2]) & (bottom[1:-1:2] == bottom[2::2]) & (top[1:-1:2] == top[2::2])
        )
        keep[2::2] = ~same
        out.append(MonotoneCell(index, x[keep], bottom[keep], top[keep]))
    return out


def _overlaps(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pairs (i, j) where interval left[i] and right[j] share a positive length, and the length."""
    if len(left) == 0 or len(right) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0)
    lo = np.maximum(left[:, None, 0], right[None, :, 0])
    hi = np.minimum(left[:, None, 1], right[None, :, 1])
    i, j = np.nonzero(hi - lo > 1e-9 * (1.0 + np.abs(hi)))
    return i.astype(np.int64), j.astype(np.int64), (hi - lo)[i, j]


def cells_as_polygons(cells: list[MonotoneCell], sweep_angle_rad: float) -> list[Cell]:
    """Cells mapped back to the metric frame as shapely polygons."""
    back = sweep_angle_rad - math.pi / 2
    out = []
    for c in cells:
        ring = shapely.get_coordinates(c.polygon().exterior)
        out.append(Cell(c.index, Polygon(rotate_xy(ring, back))))
    return out
