"""The motion graph (thesis Algorithms 3 and 4): boundary segments as nodes, safe actions as edges.

Nodes are segments of C-space edges generated in layers (length, max offset, optional corner
distance). A directed edge s -> t carries the action (the middle of the feasible range) that
takes every point of s onto t: both extreme rays land inside t and the quadrilateral between
them holds no other piece of the boundary. The pair test is vectorised over all targets of a
source; the quadrilaterals are checked in bulk against an STRtree of the boundary edges.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from mission_planner.blind.cspace import Boundary
from mission_planner.errors import InvalidOption

__all__ = [
    "THESIS_LAYERS",
    "Layer",
    "MotionGraph",
    "Nodes",
    "build_graph",
    "make_nodes",
    "scaled_layers",
]

ProgressCallback = Callable[[str, float], None]


@dataclass(frozen=True)
class Layer:
    """One layer of node generation: segments of ``length_m``, starts at most ``max_offset_m``
    apart, and (if set) only within ``corner_m`` of an edge end."""

    length_m: float
    max_offset_m: float
    corner_m: float | None = None

    def __post_init__(self) -> None:
        for name in ("length_m", "max_offset_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidOption(f"Layer.{name} must be a finite number > 0, got {v!r}")
        if self.corner_m is not None and not (math.isfinite(self.corner_m) and self.corner_m > 0):
            raise InvalidOption(f"Layer.corner_m must be > 0 or None, got {self.corner_m!r}")

    def scaled(self, factor: float) -> Layer:
        """The same layer for a robot (or environment) ``factor`` times larger."""
        c = None if self.corner_m is None else self.corner_m * factor
        return Layer(self.length_m * factor, self.max_offset_m * factor, c)


#: The thesis's default layers, for a robot of radius 0.3 m.
THESIS_LAYERS: tuple[Layer, ...] = (
    Layer(3.0, 2.0),
    Layer(2.0, 1.0),
    Layer(1.5, 1.0),
    Layer(1.0, 0.5),
    Layer(0.5, 0.375, 2.0),
    Layer(0.25, 0.1, 0.3),
)


def scaled_layers(radius_m: float, layers: Sequence[Layer] = THESIS_LAYERS) -> tuple[Layer, ...]:
    """The layers scaled by r / 0.3 m, the robot the thesis's defaults were tuned for."""
    return tuple(layer.scaled(radius_m / 0.3) for layer in layers)


@dataclass(frozen=True)
class Nodes:
    """N boundary segments: edge index, ends p (edge-start side) and q, and their layer."""

    edge: np.ndarray  # (N,)
    p: np.ndarray  # (N, 2)
    q: np.ndarray  # (N, 2)
    layer: np.ndarray  # (N,) index into the layers; -1 for start nodes

    @property
    def size(self) -> int:
        return int(self.edge.shape[0])

    @property
    def length(self) -> np.ndarray:
        return np.hypot(*(self.q - self.p).T)


def _margin(boundary: Boundary, radius_m: float) -> float:
    """How far node ends stay from C's vertices, so a landing never touches a corner."""
    return max(1e-3 * radius_m, 1e-5 * boundary.scale)


def make_nodes(
    boundary: Boundary,
    layers: Sequence[Layer],
    radius_m: float,
    *,
    extra: Sequence[tuple[int, float, float]] = (),
) -> Nodes:
    """Generate the node segments of every layer on every edge (Algorithm 3), deduplicated.

    ``extra`` adds segments given as (edge, start arc length, end arc length), e.g. the start
    node; they come first, in the order given.
    """
    m = _margin(boundary, radius_m)
    rows: list[tuple[int, float, float, int]] = [(e, s0, s1, -1) for e, s0, s1 in extra]
    for k, layer in enumerate(layers):
        for e in range(boundary.size):
            length = float(boundary.length[e])
            usable = length - 2 * m
            if usable < layer.length_m:
                continue
            n = math.ceil((usable - layer.length_m) / layer.max_offset_m - 1e-9) + 1
            starts = np.linspace(m, length - m - layer.length_m, n) if n > 1 else np.array([m])
            if layer.corner_m is not None:
                near = (starts <= layer.corner_m) | (
                    length - (starts + layer.length_m) <= layer.corner_m
                )
                starts = starts[near]
            rows.extend((e, float(s), float(s) + layer.length_m, k) for s in starts)
    seen: set[tuple[int, int, int]] = set()
    keep = []
    quantum = 1e-9 * boundary.scale
    for row in rows:
        key = (row[0], round(row[1] / quantum), round(row[2] / quantum))
        if key not in seen:
            seen.add(key)
            keep.append(row)
    edge = np.array([r[0] for r in keep], dtype=np.int64)
    s0 = np.array([r[1] for r in keep])
    s1 = np.array([r[2] for r in keep])
    a = boundary.a[edge]
    u = boundary.unit[edge]
    return Nodes(
        edge, a + u * s0[:, None], a + u * s1[:, None], np.array([r[3] for r in keep], np.int64)
    )


