"""A raster of the environment for the planners' bookkeeping of what is already covered.

Planning asks "does this motion add anything new?" tens of thousands of times; polygon
differences against a growing union are far too slow for that, so the planners count cells.
A cell counts as covered by a motion when its centre lies in the motion's exact covered region
(within r of both extreme trajectories). The reported CCR is still the exact polygon union.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

__all__ = ["Grid", "ccr_cells", "make_grid"]


@dataclass(frozen=True)
class Grid:
    """Square cells of side ``cell_m`` over the environment's bounding box, row-major."""

    x0: float
    y0: float
    cell_m: float
    nx: int
    ny: int
    inside: np.ndarray  # (nx * ny,) bool: the cell centre lies in the environment

    @property
    def size(self) -> int:
        return self.nx * self.ny

    def centres(self) -> np.ndarray:
        """(nx * ny, 2) cell centres, row-major (index = row * nx + column)."""
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny))
        return np.column_stack(
            [self.x0 + (ix.ravel() + 0.5) * self.cell_m, self.y0 + (iy.ravel() + 0.5) * self.cell_m]
        )


def make_grid(environment: Polygon, cell_m: float) -> Grid:
    """A grid of ``cell_m`` cells covering ``environment``, with its inside mask."""
    x0, y0, x1, y1 = environment.bounds
    nx = max(1, math.ceil((x1 - x0) / cell_m))
    ny = max(1, math.ceil((y1 - y0) / cell_m))
    g = Grid(x0, y0, cell_m, nx, ny, np.zeros(nx * ny, dtype=bool))
    c = g.centres()
    inside = shapely.contains_xy(environment, c[:, 0], c[:, 1])
    return Grid(x0, y0, cell_m, nx, ny, inside)


def _linear_interval(
    a: np.ndarray, b: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """The x with lo <= a x + b <= hi, as [xl, xh] (empty when xl > xh)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        x1 = (lo - b) / a
        x2 = (hi - b) / a
    xl = np.where(a > 0, x1, x2)
    xh = np.where(a > 0, x2, x1)
    flat = a == 0
    ok_flat = (b >= lo) & (b <= hi)
    xl = np.where(flat, np.where(ok_flat, -np.inf, np.inf), xl)
    xh = np.where(flat, np.where(ok_flat, np.inf, -np.inf), xh)
    return xl, xh


def _stadium_rows(
    s0: np.ndarray, s1: np.ndarray, yc: np.ndarray, r: float
) -> tuple[np.ndarray, np.ndarray]:
    """x-interval of {dist(., segment s0 s1) <= r} on the lines y = yc (one segment per row)."""
    d = s1 - s0
    length = np.hypot(d[:, 0], d[:, 1])
    safe = np.where(length > 0, length, 1.0)
    ux, uy = d[:, 0] / safe, d[:, 1] / safe
    nx, ny = -uy, ux
    # The band |n.(z - s0)| <= r and 0 <= u.(z - s0) <= L, with z = (x, yc).
    bl, bh = _linear_interval(nx, ny * (yc - s0[:, 1]) - nx * s0[:, 0], -r, r)
    tl, th = _linear_interval(ux, uy * (yc - s0[:, 1]) - ux * s0[:, 0], 0.0, length)
    lo = np.maximum(bl, tl)
    hi = np.minimum(bh, th)
    empty = (length <= 0) | (lo > hi)  # the union below needs a truly empty interval
    lo = np.where(empty, np.inf, lo)
    hi = np.where(empty, -np.inf, hi)
    # The two end caps.
    for c in (s0, s1):
        dy = yc - c[:, 1]
        w2 = r * r - dy * dy
        w = np.sqrt(np.maximum(w2, 0.0))
        has = w2 >= 0
        lo = np.where(has, np.minimum(lo, c[:, 0] - w), lo)
        hi = np.where(has, np.maximum(hi, c[:, 0] + w), hi)
    return lo, hi


def ccr_cells(
    grid: Grid,
    left0: np.ndarray,
    left1: np.ndarray,
    right0: np.ndarray,
    right1: np.ndarray,
    radius_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Cells whose centres lie within r of both extreme trajectories, for n motions at once.

    Returns CSR arrays (offsets (n + 1,), cell indices): exact row-by-row intervals of the
    intersection of the two stadia, so no cell is tested one by one.
    """
    r = float(radius_m)
    n = left0.shape[0]
    h = grid.cell_m
    ymin = np.maximum(np.minimum(left0[:, 1], left1[:, 1]), np.minimum(right0[:, 1], right1[:, 1]))
    ymax = np.minimum(np.maximum(left0[:, 1], left1[:, 1]), np.maximum(right0[:, 1], right1[:, 1]))
    j0 = np.clip(np.ceil((ymin - r - grid.y0) / h - 0.5), 0, grid.ny).astype(np.int64)
    j1 = np.clip(np.floor((ymax + r - grid.y0) / h - 0.5), -1, grid.ny - 1).astype(np.int64)
    nrows = np.maximum(j1 - j0 + 1, 0)
    owner = np.repeat(np.arange(n), nrows)
    row_start = np.repeat(np.cumsum(nrows) - nrows, nrows)
    rows = j0[owner] + (np.arange(owner.size) - row_start)
    yc = grid.y0 + (rows + 0.5) * h
    la, lb = _stadium_rows(left0[owner], left1[owner], yc, r)
    ra, rb = _stadium_rows(right0[owner], right1[owner], yc, r)
    xlo = np.maximum(la, ra)
    xhi = np.minimum(lb, rb)
    with np.errstate(invalid="ignore"):
        i0 = np.clip(np.ceil((xlo - grid.x0) / h - 0.5), 0, grid.nx)
        i1 = np.clip(np.floor((xhi - grid.x0) / h - 0.5), -1, grid.nx - 1)
    i0 = np.nan_to_num(i0, nan=grid.nx).astype(np.int64)
    i1 = np.nan_to_num(i1, nan=-1).astype(np.int64)
    cnt = np.maximum(i1 - i0 + 1, 0)
    cell_owner = np.repeat(np.arange(rows.size), cnt)
    cell_start = np.repeat(np.cumsum(cnt) - cnt, cnt)
    cells = rows[cell_owner] * grid.nx + i0[cell_owner] + (np.arange(cell_owner.size) - cell_start)
    keep = grid.inside[cells]
    motion = owner[cell_owner][keep]
    cells = cells[keep]
    counts = np.bincount(motion, minlength=n)
    offsets = np.concatenate([[0], np.cumsum(counts)])
    return offsets, cells
