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
    """Passes of every cell, left to right, in the metric frame (see :func:`covering_spans`)."""
    back = sweep_angle_rad - math.pi / 2
    passes: list[Pass] = []
    for cell in cells:
        xc, lo, hi, strip_width = covering_spans(cell, swath_width_m)
        ys = np.column_stack([lo, hi]).ravel()  # a, b of each strip in turn
        ends = rotate_xy(np.column_stack([np.repeat(xc, 2), ys]), back)
        for a, b in zip(ends[0::2].tolist(), ends[1::2].tolist(), strict=True):
            passes.append(Pass(len(passes), cell.index, tuple(a), tuple(b), strip_width))
    return passes


def covering_spans(
    cell: MonotoneCell, swath_width_m: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The cell's strips in the rotated frame: bisector x, lowest and highest covering y, width.

    The covering segment of a strip lies on its bisector and is exactly as long as needed for
    every point of the strip to be within half a swath of it (thesis 4.1): its ends are the
    lowest and highest heights the boundary allows. Between breakpoints the boundary is linear
    and the half-swath disc bound concave, so the extremes sit at breakpoints or strip edges.
    All strips at once: a lake has ~10^4 of them in every sweep-angle estimate.
    """
    half = swath_width_m / 2.0
    k = pass_count(cell, swath_width_m)
    edges = np.linspace(cell.x[0], cell.x[-1], k + 1)
    strip_width = float((cell.x[-1] - cell.x[0]) / k)
    xc = 0.5 * (edges[:-1] + edges[1:])
    # strip edges: both half a strip from the bisector
    at_edge = np.sqrt(np.maximum(half * half - (edges[1:] - xc) ** 2, 0.0))
    bottom, top = np.interp(edges, cell.x, cell.bottom), np.interp(edges, cell.x, cell.top)
    lo = np.minimum(bottom[:-1], bottom[1:]) + at_edge
    hi = np.maximum(top[:-1], top[1:]) - at_edge
    # breakpoints, each in its strip (one on an inner edge is also that edge's value above)
    strip = np.clip(np.searchsorted(edges, cell.x, side="right") - 1, 0, k - 1)
    reach = np.sqrt(np.maximum(half * half - (cell.x - xc[strip]) ** 2, 0.0))
    np.minimum.at(lo, strip, cell.bottom + reach)
    np.maximum.at(hi, strip, cell.top - reach)
    short = hi - lo < _MIN_PASS_M
    mid = 0.5 * (lo + hi)
    lo = np.where(short, mid - _MIN_PASS_M / 2, lo)
    hi = np.where(short, mid + _MIN_PASS_M / 2, hi)
    return xc, lo, hi, strip_width
