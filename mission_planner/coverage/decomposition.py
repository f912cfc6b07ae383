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

from mission_planner.coverage.decomposition_kernels import chain_trapezoids, slab_trapezoids
from mission_planner.coverage.types import Cell

__all__ = ["MonotoneCell", "decompose", "rotate_xy"]


@dataclass(frozen=True)
class MonotoneCell:
    """A cell in the rotated frame: breakpoints ``x`` with the bottom and top boundary heights.

    Between consecutive breakpoints both boundaries are straight, so ``bottom`` and ``top`` at
    the breakpoints describe the cell exactly. ``sweep_angle_rad`` is the pass direction of
    its frame: cells of one lake may have different ones (``bench/_regions.py``).
    """

    index: int
    x: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    sweep_angle_rad: float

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
    traps, trap_ptr = _slab_trapezoids(edges, xs)
    return _chain_cells(xs, traps, trap_ptr, sweep_angle_rad)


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


def _slab_trapezoids(edges: np.ndarray, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Trapezoids of every slab (xs[i], xs[i+1]), bottom up, as rows (y_bl, y_tl, y_br, y_tr),
    and the offsets of each slab's rows.

    Edges spanning each slab are found with a sorted sweep (vectorised); sorting and pairing
    them per slab is the compiled :func:`slab_trapezoids`.
    """
    order = np.argsort(edges[:, 0], kind="stable")
    e = np.ascontiguousarray(edges[order])
    starts = np.searchsorted(xs, e[:, 0])
    ends = np.searchsorted(xs, e[:, 2])
    spans = ends - starts
    edge_ids = np.repeat(np.arange(len(e)), spans)
    first = np.repeat(np.cumsum(spans) - spans, spans)
    slab_ids = starts[edge_ids] + np.arange(len(edge_ids)) - first
    by_slab = np.argsort(slab_ids, kind="stable")
    slab_ptr = np.searchsorted(slab_ids[by_slab], np.arange(len(xs)))
    return slab_trapezoids(e, xs, slab_ptr.astype(np.int64), edge_ids[by_slab].astype(np.int64))


def _chain_cells(
    xs: np.ndarray, traps: np.ndarray, trap_ptr: np.ndarray, sweep_angle_rad: float
) -> list[MonotoneCell]:
    """Chain trapezoids across slab borders into cells, one trapezoid per slab per cell.

    Where the sweep splits or merges, plain boustrophedon starts new cells on every branch. A
    chain stays x-monotone as long as it takes one trapezoid per slab, so here one branch (the
    one sharing the longest border) continues the cell and only the others start new ones:
    about half the cells, hence fewer short passes, with the same guarantees.
    """
    if len(traps) == 0:
        return []
    cell = chain_trapezoids(traps, trap_ptr)
    slab = np.repeat(np.arange(len(trap_ptr) - 1), np.diff(trap_ptr))
    order = np.argsort(cell, kind="stable")  # each cell's trapezoids, left to right
    ks, t, owner = slab[order], traps[order], cell[order]
    # breakpoints: both ends of every trapezoid (a jump at a branch shows as a repeated x)
    x = np.column_stack([xs[ks], xs[ks + 1]]).ravel()
    bottom = t[:, [0, 2]].ravel()
    top = t[:, [1, 3]].ravel()
    keep = np.ones(len(x), dtype=bool)
    same = (
        (owner[1:] == owner[:-1])
        & (x[1:-1:2] == x[2::2])
        & (bottom[1:-1:2] == bottom[2::2])
        & (top[1:-1:2] == top[2::2])
    )
    keep[2::2] = ~same
    bounds = np.searchsorted(np.repeat(owner, 2)[keep], np.arange(1, owner[-1] + 1))
    xs_, bottoms, tops = (np.split(a[keep], bounds) for a in (x, bottom, top))
    return [
        MonotoneCell(index, cx, cb, ct, sweep_angle_rad)
        for index, (cx, cb, ct) in enumerate(zip(xs_, bottoms, tops, strict=True))
    ]


def cells_as_polygons(cells: list[MonotoneCell]) -> list[Cell]:
    """Cells mapped back to the metric frame as shapely polygons."""
    out = []
    for c in cells:
        ring = shapely.get_coordinates(c.polygon().exterior)
        out.append(Cell(c.index, Polygon(rotate_xy(ring, c.sweep_angle_rad - math.pi / 2))))
    return out
