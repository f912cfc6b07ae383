"""The planners' raster: exact row intervals against a brute-force centre test."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import box

from mission_planner.blind.raster import ccr_cells, make_grid


def test_ccr_cells_match_the_centres_within_r_of_both_segments():
    env = box(0, 0, 10, 8)
    grid = make_grid(env, 0.1)
    rng = np.random.default_rng(7)
    n = 60
    l0 = rng.uniform(1, 9, (n, 2))
    l1 = l0 + rng.uniform(-4, 4, (n, 2))
    r0 = l0 + rng.uniform(-0.4, 0.4, (n, 2))
    r1 = l1 + rng.uniform(-0.6, 0.6, (n, 2))
    r1[0] = r0[0]  # a degenerate (point) trajectory
    off, cells = ccr_cells(grid, l0, l1, r0, r1, 0.3)
    centres = grid.centres()
    pts = shapely.points(centres)
    for k in range(n):
        da = shapely.distance(shapely.LineString([l0[k], l1[k]]), pts)
        db = shapely.distance(shapely.LineString([r0[k], r1[k]]), pts)
        want = np.flatnonzero((da <= 0.3) & (db <= 0.3) & grid.inside)
        got = np.sort(cells[off[k] : off[k + 1]])
        # Cells whose centre sits within 1e-9 of the boundary may go either way.
        edge = np.flatnonzero(np.abs(np.maximum(da, db) - 0.3) < 1e-9)
        assert set(got) ^ set(want) <= set(edge)


def test_grid_inside_mask_follows_the_environment():
    env = box(0, 0, 4, 4).difference(box(1, 1, 3, 3))
    grid = make_grid(env, 0.5)
    assert grid.inside.sum() == 64 - 16
