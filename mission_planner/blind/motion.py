"""One blind motion: the safe-action test, its certainly covered region, and the coverage bound.

A state set is a segment [p, q] of one C-space edge, p on the edge's start side. Commanding
heading u, the robot drives along some heading in [u - θ, u + θ] until it bumps. The extreme
trajectories are the *left* ray (from p at u + θ, landing at q') and the *right* ray (from q
at u - θ, landing at p'). If both land on one edge and the quadrilateral p q p' q' holds no
other piece of the boundary, every trajectory stays in it and lands on [p', q'].

Covered region (thesis Theorem 2): every trajectory crosses any chord of that quadrilateral
from its left side to its right side, so a disk of radius r that meets both extreme
trajectories meets every trajectory. The region is Stad(p, q', r) ∩ Stad(q, p', r), the stadia
around the two *extreme trajectories*. (The issue's text writes Stad(p, p') ∩ Stad(q, q') with
p' landing from q: those are the quadrilateral's diagonals, which over-claim; see the tests.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from mission_planner.blind.cspace import Boundary
from mission_planner.blind.rays import shoot_ray

__all__ = [
    "Motion",
    "bound_distance",
    "coverable_region",
    "motion_ccr",
    "motion_ccrs",
    "predict_motion",
]


@dataclass(frozen=True)
class Motion:
    """A motion from state [p, q] on ``edge``: where its extreme rays land, and if it is safe."""

    p: tuple[float, float]
    q: tuple[float, float]
    action_rad: float
    land_left: tuple[float, float]  # q' = shoot(p, u + θ)
    land_right: tuple[float, float]  # p' = shoot(q, u - θ)
    target_edge: int
    safe: bool
    reason: str


def predict_motion(
    boundary: Boundary,
    p: np.ndarray,
    q: np.ndarray,
    edge: int,
    action_rad: float,
    theta_rad: float,
    *,
    eps: float | None = None,
) -> Motion:
    """Shoot the extreme rays of one action and test it for safety (the thesis's 5.2 test).

    The graph builder runs the same test in bulk; this scalar form is the reference the
    tests compare it with.
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    eps = 1e-9 * boundary.scale if eps is None else eps
    normal = boundary.angle[edge] + math.pi / 2
    off = (action_rad - normal + math.pi) % (2 * math.pi) - math.pi
    hits = shoot_ray(
        boundary,
        np.stack([p, q]),
        np.array([action_rad + theta_rad, action_rad - theta_rad]),
        skip=edge,
    )
    left, right = hits.point[0], hits.point[1]

    def out(safe: bool, reason: str) -> Motion:
        return Motion(
            (float(p[0]), float(p[1])),
            (float(q[0]), float(q[1])),
            float(action_rad),
            (float(left[0]), float(left[1])),
            (float(right[0]), float(right[1])),
            int(hits.edge[0]),
            safe,
            reason,
        )

    if abs(off) + theta_rad >= math.pi / 2:
        return out(False, "some heading of the cone does not leave the wall")
    if hits.edge[0] < 0 or hits.edge[0] != hits.edge[1]:
        return out(False, "the extreme rays land on different edges")
    tgt = int(hits.edge[0])
    a, b = boundary.a[tgt], boundary.b[tgt]
    for pt in (left, right):
        if min(np.hypot(*(pt - a)), np.hypot(*(pt - b))) <= 10 * eps:
            return out(False, "a landing point is on a vertex of C")
    quad = shapely.Polygon([p, q, right, left]).buffer(eps, join_style="mitre")
    tree_hits = shapely.STRtree(boundary.lines()).query(quad, predicate="intersects")
    others = [int(k) for k in np.atleast_1d(tree_hits) if int(k) not in (edge, tgt)]
    if others:
        return out(False, f"the quadrilateral meets boundary edge {others[0]}")
    return out(True, "safe")


def motion_ccr(
    p: np.ndarray,
    q: np.ndarray,
    land_left: np.ndarray,
    land_right: np.ndarray,
    radius_m: float,
    *,
    quad_segs: int = 8,
) -> Polygon:
    """Certainly covered region of one safe motion: Stad(p, q', r) ∩ Stad(q, p', r).

    The buffers' chords lie inside the true stadia, so the polygon is a subset of the exact
    region and convex: checking its vertices checks all of it.
    """
    return motion_ccrs(
        np.asarray(p, float)[None],
        np.asarray(q, float)[None],
        np.asarray(land_left, float)[None],
        np.asarray(land_right, float)[None],
        radius_m,
        quad_segs=quad_segs,
    )[0]


def motion_ccrs(
    p: np.ndarray,
    q: np.ndarray,
    land_left: np.ndarray,
    land_right: np.ndarray,
    radius_m: float,
    *,
    quad_segs: int = 8,
) -> np.ndarray:
    """Vectorised :func:`motion_ccr` over (n, 2) arrays; returns an array of n polygons."""
    left = shapely.linestrings(np.stack([p, land_left], axis=1))
    right = shapely.linestrings(np.stack([q, land_right], axis=1))
    sl = shapely.buffer(left, radius_m, quad_segs=quad_segs)
    sr = shapely.buffer(right, radius_m, quad_segs=quad_segs)
    return shapely.intersection(sl, sr)


def bound_distance(radius_m: float, theta_rad: float) -> float:
    """Thesis Theorem 3: points farther than r (tan θ + 1) / tan θ from the walls are never
    certainly covered (the cone from any start spreads wider than the robot beyond it)."""
    t = math.tan(theta_rad)
    return radius_m * (t + 1.0) / t


def coverable_region(environment: Polygon, radius_m: float, theta_rad: float) -> Polygon:
    """The part of W within :func:`bound_distance` of W's boundary: all any plan can cover."""
    far = environment.buffer(-bound_distance(radius_m, theta_rad), quad_segs=32)
    return environment.difference(far) if not far.is_empty else environment
