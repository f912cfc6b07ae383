"""Shortest Dubins paths (forward-only, bounded curvature) between planar poses.

Coordinates are scaled to unit turning radius, and a pose is kept as its two turning circles
(left and right centre) and its heading. A word (LSL, RSR, LSR, RSL, RLR, LRL) then has
closed-form segment lengths ``(t, p, q)`` from the vector between two of those centres: the
right-first words are the mirror images of the left-first ones (the turn sign flips), so
only three sets of formulas exist. Lengths are ``radius * (t + p + q)``.

Each CCC word takes the solution whose middle arc exceeds pi; the other one is never
shortest (Dubins 1957), which the tests confirm against an oracle that keeps both. Near the
two word boundaries (touching circles, CCC centres 4 apart) a small band is treated as the
exact boundary, so rounding noise cannot turn an arc of 0 into a full loop.

``dubins_length_matrix`` is the planner's hot kernel (all exits x all entries). It is one
numba loop over pairs, run on threads over blocks of rows (it releases the GIL): the time is
in atan2, four per pair, and the CCC words are skipped where the circles are more than 4
apart. On a lake's 1,540 x 1,540 poses that is 0.14 s on 2 cores, against 0.34 s for the
numpy version it replaced (cache-sized blocks of ~50 temporaries, one more atan2 per pair for
the canonical frame). Headings are radians CCW from +x, as everywhere in
:mod:`mission_planner.coverage`.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit

from mission_planner.coverage.types import TRANSIT, Arc, Kind, Pose, Segment, Straight
from mission_planner.errors import InvalidOption

__all__ = [
    "WORDS",
    "dubins_length_matrix",
    "dubins_lengths",
    "dubins_path",
    "dubins_path_batch",
    "dubins_paths",
    "dubins_rows",
    "dubins_word_path",
    "dubins_words",
    "word_rows",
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
# Pairs per thread's block of rows in dubins_length_matrix.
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


def _circles(poses: np.ndarray, radius_m: float) -> np.ndarray:
    """(n, 5) rows of a pose's turning circles in unit-radius coordinates: left centre x, y,
    right centre x, y, and the heading (the kernels' form of a pose)."""
    x, y, h = poses[:, 0] / radius_m, poses[:, 1] / radius_m, poses[:, 2]
    s, c = np.sin(h), np.cos(h)
    return np.column_stack([x - s, y + c, x + s, y - c, h])


@njit(cache=True, inline="always")
def _mod2pi(x: float) -> float:
    """``x`` reduced to [0, 2*pi); values within the snap below a multiple of 2*pi give 0."""
    v = x - _TWO_PI * math.floor((x + _ANGLE_SNAP) * (1.0 / _TWO_PI))
    return v if v > 0.0 else 0.0


@njit(cache=True, inline="always")
def _csc_outer(cx: float, cy: float, h0: float, h1: float, turn: float, tpq: np.ndarray) -> None:
    """LSL (turn 1) or RSR (turn -1): the straight joins same-side circles ``(cx, cy)`` apart,
    parallel to the centre line."""
    phi = math.atan2(cy, cx)
    tpq[0] = _mod2pi(turn * (phi - h0))
    tpq[1] = math.sqrt(cx * cx + cy * cy)
    tpq[2] = _mod2pi(turn * (h1 - phi))


@njit(cache=True, inline="always")
def _csc_inner(cx: float, cy: float, h0: float, h1: float, turn: float, tpq: np.ndarray) -> None:
    """LSR (turn 1) or RSL (turn -1): the inner tangent between opposite circles ``(cx, cy)``
    apart, the centre line turned by atan2(2, p) towards the first turn; none if they overlap."""
    excess = cx * cx + cy * cy - 4.0  # centre distance^2 - 2^2 = p^2
    if excess < -_BOUNDARY_TOL:
        tpq[:] = (np.inf, 0.0, 0.0)
        return
    p = math.sqrt(excess) if excess > _BOUNDARY_TOL else 0.0
    psi = math.atan2(cy * p + turn * 2.0 * cx, cx * p - turn * 2.0 * cy)
    tpq[0] = _mod2pi(turn * (psi - h0))
    tpq[1] = p
    tpq[2] = _mod2pi(turn * (psi - h1))


@njit(cache=True, inline="always")
def _ccc(cx: float, cy: float, h0: float, h1: float, turn: float, tpq: np.ndarray) -> None:
    """LRL (turn 1) or RLR (turn -1): a middle circle tangent to both same-side circles (centres
    4 apart at most), at angle g = acos(L / 4) off the centre line; the middle arc is pi + 2g."""
    c2 = cx * cx + cy * cy
    if c2 - 16.0 > _BOUNDARY_TOL:
        tpq[:] = (np.inf, 0.0, 0.0)
        return
    g = math.acos(min(math.sqrt(c2) * 0.25, 1.0)) if c2 - 16.0 < -_BOUNDARY_TOL else 0.0
    psi = turn * math.atan2(cy, cx) + g + 0.5 * math.pi  # (mirrored) heading into the middle
    p = math.pi + 2.0 * g
    tpq[0] = _mod2pi(psi - turn * h0)
    tpq[1] = p
    tpq[2] = _mod2pi(turn * h1 - psi + p)


@njit(cache=True, inline="always")
def _words(a: np.ndarray, b: np.ndarray, tpq: np.ndarray) -> None:
    """Unit-radius ``(t, p, q)`` of the six words from circles ``a`` to circles ``b`` (rows of
    :func:`_circles`) into ``tpq[k]``, in :data:`WORDS` order; t = inf for an infeasible word."""
    h0, h1 = a[4], b[4]
    _csc_outer(b[0] - a[0], b[1] - a[1], h0, h1, 1.0, tpq[0])  # LSL: left to left
    _csc_outer(b[2] - a[2], b[3] - a[3], h0, h1, -1.0, tpq[1])  # RSR
    _csc_inner(b[2] - a[0], b[3] - a[1], h0, h1, 1.0, tpq[2])  # LSR: left to right
    _csc_inner(b[0] - a[2], b[1] - a[3], h0, h1, -1.0, tpq[3])  # RSL
    _ccc(b[2] - a[2], b[3] - a[3], h0, h1, -1.0, tpq[4])  # RLR: right to right
    _ccc(b[0] - a[0], b[1] - a[1], h0, h1, 1.0, tpq[5])  # LRL


@njit(cache=True, inline="always")
def _shortest(a: np.ndarray, b: np.ndarray, tpq: np.ndarray) -> float:
    _words(a, b, tpq)
    best = np.inf
    for k in range(6):
        best = min(best, tpq[k, 0] + tpq[k, 1] + tpq[k, 2])
    return best


@njit(cache=True, nogil=True)
def _matrix_rows(x: np.ndarray, e: np.ndarray, r: float, out: np.ndarray, i0: int, i1: int):
    """``out[i, j]`` for rows i0..i1: the shortest length from circles x[i] to circles e[j]."""
    tpq = np.empty((6, 3))
    for i in range(i0, i1):
        for j in range(e.shape[0]):
            out[i, j] = r * _shortest(x[i], e[j], tpq)


@njit(cache=True, nogil=True)
def _pair_lengths(s: np.ndarray, e: np.ndarray, r: float) -> np.ndarray:
    tpq = np.empty((6, 3))
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = r * _shortest(s[i], e[i], tpq)
    return out


@njit(cache=True, nogil=True)
def _pair_words(s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """(n, 6, 3) unit ``(t, p, q)`` of every word of every pair (t = inf: infeasible)."""
    out = np.empty((s.shape[0], 6, 3))
    for i in range(s.shape[0]):
        _words(s[i], e[i], out[i])
    return out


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
    return _pair_lengths(_circles(s, r), _circles(e, r), r)


def dubins_words(starts: np.ndarray, ends: np.ndarray, radius_m: float) -> np.ndarray:
    """(n, 6, 3) unit-radius ``(t, p, q)`` of every word (:data:`WORDS` order) of every pair
    of poses (n, 3); t = inf marks an infeasible word. Radius > 0."""
    r = _check_radius(radius_m)
    s, e = _as_poses("starts", starts), _as_poses("ends", ends)
    return _pair_words(_circles(s, r), _circles(e, r))


def dubins_word_path(
    start: Pose, word: int, tpq: tuple[float, float, float], radius_m: float, kind: Kind = TRANSIT
) -> tuple[Segment, ...]:
    """The pieces of word ``WORDS[word]`` with unit lengths ``tpq`` (from :func:`dubins_words`)
    from ``start``, as :func:`dubins_paths` builds them."""
    return _build(start, WORDS[word], tpq, _check_radius(radius_m), kind)


# Turn of each letter of each word, in WORDS order; 0 is the straight.
_WORD_TURNS = np.array(
    [[1, 0, 1], [-1, 0, -1], [1, 0, -1], [-1, 0, 1], [-1, 1, -1], [1, -1, 1]], dtype=np.float64
)


@njit(cache=True, nogil=True)
def word_rows(tpq, word, x, y, h, r, rows):  # pragma: no cover - compiled
    """Write word ``WORDS[word]`` (unit lengths ``tpq``) from pose (x, y, h) at radius ``r``
    into ``rows`` (3, 6) as path rows (:mod:`mission_planner.coverage.segment_rows`); return
    how many. Empty pieces are left out as :func:`dubins_paths` does; two arcs of the same
    turn that meet are kept apart (one circle, the same ground)."""
    m = 0
    for piece in range(3):
        unit = tpq[piece]
        if unit <= _DROP_UNIT:
            continue
        turn = _WORD_TURNS[word, piece]
        rows[m, 1], rows[m, 2], rows[m, 3] = x, y, h
        if turn == 0.0:
            rows[m, 0], rows[m, 4], rows[m, 5] = 0.0, unit * r, 0.0
            x, y = x + unit * r * math.cos(h), y + unit * r * math.sin(h)
        else:
            rows[m, 0], rows[m, 4], rows[m, 5] = 1.0, unit, turn * r
            cx, cy = x - turn * r * math.sin(h), y + turn * r * math.cos(h)
            h = h + turn * unit
            x, y = cx + turn * r * math.sin(h), cy - turn * r * math.cos(h)
        m += 1
    return m


@njit(cache=True, nogil=True)
def _shortest_rows(a, b, r):  # pragma: no cover - compiled
    tpq = np.empty((6, 3))
    _words(a, b, tpq)
    best, best_len = 0, np.inf
    for k in range(6):
        total = tpq[k, 0] + tpq[k, 1] + tpq[k, 2]
        if total < best_len:
            best, best_len = k, total
    rows = np.empty((3, 6))
    m = word_rows(tpq[best], best, a[5], a[6], a[4], r, rows)
    return rows[:m].copy()


def dubins_rows(start: np.ndarray, end: np.ndarray, radius_m: float) -> np.ndarray:
    """The shortest Dubins path from pose ``start`` to ``end`` ((3,) each) as path rows (the
    first shortest word in :data:`WORDS` order, as :func:`dubins_path`). Radius > 0."""
    r = _check_radius(radius_m)
    s = np.asarray(start, dtype=np.float64).reshape(1, 3)
    e = np.asarray(end, dtype=np.float64).reshape(1, 3)
    a = np.concatenate([_circles(s, r)[0], s[0, :2]])
    b = np.concatenate([_circles(e, r)[0], e[0, :2]])
    return _shortest_rows(a, b, r)


def dubins_length_matrix(
    exits: np.ndarray, entries: np.ndarray, radius_m: float, *, workers: int | None = None
) -> np.ndarray:
    """All-pairs shortest Dubins lengths (metres), ``out[i, j]`` from exit i to entry j.

    ``exits`` is (m, 3), ``entries`` (k, 3); the result is (m, k) float64 and equals
    :func:`dubins_lengths` pair by pair. The kernel releases the GIL, so blocks of rows run on
    ``workers`` threads (default: one per CPU; 1 = serial).
    """
    r = _check_radius(radius_m)
    x, e = _as_poses("exits", exits), _as_poses("entries", entries)
    if workers is not None and workers < 1:
        raise InvalidOption(f"workers must be >= 1 (or None for one per CPU), got {workers}")
    m, k = len(x), len(e)
    if r == 0.0:
        return np.hypot(e[None, :, 0] - x[:, None, 0], e[None, :, 1] - x[:, None, 1])
    out = np.empty((m, k), dtype=np.float64)
    xc, ec = _circles(x, r), _circles(e, r)
    rows = max(1, _BLOCK_PAIRS // max(k, 1))
    blocks = [(i0, min(i0 + rows, m)) for i0 in range(0, m, rows)]
    n_threads = min(workers or os.cpu_count() or 1, len(blocks))
    if n_threads <= 1:
        _matrix_rows(xc, ec, r, out, 0, m)
    else:
        with ThreadPoolExecutor(n_threads) as pool:  # list() re-raises a worker's exception
            list(pool.map(lambda b: _matrix_rows(xc, ec, r, out, b[0], b[1]), blocks))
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
    tpq = _pair_words(_circles(start.as_array()[None], r), _circles(end.as_array()[None], r))[0]
    found: list[tuple[float, tuple[Segment, ...]]] = []
    for word, (t, p, q) in zip(WORDS, tpq.tolist(), strict=True):
        if math.isfinite(t):
            found.append((r * (t + p + q), _build(start, word, (t, p, q), r, kind)))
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
    s = _circles(np.array([p.as_array() for p in starts]), r)
    e = _circles(np.array([p.as_array() for p in ends]), r)
    tpq = _pair_words(s, e)
    best = np.argmin(tpq.sum(axis=2), axis=1)  # the first shortest in WORDS order
    chosen = tpq[np.arange(len(best)), best].tolist()
    return [
        _build(a, WORDS[w], (t, p, q), r, kind)
        for a, w, (t, p, q) in zip(starts, best.tolist(), chosen, strict=True)
    ]
