"""Monte Carlo check of the guarantee: run a plan many times under random and extremal errors.

Each run starts at the start point and, for every action, drives along the commanded heading
plus a disturbance in [-θ, +θ] until :func:`shoot_ray` reports a bump, on the same discretised
C-space boundary the planner used. Two things must hold in every run and every step:

* the landing lies on the predicted landing segment [p', q'] of that motion (so the state never
  leaves the node the next motion assumes), and
* the trajectory passes within r of every vertex of the motion's covered-region polygon. That
  polygon is convex, and so is the set of points within r of a segment, so checking its
  vertices checks all of it: the plan's claimed CCR, the union of these polygons, is covered.

A few runs are also checked the other way round, as a raster: every cell centre inside the
claimed CCR must lie within r of that run's path. Any violation is a geometry bug, not noise.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import shapely

from mission_planner.blind.cspace import Boundary
from mission_planner.blind.graph import MotionGraph
from mission_planner.blind.motion import motion_ccrs
from mission_planner.blind.planner import BlindPlan
from mission_planner.blind.rays import RayHits, candidate_edges, shoot_ray
from mission_planner.errors import InvalidOption

__all__ = ["MODES", "MonteCarloReport", "monte_carlo"]

ProgressCallback = Callable[[str, float], None]

#: Disturbance modes; runs are dealt to them in turn.
MODES: tuple[str, ...] = (
    "uniform",  # uniform in [-θ, θ] each step
    "extreme",  # -θ or +θ at random each step
    "alternating",  # ±θ alternating, with a random period (1-4 steps) and phase per run
    "sticky",  # ±θ, flipping sign with probability 0.05 a step; first two runs never flip
    "adversarial",  # the ±θ landing farther from the predicted segment's middle (90 %)
)


@dataclass(frozen=True)
class MonteCarloReport:
    """Counts of violations (must all be 0) and the worst margins seen."""

    runs: int
    steps: int
    state_violations: int  # (run, step) pairs landing off the predicted segment
    coverage_violations: int  # (run, step) pairs missing a vertex of the motion's CCR
    union_violations: int  # raster cells of the claimed CCR a checked run did not cover
    runs_with_violation: int
    max_state_error_m: float  # worst distance of a landing outside its predicted segment
    max_coverage_excess_m: float  # worst (distance to path - r) over the CCR vertices
    union_runs: int
    modes: dict[str, int] = field(default_factory=dict)

    @property
    def violations(self) -> int:
        return self.state_violations + self.coverage_violations + self.union_violations


def _max_seg_dist2(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per segment a[i] b[i] (n of them), the largest squared distance to the m points.

    |v - a - t ab|^2 with t = clip((v - a).ab / |ab|^2, 0, 1), expanded into two small matrix
    products; coordinates are taken relative to the points' centre, which keeps the rounding
    near 1e-15 of the motion's size.
    """
    c = points.mean(axis=0)
    vt = np.ascontiguousarray((points - c).T)  # (2, m)
    a = a - c
    ab = b - c - a
    l2 = np.einsum("ij,ij->i", ab, ab)[:, None]
    dot = ab @ vt
    dot -= np.einsum("ij,ij->i", a, ab)[:, None]
    t = np.divide(dot, l2, out=np.zeros_like(dot), where=l2 > 0)
    np.clip(t, 0.0, 1.0, out=t)
    d2 = a @ vt
    d2 *= -2.0
    d2 += np.einsum("ij,ij->i", vt.T, vt.T)[None, :]
    d2 += np.einsum("ij,ij->i", a, a)[:, None]
    dot *= -2.0
    dot += t * l2
    dot *= t
    d2 += dot
    return d2.max(axis=1)


