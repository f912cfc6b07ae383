"""Cells sliced into passes no wider than the swath, each with its exact covering segment."""

from __future__ import annotations

import math

import numpy as np

from mission_planner.coverage.decomposition import MonotoneCell, rotate_xy
from mission_planner.coverage.types import Pass

__all__ = ["make_passes", "pass_count"]

_MIN_PASS_M = 0.01  # a strip short enough to be covered from one point still gets a direction


def pass_count(cell: MonotoneCell, swath_width_m: float) -> int:
    """Fewest strips of width <= swath that slice the cell (the strips are then evenly spaced)."""
    width = float(cell.x[-1] - cell.x[0])
    return max(1, math.ceil(width / swath_width_m - 1e-9))


def make_passes(
    cells: list[MonotoneCell], swath_width_m: float, sweep_angle_rad: float
) -> list[Pass]:
    """Passes of every cell, left to right, in the metric frame.

    The covering segment of a strip lies on its bisector and is exactly as long as needed for
    every point of the strip to be within half a swath of it (thesis 4.1): its ends are the
    lowest and highest heights the boundary allows. Between breakpoints the boundary is linear
    and the half-swath disc bound concave, so the extremes sit at breakpoints or strip edges.
    """
    half = swath_width_m / 2.0
    back = sweep_angle_rad - math.pi / 2
    passes: list[Pass] = []
    for cell in cells:
        k = pass_count(cell, swath_width_m)
        edges = np.linspace(cell.x[0], cell.x[-1], k + 1)
        strip_width = (cell.x[-1] - cell.x[0]) / k
        for j in range(k):
            lo, hi = _covering_span(cell, edges[j], edges[j + 1], half)
            xc = 0.5 * (edges[j] + edges[j + 1])
            ends = rotate_xy(np.array([[xc, lo], [xc, hi]]), back)
            passes.append(
                Pass(
                    index=len(passes),
                    cell_index=cell.index,
                    a=(float(ends[0, 0]), float(ends[0, 1])),
                    b=(float(ends[1, 0]), float(ends[1, 1])),
                    width_m=float(strip_width),
                )
            )
    return passes


def _covering_span(cell: MonotoneCell, xa: float, xb: float, half: float) -> tuple[float, float]:
    """Lowest and highest y on the bisector of strip [xa, xb] that keep the strip within reach."""
    inside = (cell.x >= xa) & (cell.x <= xb)
    x = np.concatenate([[xa, xb], cell.x[inside]])
    bottom = np.concatenate([np.interp([xa, xb], cell.x, cell.bottom), cell.bottom[inside]])
    top = np.concatenate([np.interp([xa, xb], cell.x, cell.top), cell.top[inside]])
    xc = 0.5 * (xa + xb)
    reach = np.sqrt(np.maximum(half * half - (x - xc) ** 2, 0.0))
    lo = float(np.min(bottom + reach))
    hi = float(np.max(top - reach))
    if hi - lo < _MIN_PASS_M:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - _MIN_PASS_M / 2, mid + _MIN_PASS_M / 2
    return lo, hi
