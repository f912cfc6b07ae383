"""Contract checkers shared by tests: a stage's promises, asserted with numbered messages."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

from mission_planner.coverage.types import COVERAGE, Arc, Pass, Path, Tour

__all__ = [
    "check_cells",
    "check_monotone",
    "check_path",
    "check_path_drives_passes",
    "check_tour_visits_every_pass",
]


def _angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def check_path(path: Path, turn_radius_m: float, *, tol_m: float = 1e-6) -> None:
    """1: segments join in position and heading; 2: no arc tighter than the turn radius."""
    for i, (a, b) in enumerate(zip(path.segments, path.segments[1:], strict=False)):
        end, start = a.end, b.start
        gap = math.hypot(end.x_m - start.x_m, end.y_m - start.y_m)
        assert gap <= tol_m, f"1: segments {i} and {i + 1} are {gap:.3g} m apart"
        dh = _angle_diff(end.heading_rad, start.heading_rad)
        assert dh <= 1e-6, f"1: heading jumps {dh:.3g} rad between segments {i} and {i + 1}"
    for i, seg in enumerate(path.segments):
        if isinstance(seg, Arc):
            assert seg.radius_m >= turn_radius_m * (1 - 1e-9), (
                f"2: arc {i} has radius {seg.radius_m} < turn radius {turn_radius_m}"
            )


def check_tour_visits_every_pass(tour: Tour, passes: list[Pass]) -> None:
    """3: every pass exactly once, in one direction."""
    seen = sorted(s.pass_index for s in tour.steps)
    assert seen == list(range(len(passes))), "3: the tour does not visit every pass exactly once"


def check_path_drives_passes(
    path: Path, tour: Tour, passes: list[Pass], tol_m: float = 1e-6
) -> None:
    """4: the path's coverage segments are the tour's passes, in order and direction."""
    cover = [s for s in path.segments if s.kind == COVERAGE]
    want = [seg for step in tour.steps for seg in passes[step.pass_index].segments(step.reverse)]
    assert len(cover) == len(want), "4: coverage segments and the tour's passes differ in number"
    for got, expect in zip(cover, want, strict=True):
        a, b = got.start, expect.start
        assert math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) <= tol_m, "4: pass entry moved"
        assert _angle_diff(a.heading_rad, b.heading_rad) <= 1e-9, "4: pass direction wrong"
        assert abs(got.length_m - expect.length_m) <= tol_m, "4: pass length"


def check_cells(cells: list[Polygon], polygon: MultiPolygon, *, rel_tol: float = 1e-6) -> None:
    """5: cells valid; 6: no overlaps; 7: their union is the polygon (area error < rel_tol)."""
    assert all(c.is_valid for c in cells), "5: a cell is not a valid polygon"
    total = sum(c.area for c in cells)
    union = shapely.union_all(cells)
    assert abs(union.area - total) <= rel_tol * polygon.area, "6: cells overlap"
    assert abs(total - polygon.area) <= rel_tol * polygon.area, (
        "7: cell areas do not sum to the area"
    )
    assert union.symmetric_difference(polygon).area <= rel_tol * polygon.area, "7: union differs"


def check_monotone(cell: Polygon, sweep_angle_rad: float, samples: int = 64) -> None:
    """8: every line along the passes' direction meets the cell in at most one interval."""
    c, s = math.cos(sweep_angle_rad), math.sin(sweep_angle_rad)
    xy = np.asarray(cell.exterior.coords)
    across = xy @ np.array([-s, c])  # coordinate across the passes
    along = xy @ np.array([c, s])
    lo, hi = across.min(), across.max()
    span = along.max() - along.min() + 1.0
    for t in np.linspace(lo, hi, samples + 2)[1:-1]:
        p0 = np.array([-s, c]) * t + np.array([c, s]) * (along.min() - span)
        p1 = p0 + np.array([c, s]) * 3 * span
        hit = cell.intersection(LineString([p0, p1]))
        pieces = [g for g in getattr(hit, "geoms", [hit]) if g.length > 1e-6]
        assert len(pieces) <= 1, f"8: a line meets the cell in {len(pieces)} intervals"
