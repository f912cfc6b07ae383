"""Configuration space of a disk robot and its discretised boundary, the walls its centre stops at.

C = points of the environment W at distance >= r from W's boundary (shapely erosion). Its
boundary has straight pieces and circular arcs (around W's reflex corners); the arcs are
replaced by chords once, here, and that one polygon is the world for planning *and* simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon
from shapely.geometry.polygon import orient

from mission_planner.errors import InvalidGeometry, InvalidOption

__all__ = ["Boundary", "CSpace", "configuration_space"]


@dataclass(frozen=True)
class Boundary:
    """The M straight edges of the discretised C-space boundary, C lying to each edge's left.

    Arrays, not objects, because every hot loop (ray shooting, node generation) reads them.
    """

    a: np.ndarray  # (M, 2) edge starts
    b: np.ndarray  # (M, 2) edge ends
    ring: np.ndarray  # (M,) ring index: 0 = exterior, 1.. = holes
    length: np.ndarray = field(init=False)
    unit: np.ndarray = field(init=False)  # (M, 2) unit direction a -> b
    angle: np.ndarray = field(init=False)  # (M,) direction angle, CCW from +x
    scale: float = field(init=False)  # bounding-box diagonal: the yardstick of tolerances

    def __post_init__(self) -> None:
        d = self.b - self.a
        length = np.hypot(d[:, 0], d[:, 1])
        if np.any(length <= 0):
            raise InvalidGeometry("C-space boundary has a zero-length edge")
        pts = np.vstack([self.a, self.b])
        span = pts.max(axis=0) - pts.min(axis=0)
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "unit", d / length[:, None])
        object.__setattr__(self, "angle", np.arctan2(d[:, 1], d[:, 0]))
        object.__setattr__(self, "scale", float(np.hypot(*span)))

    @property
    def size(self) -> int:
        """Number of edges."""
        return int(self.a.shape[0])

    @property
    def vertices(self) -> np.ndarray:
        """(M, 2) every vertex once (rings are closed, so edge starts are all of them)."""
        return self.a

    def lines(self) -> np.ndarray:
        """The edges as shapely LineStrings (for STRtree queries)."""
        return shapely.linestrings(np.stack([self.a, self.b], axis=1))


@dataclass(frozen=True)
class CSpace:
    """The free configuration space of one connected component, and its discretised boundary."""

    environment: Polygon  # W, metres
    radius_m: float
    polygon: Polygon  # C (discretised), oriented: exterior CCW, holes CW
    boundary: Boundary
    quad_segs: int


def _ring_edges(coords: np.ndarray, collinear_tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Edges of a closed ring after dropping repeated and collinear vertices (longer walls)."""
    pts = np.asarray(coords, dtype=float)[:-1]
    keep = np.ones(len(pts), dtype=bool)
    changed = True
    while changed and keep.sum() > 3:
        changed = False
        idx = np.flatnonzero(keep)
        prev_pts = pts[np.roll(idx, 1)]
        cur = pts[idx]
        next_pts = pts[np.roll(idx, -1)]
        d1 = cur - prev_pts
        d2 = next_pts - cur
        n1 = np.hypot(d1[:, 0], d1[:, 1])
        n2 = np.hypot(d2[:, 0], d2[:, 1])
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        dot = d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]
        # A vertex goes if it repeats its predecessor or sits on a straight continuation.
        drop = (n1 <= collinear_tol) | ((np.abs(cross) <= collinear_tol * n1 * n2) & (dot > 0))
        if drop.any():
            # Drop every other candidate so neighbours are re-examined against survivors.
            first = np.flatnonzero(drop)[::2]
            keep[idx[first]] = False
            changed = True
    kept = pts[keep]
    return kept, np.roll(kept, -1, axis=0)


def configuration_space(
    environment: Polygon,
    radius_m: float,
    *,
    start_xy_m: tuple[float, float] | None = None,
    quad_segs: int = 32,
) -> CSpace:
    """Erode ``environment`` by the robot radius and discretise the boundary arcs.

    ``quad_segs`` chords per quarter circle (32: a chord deviates from its arc by < 1e-4 r).
    The component containing (or nearest to) ``start_xy_m`` is kept: the robot cannot leave it.
    """
    if not (isinstance(radius_m, int | float) and math.isfinite(radius_m) and radius_m > 0):
        raise InvalidOption(f"robot radius must be a finite number > 0 m, got {radius_m!r}")
    if quad_segs < 4:
        raise InvalidOption(f"quad_segs must be >= 4, got {quad_segs}")
    if not isinstance(environment, Polygon) or environment.is_empty:
        raise InvalidGeometry("the environment must be one non-empty polygon")
    if not environment.is_valid:
        reason = shapely.is_valid_reason(environment)
        raise InvalidGeometry(f"the environment polygon is invalid ({reason}); repair it first")
    eroded = environment.buffer(-radius_m, quad_segs=quad_segs, join_style="round")
    parts = [g for g in getattr(eroded, "geoms", [eroded]) if not g.is_empty and g.area > 0]
    if not parts:
        raise InvalidGeometry(
            f"no room for a robot of radius {radius_m} m: the environment is nowhere "
            f"{2 * radius_m} m wide; use a smaller --radius"
        )
    if start_xy_m is None:
        part = max(parts, key=lambda g: g.area)
    else:
        pt = Point(start_xy_m)
        part = min(parts, key=lambda g: g.distance(pt))
    if isinstance(part, MultiPolygon):  # pragma: no cover - buffer parts are polygons
        part = max(part.geoms, key=lambda g: g.area)
    part = orient(part, sign=1.0)  # exterior CCW, holes CW: C on the left of every edge
    tol = 1e-12 * max(1.0, math.hypot(*np.subtract(part.bounds[2:], part.bounds[:2])))
    starts, ends, rings = [], [], []
    for k, ring in enumerate([part.exterior, *part.interiors]):
        a, b = _ring_edges(np.asarray(ring.coords), tol)
        starts.append(a)
        ends.append(b)
        rings.append(np.full(len(a), k))
    boundary = Boundary(np.vstack(starts), np.vstack(ends), np.concatenate(rings))
    # The polygon rebuilt from the cleaned rings, so polygon and boundary are the same world.
    ring_coords = [boundary.a[boundary.ring == k] for k in range(len(starts))]
    poly = Polygon(ring_coords[0], ring_coords[1:])
    return CSpace(environment, float(radius_m), poly, boundary, quad_segs)
