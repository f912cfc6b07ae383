"""Shortest Dubins paths (forward-only, bounded curvature) between planar poses.

Every pose pair is first put in canonical form: translated so the start is at the origin,
rotated so the end lies on the +x axis, and scaled to unit turning radius. The pair is then
``(d, alpha, beta)``: the distance and the two headings relative to the joining line. A word
(LSL, RSR, LSR, RSL, RLR, LRL) has closed-form segment lengths ``(t, p, q)`` in that frame; the
right-first words are the mirror images (``alpha, beta -> -alpha, -beta``) of the left-first
ones, so only three sets of formulas exist. Lengths are ``radius * (t + p + q)``.

Each CCC word takes the solution whose middle arc exceeds pi; the other one is never
shortest (Dubins 1957), which the tests confirm against an oracle that keeps both. Near the
two word boundaries (touching circles, CCC centres 4 apart) a small band is treated as the
exact boundary, so rounding noise cannot turn an arc of 0 into a full loop.

``dubins_length_matrix`` is the planner's hot kernel (all exits x all entries): plain numpy on
cache-sized blocks of pairs, spread over threads (numpy releases the GIL in its loops). numba
was tried and was no faster here: the time goes into atan2, which numpy already vectorises.
Headings are radians CCW from +x, as everywhere in :mod:`mission_planner.coverage`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from mission_planner.coverage.types import TRANSIT, Arc, Kind, Pose, Segment, Straight
from mission_planner.errors import InvalidOption

__all__ = [
    "WORDS",
    "dubins_length_matrix",
    "dubins_lengths",
    "dubins_path",
    "dubins_path_batch",
    "dubins_paths",
]

WORDS: tuple[str, ...] = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")
"""The six Dubins words, in the order the kernels evaluate them."""

_TWO_PI = 2.0 * math.pi
# An angle this close below 2*pi is a rounding error of 0 (e.g. a straight pass to a pose
# dead ahead): without the snap it would add a spurious full loop.
_ANGLE_SNAP = 1e-9
# Band (in squared unit-radius distance) around the two word boundaries where rounding decides:
# circles that touch (LSR/RSL with a straight of length 0) and CCC centres exactly 4 apart.
# Inside it the boundary is taken as exact (p = 0, resp. a straight-through middle circle).
# Without it a rounding error of 1e-16 turns into an angle error of ~1e-8 through the square
# root, which can wrap an arc of 0 into a full loop. Cost: a built path that falls in the band
# may miss the end pose by up to ~sqrt(_BOUNDARY_TOL) * radius (3e-5 r).
_BOUNDARY_TOL = 1e-9
# Pairs per block in dubins_length_matrix: the temporaries (~50 arrays) then fit in L2 cache.
_BLOCK_PAIRS = 32_768
# Pieces shorter than this fraction of the radius are left out of built paths.
_DROP_UNIT = 1e-12


def _check_radius(radius_m: float) -> float:
    r = float(radius_m)
    if not (math.isfinite(r) and r >= 0.0):
        raise InvalidOption(
            f"Dubins turning radius_m must be a finite number >= 0, got {radius_m!r}"
        )
    return r


def _as_poses(name: str, a: np.ndarray) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must be an (n, 3) array of x, y, heading; got shape {arr.shape}")
    return arr


def _mod2pi(x: np.ndarray) -> np.ndarray:
    """``x`` reduced to [0, 2*pi); values within the snap below a multiple of 2*pi give 0."""
    # Shifting by the snap before flooring sends those values to [-snap, 0), clipped to 0.
    # (np.mod plus np.where is ~4x slower, and this is the kernel's most frequent operation.)
    turns = np.floor((x + _ANGLE_SNAP) * (1.0 / _TWO_PI))
    return np.maximum(x - _TWO_PI * turns, 0.0)


def _left_words(
    d: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    sa: np.ndarray,
    ca: np.ndarray,
    sb: np.ndarray,
    cb: np.ndarray,
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]]:
    """Yield ``(t, p, q, feasible)`` for LSL, LSR, LRL of canonical pairs (None: always feasible).

    Unit radius, start at (0, 0) heading ``a``, end at (d, 0) heading ``b``; ``sa`` is sin(a)
    and so on. Circle centres: start left (-sa, ca), end left (d - sb, cb), end right
    (d + sb, -cb).
    """
    # LSL: outer tangent between the two left circles; the straight is parallel to the
    # centre line, so its heading is the centre line's direction.
    vx, vy = d + sa - sb, cb - ca
    centre = np.sqrt(vx * vx + vy * vy)
    phi = np.arctan2(vy, vx)
    yield _mod2pi(phi - a), centre, _mod2pi(b - phi), None

    # LSR: inner tangent from the start's left circle to the end's right circle; the straight
    # is the centre line turned left by atan2(2, p).
    wx, wy = d + sa + sb, -ca - cb
    excess = wx * wx + wy * wy - 4.0  # centre distance^2 - 2^2 = p^2
    p = np.where(excess > _BOUNDARY_TOL, np.sqrt(np.maximum(excess, 0.0)), 0.0)
    psi = np.arctan2(wy * p + 2.0 * wx, wx * p - 2.0 * wy)
    yield _mod2pi(psi - a), p, _mod2pi(psi - b), excess >= -_BOUNDARY_TOL

    # LRL: a right circle tangent to both left circles (centres 4 apart at most). Its centre
    # sits at angle g = acos(L / 4) to the left of the centre line; the middle arc is pi + 2g.
    beyond = centre * centre - 16.0
    g = np.where(beyond < -_BOUNDARY_TOL, np.arccos(np.minimum(centre * 0.25, 1.0)), 0.0)
    psi = phi + g + 0.5 * math.pi  # heading where the first arc meets the middle one
    p = math.pi + 2.0 * g
    yield _mod2pi(psi - a), p, _mod2pi(b - psi + p), beyond <= _BOUNDARY_TOL


def _with_trig(poses: np.ndarray) -> np.ndarray:
    """(..., 5) array of x, y, heading, cos(heading), sin(heading)."""
    h = poses[..., 2]
    return np.concatenate([poses, np.cos(h)[..., None], np.sin(h)[..., None]], axis=-1)


def _canonical(starts: np.ndarray, ends: np.ndarray, radius_m: float) -> tuple[np.ndarray, ...]:
    """``(d, alpha, beta, sin alpha, cos alpha, sin beta, cos beta)`` of broadcast pose pairs.

    The start goes to the origin, the end onto +x, the radius to 1. ``starts``/``ends`` come
    from :func:`_with_trig`, so the sines follow from angle-difference identities, not trig.
    """
    dx = (ends[..., 0] - starts[..., 0]) * (1.0 / radius_m)
    dy = (ends[..., 1] - starts[..., 1]) * (1.0 / radius_m)
    d = np.sqrt(dx * dx + dy * dy)
    theta = np.arctan2(dy, dx)  # 0 for coincident points, which is as good as any
    safe = np.where(d > 0.0, d, 1.0)
    ct = np.where(d > 0.0, dx / safe, 1.0)
    st = dy / safe
    c0, s0, c1, s1 = starts[..., 3], starts[..., 4], ends[..., 3], ends[..., 4]
    return (
        d,
        starts[..., 2] - theta,
        ends[..., 2] - theta,
        s0 * ct - c0 * st,
        c0 * ct + s0 * st,
        s1 * ct - c1 * st,
        c1 * ct + s1 * st,
    )


def _all_words(
    d: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    sa: np.ndarray,
    ca: np.ndarray,
    sb: np.ndarray,
    cb: np.ndarray,
) -> Iterator[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]]:
    """Yield ``(word, t, p, q, feasible)`` for all six words, in :data:`WORDS` order."""
    lsl, lsr, lrl = _left_words(d, a, b, sa, ca, sb, cb)
    rsr, rsl, rlr = _left_words(d, -a, -b, -sa, ca, -sb, cb)  # mirror images
    for word, res in zip(WORDS, (lsl, rsr, lsr, rsl, rlr, lrl), strict=True):
        yield (word, *res)


def _min_unit_length(*canonical: np.ndarray) -> np.ndarray:
    best = np.full(np.shape(canonical[0]), np.inf)
    for _, t, p, q, ok in _all_words(*canonical):
        total = t + p + q
        np.minimum(best, total if ok is None else np.where(ok, total, np.inf), out=best)
    return best


def dubins_lengths(starts: np.ndarray, ends: np.ndarray, radius_m: float) -> np.ndarray:
    """Shortest Dubins path length from ``starts[i]`` to ``ends[i]`` (metres), shape (n,).

    ``starts`` and ``ends`` are (n, 3) arrays of x, y, heading. Radius 0 means the vehicle can
    turn on the spot, so the length is the Euclidean distance.
    """
    r = _check_radius(radius_m)
    s, e = _as_poses("starts", starts), _as_poses("ends", ends)
    if s.shape != e.shape:
        raise ValueError(f"starts and ends must have the same shape, got {s.shape} and {e.shape}")
    if r == 0.0:
        return np.hypot(e[:, 0] - s[:, 0], e[:, 1] - s[:, 1])
    s, e = _with_trig(s), _with_trig(e)
    out = np.empty(len(s))
    for i in range(0, len(s), _BLOCK_PAIRS):  # cache-sized blocks: faster, bounded memory
        block = slice(i, i + _BLOCK_PAIRS)
        out[block] = r * _min_unit_length(*_canonical(s[block], e[block], r))
    return out


def dubins_length_matrix(
    exits: np.ndarray,
    entries: np.ndarray,
    radius_m: float,
    *,
    max_chunk: int = 2_000_000,
    workers: int | None = None,
) -> np.ndarray:
    """All-pairs shortest Dubins lengths (metres), ``out[i, j]`` from exit i to entry j.

    ``exits`` is (m, 3), ``entries`` (k, 3); the result is (m, k) float64 and equals
    :func:`dubins_lengths` pair by pair. At most ``max_chunk`` pairs are evaluated at once,
    which bounds the temporary memory; the blocks are also kept cache-sized (a few 10^4 pairs),
    which is several times faster than large ones. numpy releases the GIL inside its loops, so
    blocks run on ``workers`` threads (default: one per CPU; 1 = serial).
    """
    r = _check_radius(radius_m)
    x = _with_trig(_as_poses("exits", exits))
    e = _with_trig(_as_poses("entries", entries))
    if max_chunk < 1:
        raise InvalidOption(f"max_chunk must be >= 1, got {max_chunk}")
    if workers is not None and workers < 1:
        raise InvalidOption(f"workers must be >= 1 (or None for one per CPU), got {workers}")
    m, k = len(x), len(e)
    out = np.empty((m, k), dtype=np.float64)
    chunk = min(max_chunk, _BLOCK_PAIRS)
    cols = max(1, min(k, chunk))
    rows = max(1, chunk // cols)

    def fill(corner: tuple[int, int]) -> None:
        i0, j0 = corner
        xs = x[i0 : i0 + rows, None, :]
        es = e[None, j0 : j0 + cols, :]
        if r == 0.0:
            block = np.hypot(es[..., 0] - xs[..., 0], es[..., 1] - xs[..., 1])
        else:
            block = r * _min_unit_length(*_canonical(xs, es, r))
        out[i0 : i0 + rows, j0 : j0 + cols] = block

    corners = [(i0, j0) for i0 in range(0, m, rows) for j0 in range(0, k, cols)]
    n_threads = min(workers or os.cpu_count() or 1, len(corners))
    if n_threads <= 1:
        for corner in corners:
            fill(corner)
    else:
        with ThreadPoolExecutor(n_threads) as pool:
            list(pool.map(fill, corners))  # list() re-raises any worker's exception
    return out


def _build(
    start: Pose, word: str, tpq: tuple[float, float, float], radius_m: float, kind: Kind
) -> tuple[Segment, ...]:
    """Chain the word's pieces from ``start``, dropping empty ones (merging the two arcs of a
    CSC word whose straight vanished and whose turns agree: they lie on one circle)."""
    segs: list[Segment] = []
    for letter, unit_len in zip(word, tpq, strict=True):
        if unit_len <= _DROP_UNIT:
            continue
        prev = segs[-1] if segs else None
        pose = prev.end if prev is not None else start
        if letter == "S":
            segs.append(Straight(pose, unit_len * radius_m, kind))
            continue
        turn = 1 if letter == "L" else -1
        if isinstance(prev, Arc) and prev.turn == turn:
            segs[-1] = Arc(prev.start, radius_m, turn, prev.angle_rad + unit_len, kind)
        else:
            segs.append(Arc(pose, radius_m, turn, unit_len, kind))
    return tuple(segs)


def dubins_paths(
    start: Pose, end: Pose, radius_m: float, kind: Kind = TRANSIT
) -> list[tuple[float, tuple[Segment, ...]]]:
    """Every feasible Dubins word from ``start`` to ``end`` as ``(length_m, segments)``, shortest
    first (4 to 6 entries; at degenerate poses two words can give the same path).

    Callers need the alternates when the shortest path leaves the allowed area. Zero-length
    pieces are dropped, so identical poses give an empty segment tuple. With radius 0 there is
    one answer: a straight from the start position towards the end (the headings at both ends
    change on the spot).
    """
    r = _check_radius(radius_m)
    if r == 0.0:
        dx, dy = end.x_m - start.x_m, end.y_m - start.y_m
        dist = math.hypot(dx, dy)
        if dist == 0.0:
            return [(0.0, ())]
        return [(dist, (Straight(Pose(start.x_m, start.y_m, math.atan2(dy, dx)), dist, kind),))]
    pair = _canonical(_with_trig(start.as_array()[None]), _with_trig(end.as_array()[None]), r)
    found: list[tuple[float, tuple[Segment, ...]]] = []
    for word, t, p, q, ok in _all_words(*pair):
        if ok is None or ok[0]:
            tpq = (float(t[0]), float(p[0]), float(q[0]))
            found.append((r * sum(tpq), _build(start, word, tpq, r, kind)))
    found.sort(key=lambda item: item[0])
    return found


def dubins_path(
    start: Pose, end: Pose, radius_m: float, kind: Kind = TRANSIT
) -> tuple[Segment, ...]:
    """The shortest Dubins path from ``start`` to ``end`` as Arc/Straight pieces tagged ``kind``.

    Zero-length pieces are dropped (identical poses give an empty tuple).
    """
    return dubins_path_batch([start], [end], radius_m, kind)[0]


def dubins_path_batch(
    starts: list[Pose], ends: list[Pose], radius_m: float, kind: Kind = TRANSIT
) -> list[tuple[Segment, ...]]:
    """``dubins_path`` for many pairs at once: the words are solved vectorised, only the
    shortest is built (a tour's transits: thousands of pairs, 20x faster than one by one)."""
    r = _check_radius(radius_m)
    if r == 0.0 or not starts:  # one answer per pair: the straight towards the end
        return [dubins_paths(a, b, r, kind)[0][1] for a, b in zip(starts, ends, strict=True)]
    s = _with_trig(np.array([p.as_array() for p in starts]))
    e = _with_trig(np.array([p.as_array() for p in ends]))
    words = list(_all_words(*_canonical(s, e, r)))
    totals = np.stack(
        [t + p + q if ok is None else np.where(ok, t + p + q, np.inf) for _, t, p, q, ok in words]
    )
    best = np.argmin(totals, axis=0)  # the first shortest in WORDS order, as dubins_path
    out = []
    for i, w in enumerate(best):
        word, t, p, q, _ = words[w]
        out.append(_build(starts[i], word, (float(t[i]), float(p[i]), float(q[i])), r, kind))
    return out
