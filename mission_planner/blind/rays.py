"""Ray shooting against the discretised C-space boundary: where a straight drive first bumps.

One vectorised kernel (numpy, rays x edges in chunks) serves planning and simulation alike, so
both see exactly the same walls. The optional candidate set is only a speed-up: rays that find
no hit among the candidates within ``reach`` are shot again against every edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from mission_planner.blind.cspace import Boundary

__all__ = ["RayHits", "candidate_edges", "shoot_ray"]

_CHUNK = 1 << 21  # rays x edges per numpy block: a few tens of MB of temporaries
_S_TOL = 1e-12  # a ray through a vertex hits both edges there, never slips between them


@dataclass(frozen=True)
class RayHits:
    """First hits of n rays: point (n, 2), distance (n,), edge index (n,), -1 / inf if none."""

    point: np.ndarray
    distance: np.ndarray
    edge: np.ndarray


def _shoot(
    a: np.ndarray,
    e: np.ndarray,
    idx: np.ndarray,
    origins: np.ndarray,
    d: np.ndarray,
    skip: np.ndarray,
    t_min: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest hit distance and edge (as an index into ``idx``) for each ray, over edges ``idx``."""
    n = origins.shape[0]
    best_t = np.full(n, np.inf)
    best_e = np.full(n, -1, dtype=np.int64)
    if idx.size == 0 or n == 0:
        return best_t, best_e
    ax, ay = a[idx, 0], a[idx, 1]
    ex, ey = e[idx, 0], e[idx, 1]
    step = max(1, _CHUNK // idx.size)
    for lo in range(0, n, step):
        hi = min(n, lo + step)
        ox = origins[lo:hi, 0:1]
        oy = origins[lo:hi, 1:2]
        dx = d[lo:hi, 0:1]
        dy = d[lo:hi, 1:2]
        wx = ax - ox
        wy = ay - oy
        denom = dx * ey - dy * ex
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (wx * ey - wy * ex) / denom
            s = (wx * dy - wy * dx) / denom
        ok = (denom != 0) & (t > t_min) & (s >= -_S_TOL) & (s <= 1 + _S_TOL)
        ok &= idx[None, :] != skip[lo:hi, None]
        t = np.where(ok, t, np.inf)
        j = np.argmin(t, axis=1)
        tj = t[np.arange(hi - lo), j]
        best_t[lo:hi] = tj
        best_e[lo:hi] = np.where(np.isfinite(tj), idx[j], -1)
    return best_t, best_e


def sweep_region(
    origins: np.ndarray,
    angles: np.ndarray,
    reach: float,
    *,
    axis: np.ndarray | None = None,
    ref_angle: float | None = None,
) -> shapely.Polygon | None:
    """A convex polygon holding every point ``origins[i] + t d(angles[i])`` with t <= ``reach``.

    A box around the origins, oriented along ``axis`` (any axis gives a superset; the wall the
    robots stand on gives a tight one), plus the triangle (0, ρ' d(φ1), ρ' d(φ2)) around the
    arc [φ1, φ2] of headings, ρ' = reach / cos((φ2 - φ1) / 2): their Minkowski sum is the hull
    of the pairwise sums. The arc is measured around ``ref_angle`` (or found by sorting).
    None when the headings fan out too widely for a useful region.
    """
    if not np.isfinite(reach):
        return None
    if ref_angle is None:
        srt = np.sort(np.mod(angles, 2 * np.pi))
        gaps = np.diff(np.concatenate([srt, srt[:1] + 2 * np.pi]))
        k = int(np.argmax(gaps))
        ref_angle = float(srt[(k + 1) % srt.size])
    off = np.mod(angles - ref_angle + np.pi, 2 * np.pi) - np.pi
    start = ref_angle + float(off.min())
    width = float(off.max() - off.min())
    if width >= 0.9 * np.pi:
        return None
    ax = np.array([1.0, 0.0]) if axis is None else np.asarray(axis, dtype=float)
    ax = ax / np.hypot(*ax)
    bx = np.array([-ax[1], ax[0]])
    pa, pb = origins @ ax, origins @ bx
    pad = 1e-12 * (1.0 + float(np.abs(origins).max()))
    a_lo, a_hi = float(pa.min()) - pad, float(pa.max()) + pad
    b_lo, b_hi = float(pb.min()) - pad, float(pb.max()) + pad
    corners = np.array([ax * a + bx * b for a in (a_lo, a_hi) for b in (b_lo, b_hi)])
    rho = reach / np.cos(width / 2) * (1 + 1e-12)
    tri = np.array(
        [
            [0.0, 0.0],
            [rho * np.cos(start), rho * np.sin(start)],
            [rho * np.cos(start + width), rho * np.sin(start + width)],
        ]
    )
    pts = (corners[:, None, :] + tri[None, :, :]).reshape(-1, 2)
    return shapely.convex_hull(shapely.multipoints(pts))


def candidate_edges(
    boundary: Boundary,
    origins: np.ndarray,
    angles: np.ndarray,
    reach: float,
    tree: shapely.STRtree | None = None,
    *,
    axis: np.ndarray | None = None,
    ref_angle: float | None = None,
) -> np.ndarray:
    """Edges that meet the region rays of length ``reach`` can sweep (see :func:`sweep_region`).

    Any edge a ray hits within ``reach`` meets that region, which is what makes the culling
    exact; with no ``tree`` (or a fan of headings too wide) every edge is a candidate.
    """
    region = sweep_region(origins, angles, reach, axis=axis, ref_angle=ref_angle)
    if region is None or tree is None:
        return np.arange(boundary.size)
    grown = region.buffer(1e-9 * boundary.scale, join_style="mitre")
    return np.sort(tree.query(grown, predicate="intersects"))


def shoot_ray(
    boundary: Boundary,
    origins: np.ndarray,
    angles: np.ndarray,
    *,
    skip: np.ndarray | int | None = None,
    candidates: np.ndarray | None = None,
    reach: float = np.inf,
) -> RayHits:
    """First boundary hit of each ray ``origins[i] + t (cos angles[i], sin angles[i])``, t > 0.

    ``skip`` names, per ray, the edge the robot stands on (it would be hit at t = 0).
    With ``candidates`` and a finite ``reach``, hits farther than ``reach`` or not found among
    the candidates are recomputed against all edges, so the answer never depends on the hint.
    """
    origins = np.atleast_2d(np.asarray(origins, dtype=float))
    angles = np.broadcast_to(np.asarray(angles, dtype=float), (origins.shape[0],))
    n = origins.shape[0]
    if skip is None:
        skip_arr = np.full(n, -1, dtype=np.int64)
    else:
        skip_arr = np.broadcast_to(np.asarray(skip, dtype=np.int64), (n,))
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    e = boundary.b - boundary.a
    t_min = 1e-12 * boundary.scale
    all_idx = np.arange(boundary.size)
    if candidates is not None and np.isfinite(reach):
        t, edge = _shoot(boundary.a, e, np.asarray(candidates), origins, d, skip_arr, t_min)
        redo = ~(t <= reach)
        if redo.any():
            t2, e2 = _shoot(boundary.a, e, all_idx, origins[redo], d[redo], skip_arr[redo], t_min)
            t[redo] = t2
            edge[redo] = e2
    else:
        t, edge = _shoot(boundary.a, e, all_idx, origins, d, skip_arr, t_min)
    point = origins + d * np.where(np.isfinite(t), t, np.nan)[:, None]
    return RayHits(point, t, edge)
