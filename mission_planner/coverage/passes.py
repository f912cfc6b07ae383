"""Cells sliced into passes no wider than the swath, each with its exact covering segment."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mission_planner.coverage.decomposition import MonotoneCell, rotate_xy
from mission_planner.coverage.passes_kernels import strip_spans
from mission_planner.coverage.types import Pass

__all__ = ["Spans", "covering_spans", "make_passes"]


class Spans(NamedTuple):
    """Every strip of some cells in the rotated frame: bisector x, lowest and highest covering
    y; each cell's strip width, and the offsets (cells + 1) of each cell's strips."""

    xc: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    strip_width: np.ndarray
    ptr: np.ndarray


def covering_spans(cells: list[MonotoneCell], swath_width_m: float) -> Spans:
    """The cells' strips: the fewest of width <= swath that slice each cell, evenly spaced.

    The covering segment of a strip lies on its bisector and is exactly as long as needed for
    every point of the strip to be within half a swath of it (thesis 4.1): its ends are the
    lowest and highest heights the boundary allows. Between breakpoints the boundary is linear
    and the half-swath disc bound concave, so the extremes sit at breakpoints or strip edges.
    All cells at once, compiled (:func:`strip_spans`): a lake has ~10^4 strips in every
    sweep-angle estimate.
    """
    if not cells:
        empty = np.zeros(0)
        return Spans(empty, empty, empty, empty, np.zeros(1, dtype=np.int64))
    ptr = np.zeros(len(cells) + 1, dtype=np.int64)
    ptr[1:] = np.cumsum([len(c.x) for c in cells])
    x = np.concatenate([c.x for c in cells])
    bottom = np.concatenate([c.bottom for c in cells])
    top = np.concatenate([c.top for c in cells])
    return Spans(*strip_spans(x, bottom, top, ptr, float(swath_width_m)))


def make_passes(cells: list[MonotoneCell], swath_width_m: float) -> list[Pass]:
    """Passes of every cell, left to right, in the metric frame (see :func:`covering_spans`);
    each cell's passes run along its own sweep direction."""
    spans = covering_spans(cells, swath_width_m)
    ys = np.column_stack([spans.lo, spans.hi])  # a, b of each strip
    passes: list[Pass] = []
    for c, cell in enumerate(cells):
        width = float(spans.strip_width[c])
        rows = slice(int(spans.ptr[c]), int(spans.ptr[c + 1]))
        local = np.column_stack([np.repeat(spans.xc[rows], 2), ys[rows].ravel()])
        ends = rotate_xy(local, cell.sweep_angle_rad - math.pi / 2).tolist()
        for k in range(0, len(ends), 2):
            passes.append(Pass(len(passes), cell.index, tuple(ends[k]), tuple(ends[k + 1]), width))
    return passes