@dataclass(frozen=True)
class MotionGraph:
    """Nodes plus E safe edges: source, target, action, and where the extreme rays land."""

    nodes: Nodes
    theta_rad: float
    src: np.ndarray  # (E,)
    dst: np.ndarray  # (E,)
    action_rad: np.ndarray  # (E,) commanded heading, CCW from +x
    land_left: np.ndarray  # (E, 2) q' = landing of the ray from p at u + θ
    land_right: np.ndarray  # (E, 2) p' = landing of the ray from q at u - θ
    target_edge: np.ndarray  # (E,) boundary edge the robot lands on
    pairs_tested: int
    quads_tested: int

    @property
    def size(self) -> int:
        return int(self.src.shape[0])

    def out_csr(self) -> tuple[np.ndarray, np.ndarray]:
        """(offsets, edge ids) of the out-edges of each node, for breadth-first search."""
        return _csr(self.src, self.nodes.size)

    def in_csr(self) -> tuple[np.ndarray, np.ndarray]:
        """(offsets, edge ids) of the in-edges of each node."""
        return _csr(self.dst, self.nodes.size)


def _csr(keys: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(keys, kind="stable")
    counts = np.bincount(keys, minlength=n)
    offsets = np.concatenate([[0], np.cumsum(counts)])
    return offsets, order


def _line_hit(
    origin: np.ndarray, ang: np.ndarray, a: np.ndarray, unit: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Where rays meet the lines a + s unit: the arc length s along the line and the point
    (s is NaN where the line is behind the ray or parallel to it)."""
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    w = a - origin
    denom = d[..., 0] * unit[..., 1] - d[..., 1] * unit[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * unit[..., 1] - w[..., 1] * unit[..., 0]) / denom
        s = (w[..., 0] * d[..., 1] - w[..., 1] * d[..., 0]) / denom
    s = np.where(t > 0, s, np.nan)
    return s, origin + d * t[..., None]


def build_graph(
    boundary: Boundary,
    nodes: Nodes,
    theta_rad: float,
    *,
    wall_margin_rad: float = 1e-3,
    progress: ProgressCallback | None = None,
) -> MotionGraph:
    """All safe edges between the nodes for disturbance bound ``theta_rad`` (Algorithm 4).

    For each source [p, q] and target [c, d]: the actions whose left ray (from p at u + θ) and
    right ray (from q at u - θ) both meet [c, d] form an interval; with every heading of the
    cone at least ``wall_margin_rad`` off the source wall, its middle is the candidate action.
    The candidate is kept when its quadrilateral p q p' q' is clear of every other boundary
    edge (an STRtree query on the quadrilateral grown by 1e-9 of the environment's size).
    """
    if not (0 < theta_rad < math.pi / 4):
        raise InvalidOption(f"theta_max must be in (0°, 45°), got {math.degrees(theta_rad)}°")
    n = nodes.size
    ne = nodes.edge
    unit = boundary.unit[ne]  # (N, 2)
    normal = np.stack([-unit[:, 1], unit[:, 0]], axis=1)  # C lies on the left
    eps = 1e-9 * boundary.scale
    front = 1e-9 * boundary.scale
    lo_wall = theta_rad + wall_margin_rad
    hi_wall = math.pi - theta_rad - wall_margin_rad
    seg_a = boundary.a

    cand_src: list[np.ndarray] = []
    cand_dst: list[np.ndarray] = []
    cand_u: list[np.ndarray] = []
    pairs = 0
    for i in range(n):
        p, q = nodes.p[i], nodes.q[i]
        ui, ni = unit[i], normal[i]
        # Targets strictly in front of the source wall, and the source in front of theirs.
        rel_c = nodes.p - p
        rel_d = nodes.q - p
        rel_cq = nodes.p - q
        rel_dq = nodes.q - q
        hc = rel_c @ ni
        hd = rel_d @ ni
        hcq = hc - (q - p) @ ni  # the same heights seen from q (p and q share the wall line)
        hdq = hd - (q - p) @ ni
        sp = np.einsum("ij,ij->i", p[None] - nodes.p, normal)
        sq = np.einsum("ij,ij->i", q[None] - nodes.p, normal)
        ok = (ne != ne[i]) & (hc > front) & (hd > front) & (sp > front) & (sq > front)
        idx = np.flatnonzero(ok)
        pairs += idx.size
        if idx.size == 0:
            continue
        ang_pc = np.arctan2(hc[idx], rel_c[idx] @ ui)
        ang_pd = np.arctan2(hd[idx], rel_d[idx] @ ui)
        ang_qc = np.arctan2(hcq[idx], rel_cq[idx] @ ui)
        ang_qd = np.arctan2(hdq[idx], rel_dq[idx] @ ui)
        lo = np.maximum.reduce(
            [np.minimum(ang_pc, ang_pd) - theta_rad, np.minimum(ang_qc, ang_qd) + theta_rad]
        )
        hi = np.minimum.reduce(
            [np.maximum(ang_pc, ang_pd) - theta_rad, np.maximum(ang_qc, ang_qd) + theta_rad]
        )
        lo = np.maximum(lo, lo_wall)
        hi = np.minimum(hi, hi_wall)
        good = hi - lo > 1e-9
        if not good.any():
            continue
        local = 0.5 * (lo[good] + hi[good])
        cand_src.append(np.full(int(good.sum()), i, dtype=np.int64))
        cand_dst.append(idx[good])
        cand_u.append(boundary.angle[ne[i]] + local)
        if progress is not None and i % 200 == 0:
            progress("action ranges", (i + 1) / n)
    if not cand_src:
        return _empty_graph(nodes, theta_rad, pairs)
    src = np.concatenate(cand_src)
    dst = np.concatenate(cand_dst)
    u = np.concatenate(cand_u)

    # Where the extreme rays meet the target's line (exact when the quadrilateral is clear).
    te = ne[dst]
    s_left, left = _line_hit(nodes.p[src], u + theta_rad, seg_a[te], boundary.unit[te])
    s_right, right = _line_hit(nodes.q[src], u - theta_rad, seg_a[te], boundary.unit[te])
    tgt_s0 = np.einsum("ij,ij->i", nodes.p[dst] - seg_a[te], boundary.unit[te])
    tgt_s1 = np.einsum("ij,ij->i", nodes.q[dst] - seg_a[te], boundary.unit[te])
    # Strictly inside the target node: the next motion assumes the state lies within it.
    inside = (
        (np.minimum(s_left, s_right) >= tgt_s0)
        & (np.maximum(s_left, s_right) <= tgt_s1)
        & np.isfinite(s_left)
        & np.isfinite(s_right)
    )
    keep = np.flatnonzero(inside)
    src, dst, u, left, right, te = src[keep], dst[keep], u[keep], left[keep], right[keep], te[keep]

    tree = shapely.STRtree(boundary.lines())
    clear = np.ones(src.size, dtype=bool)
    block = 100_000
    for lo_i in range(0, src.size, block):
        hi_i = min(src.size, lo_i + block)
        sl = slice(lo_i, hi_i)
        coords = np.stack([nodes.p[src[sl]], nodes.q[src[sl]], right[sl], left[sl]], axis=1)
        # Grown by eps (mitred), so an edge missing the exact quadrilateral by float noise
        # still counts as in the way; "intersects" on prepared polygons is much faster than
        # "dwithin" on these long quadrilaterals.
        quads = shapely.buffer(shapely.polygons(coords), eps, join_style="mitre")
        qi, si = tree.query(quads, predicate="intersects")
        own = (si == ne[src[sl]][qi]) | (si == te[sl][qi])
        bad = np.unique(qi[~own])
        clear[lo_i + bad] = False
        if progress is not None:
            progress("quadrilaterals", hi_i / src.size)
    quads_tested = int(src.size)
    k = np.flatnonzero(clear)
    return MotionGraph(
        nodes,
        float(theta_rad),
        src[k],
        dst[k],
        u[k],
        left[k],
        right[k],
        te[k],
        pairs,
        quads_tested,
    )


def _empty_graph(nodes: Nodes, theta_rad: float, pairs: int) -> MotionGraph:
    z = np.zeros(0, dtype=np.int64)
    z2 = np.zeros((0, 2))
    return MotionGraph(nodes, float(theta_rad), z, z, np.zeros(0), z2, z2, z, pairs, 0)