class _Disturbance:
    """Per-run disturbance generators for the modes; every run differs from every other."""

    def __init__(self, runs: int, theta: float, rng: np.random.Generator) -> None:
        self.theta = theta
        self.rng = rng
        self.mode = np.arange(runs) % len(MODES)
        self.period = rng.integers(1, 5, runs)
        self.phase = rng.integers(0, 8, runs)
        self.sign = np.where(rng.random(runs) < 0.5, 1.0, -1.0)
        sticky = np.flatnonzero(self.mode == MODES.index("sticky"))
        self.never_flip = np.zeros(runs, dtype=bool)
        self.never_flip[sticky[:2]] = True
        self.sign[sticky[:2]] = [1.0, -1.0][: sticky[:2].size]
        self.adversarial = self.mode == MODES.index("adversarial")

    def draw(self, step: int) -> np.ndarray:
        n = self.mode.size
        th = self.theta
        out = np.empty(n)
        m = self.mode
        u = m == MODES.index("uniform")
        out[u] = self.rng.uniform(-th, th, int(u.sum()))
        e = (m == MODES.index("extreme")) | self.adversarial
        out[e] = th * np.where(self.rng.random(int(e.sum())) < 0.5, 1.0, -1.0)
        a = m == MODES.index("alternating")
        flip = ((step + self.phase[a]) // self.period[a]) % 2
        out[a] = th * self.sign[a] * np.where(flip == 0, 1.0, -1.0)
        s = m == MODES.index("sticky")
        change = (self.rng.random(n) < 0.05) & s & ~self.never_flip
        self.sign[change] *= -1.0
        out[s] = th * self.sign[s]
        return out


def monte_carlo(
    boundary: Boundary,
    graph: MotionGraph,
    plan: BlindPlan,
    start_xy_m: tuple[float, float],
    start_edge: int,
    radius_m: float,
    *,
    runs: int = 10_000,
    seed: int = 0,
    union_runs: int = 4,
    cell_m: float | None = None,
    ccr_quad_segs: int = 8,
    claim_radius_m: float | None = None,
    coverage_check: str = "first",
    progress: ProgressCallback | None = None,
) -> MonteCarloReport:
    """Simulate ``plan`` ``runs`` times (modes dealt in turn) and count guarantee violations.

    ``ccr_quad_segs`` must match the one the CCR was reported with (8, as in ``motion_ccr``).
    ``claim_radius_m`` builds the claimed regions for another radius than the robot's (only to
    show that the check catches an over-claim).

    ``coverage_check="first"`` tests each motion's region at the first time the plan makes that
    motion, which is exactly the claim "every run covers the whole CCR" (the union of those
    regions); ``"every"`` also re-tests it at every repetition (the per-motion theorem, about
    four times the work on typical plans). Landings are checked at every step either way.
    """
    if coverage_check not in ("first", "every"):
        raise InvalidOption(f"coverage_check must be 'first' or 'every', got {coverage_check!r}")
    if runs < 1:
        raise InvalidOption(f"runs must be >= 1, got {runs}")
    theta = graph.theta_rad
    rng = np.random.default_rng(seed)
    tol = 1e-9 * boundary.scale
    dist_gen = _Disturbance(runs, theta, rng)
    mode_of_run = dist_gen.mode
    # Adversarial runs follow the worst extreme 90 % of the time, so they too differ.
    adv_all = dist_gen.adversarial
    x = np.tile(np.asarray(start_xy_m, dtype=float), (runs, 1))
    on_edge = np.full(runs, start_edge, dtype=np.int64)
    bad_run = np.zeros(runs, dtype=bool)
    state_bad = cover_bad = 0
    worst_state = -math.inf
    worst_cover = -math.inf

    edges = plan.edges
    uniq, inv = np.unique(edges, return_inverse=True)
    src = graph.src[uniq]
    polys = motion_ccrs(
        graph.nodes.p[src],
        graph.nodes.q[src],
        graph.land_left[uniq],
        graph.land_right[uniq],
        radius_m if claim_radius_m is None else claim_radius_m,
        quad_segs=ccr_quad_segs,
    )
    verts = [shapely.get_coordinates(pg) for pg in polys]
    reach_of = (
        1.05
        * np.maximum(
            np.hypot(*(graph.land_left[uniq] - graph.nodes.p[src]).T),
            np.hypot(*(graph.land_right[uniq] - graph.nodes.q[src]).T),
        )
        + 10 * tol
    )
    keep_paths = min(union_runs, runs)
    checked = np.zeros(uniq.size, dtype=bool)
    cull = runs * boundary.size > 20_000  # for very few runs, culling costs more than it saves
    tree = shapely.STRtree(boundary.lines())
    paths = np.zeros((keep_paths, edges.size, 2, 2))

    for k, e in enumerate(edges):
        j = int(inv[k])
        u = float(graph.action_rad[e])
        lo_pt = graph.land_right[e]  # p'
        hi_pt = graph.land_left[e]  # q'
        seg = hi_pt - lo_pt
        seg_len2 = float(seg @ seg)
        axis = boundary.unit[graph.nodes.edge[graph.src[e]]]  # only tightens the culling box
        delta = dist_gen.draw(k)
        adv = np.flatnonzero(adv_all & (rng.random(runs) < 0.9))
        # One shot per step: every run's own heading, plus the other extreme for adversarial
        # runs, which then keep whichever extreme lands farther from the segment's middle.
        heading = u + delta
        delta_other = np.where(delta[adv] > 0, -theta, theta)
        origins = np.concatenate([x, x[adv]])
        angles = np.concatenate([heading, u + delta_other])
        skips = np.concatenate([on_edge, on_edge[adv]])
        cand = (
            candidate_edges(boundary, origins, angles, reach_of[j], tree, axis=axis, ref_angle=u)
            if cull
            else None
        )
        shot = shoot_ray(boundary, origins, angles, skip=skips, candidates=cand, reach=reach_of[j])
        point, hit_edge = shot.point[:runs], shot.edge[:runs]
        if adv.size:
            mid = 0.5 * (lo_pt + hi_pt)
            d_own = np.hypot(*(point[adv] - mid).T)
            d_other = np.hypot(*(shot.point[runs:] - mid).T)
            swap = np.nan_to_num(d_other, nan=np.inf) > np.nan_to_num(d_own, nan=np.inf)
            point[adv[swap]] = shot.point[runs:][swap]
            hit_edge[adv[swap]] = shot.edge[runs:][swap]
        hits = RayHits(point, np.zeros(runs), hit_edge)
        y = hits.point
        # 1. The landing must lie on the predicted segment [p', q'] of the target edge.
        rel = y - lo_pt
        lam = (rel @ seg) / seg_len2
        off_line = np.abs(rel[:, 0] * seg[1] - rel[:, 1] * seg[0]) / math.sqrt(seg_len2)
        outside = np.maximum(np.maximum(-lam, lam - 1.0) * math.sqrt(seg_len2), off_line)
        outside = np.where(np.isfinite(outside), outside, np.inf)
        wrong = (hits.edge != graph.target_edge[e]) | (outside > tol)
        worst_state = max(worst_state, float(outside.max()))
        state_bad += int(wrong.sum())
        bad_run |= wrong
        # 2. The trajectory must pass within r of every vertex of the motion's CCR.
        v = verts[j]
        if v.shape[0] and (coverage_check == "every" or not checked[j]):
            checked[j] = True
            d2 = _max_seg_dist2(v, x, np.where(np.isfinite(y), y, x))
            excess = np.sqrt(np.maximum(d2, 0.0)) - radius_m
            excess = np.where(np.isfinite(y[:, 0]), excess, np.inf)
            worst_cover = max(worst_cover, float(excess.max()))
            miss = excess > tol
            cover_bad += int(miss.sum())
            bad_run |= miss
        y = np.where(np.isfinite(y), y, x)  # no hit at all (only when the claims are broken)
        if keep_paths:
            paths[:, k, 0] = x[:keep_paths]
            paths[:, k, 1] = y[:keep_paths]
        x = y
        on_edge = np.where(hits.edge >= 0, hits.edge, on_edge)
        if progress is not None and (k % 100 == 0 or k == edges.size - 1):
            progress("monte carlo", (k + 1) / edges.size)

    union_bad = 0
    if keep_paths:
        claimed = shapely.union_all(polys[~shapely.is_empty(polys)])
        h = cell_m if cell_m is not None else radius_m / 4
        x0, y0, x1, y1 = claimed.bounds if not claimed.is_empty else (0, 0, 0, 0)
        gx, gy = np.meshgrid(np.arange(x0 + h / 2, x1, h), np.arange(y0 + h / 2, y1, h))
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        pts = pts[shapely.contains_xy(claimed, pts[:, 0], pts[:, 1])]
        points = shapely.points(pts)
        for run in range(keep_paths):
            # Exact point-to-segment distances (GEOS), not a buffered polygon's chords.
            tree = shapely.STRtree(shapely.linestrings(paths[run]))
            near, _ = tree.query(points, predicate="dwithin", distance=radius_m + tol)
            missing = np.ones(pts.shape[0], dtype=bool)
            missing[near] = False
            union_bad += int(missing.sum())
            if missing.any():
                bad_run[run] = True
    modes = {m: int((mode_of_run == i).sum()) for i, m in enumerate(MODES)}
    return MonteCarloReport(
        runs,
        int(edges.size),
        state_bad,
        cover_bad,
        union_bad,
        int(bad_run.sum()),
        worst_state,
        worst_cover,
        keep_paths,
        modes,
    )
