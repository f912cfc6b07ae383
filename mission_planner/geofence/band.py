"""The hot kernels of fence simplification: the fewest chords of a ring inside a band.

A fence must lie in a band: inside what it may not leave (the water, for an inclusion) and
clear of what it may not touch (the path plus its clearance; an island plus its margin). The
greedy walk (:func:`fewest_chords`) keeps, from each kept point of a ``chain`` that runs
inside the band, a far later point whose chord still lies in the band (the farthest its
search finds: see ``_reach``). Its vertices are all on the chain, the middle of the band,
where a bend of a narrow band is turned in two vertices that one at the bend's corner would
turn: :func:`fewer_vertices` then merges such pairs into one point of the band's own edges.
Every chord is tested as a whole by shapely, so the result keeps the band's guarantee however
the points were drawn. The caller checks the finished polygon again; these stay plain
functions so faster kernels can replace them.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ["fewer_vertices", "fewest_chords"]

#: Chords tested at once (shapely's vectorised predicates). Most reaches are short (about 20
#: points on Monticello's fences), so the first batch is small: on the 60 chains Monticello's
#: boat fences were cut from, 16 took 1.56 s against 3.05 s for 64 points one by one (the
#: previous walk), with 0.1 % fewer points kept.
_BATCH = 16


def fewest_chords(
    chain: np.ndarray, allowed: BaseGeometry | None, forbidden: BaseGeometry | None
) -> np.ndarray:
    """Indices into ``chain`` ((n, 2), a ring not closed) of the kept points, in order: every
    chord between kept points (the last back to the first) lies inside ``allowed`` (if given)
    and does not meet ``forbidden`` (if given), where the chain's own edges do."""
    n = len(chain)
    if allowed is not None:
        shapely.prepare(allowed)
    if forbidden is not None:
        shapely.prepare(forbidden)
    kept = [0]
    i = 0
    while i < n:
        i += _reach(chain, i, allowed, forbidden)
        if i < n:
            kept.append(i)
    return np.asarray(kept)


def fewer_vertices(
    ring: np.ndarray,
    candidates: np.ndarray,
    allowed: BaseGeometry | None,
    forbidden: BaseGeometry | None,
    inside: tuple[float, float],
) -> np.ndarray:
    """``ring`` ((n, 2), not closed, a simple polygon round ``inside`` with its chords in the
    band) with fewer vertices: while some two consecutive vertices can be replaced by one of
    ``candidates`` ((m, 2), points of the band) whose chords to their neighbours lie in the
    band (inside ``allowed`` if given, off ``forbidden`` if given), and the ring stays a
    simple polygon round ``inside``, they are. A candidate is tried only between those
    neighbours along the ring (its nearest point's share of the way round), the nearest to
    the pair first.

    On Lake Jocassee's 49 sortie fences (boat 60/8, 2.5 m fence margin, the chain 100 m out)
    the greedy walk's 3,508 vertices become 2,321, in 0.12 s a fence (loaded machine), with
    the band's edge vertices as candidates; with the middle of the band as candidates too,
    2 % fewer in 1.2x the time."""
    if allowed is not None:
        shapely.prepare(allowed)
    if forbidden is not None:
        shapely.prepare(forbidden)
    outline = shapely.linearrings(ring)
    length = outline.length
    where = shapely.line_locate_point(outline, shapely.points(candidates)) / length
    points = list(ring)
    at = list(shapely.line_locate_point(outline, shapely.points(ring)) / length)
    merged = True
    while merged and len(points) > 3:
        merged = False
        i = 0
        while i < len(points) and len(points) > 3:
            n = len(points)
            before, after = (i - 1) % n, (i + 2) % n
            span = (at[after] - at[before]) % 1.0
            ahead = (where - at[before]) % 1.0
            between = np.flatnonzero((ahead > 0) & (ahead < span))
            pair = (points[i] + points[(i + 1) % n]) / 2
            turns = between[
                _ones_that_turn(
                    points[before], points[after], candidates[between], allowed, forbidden
                )
            ]
            turns = turns[np.argsort(np.hypot(*(candidates[turns] - pair).T))]
            for w in turns:
                if i + 1 < n:  # points i, i + 1 become w
                    ring_points = [*points[:i], candidates[w], *points[i + 2 :]]
                    ring_at = [*at[:i], where[w], *at[i + 2 :]]
                else:  # the last point and the first
                    ring_points = [*points[1:-1], candidates[w]]
                    ring_at = [*at[1:-1], where[w]]
                polygon = shapely.polygons(np.asarray(ring_points))
                if shapely.is_valid(polygon) and shapely.contains_xy(polygon, *inside):
                    points, at, merged = ring_points, ring_at, True
                    break
            else:
                i += 1
    return np.asarray(points)


def _ones_that_turn(
    a: np.ndarray,
    d: np.ndarray,
    points: np.ndarray,
    allowed: BaseGeometry | None,
    forbidden: BaseGeometry | None,
) -> np.ndarray:
    """The indices of the points of ``points`` whose chords from ``a`` and to ``d`` both lie
    in the band."""
    if not len(points):
        return np.empty(0, dtype=np.int64)
    first = np.flatnonzero(
        _chords_ok(np.stack([np.broadcast_to(a, points.shape), points], axis=1), allowed, forbidden)
    )
    seen = points[first]
    second = _chords_ok(
        np.stack([seen, np.broadcast_to(d, seen.shape)], axis=1), allowed, forbidden
    )
    return first[second]


def _reach(
    chain: np.ndarray, i: int, allowed: BaseGeometry | None, forbidden: BaseGeometry | None
) -> int:
    """How many points ahead of point ``i`` the kept chord from it reaches (at least 1: the
    chain's own edge). The next ``_BATCH`` points are tried one by one; past them, points
    spread geometrically up to the chain's end, then the gap between the last good and the
    first bad one is narrowed. Only a chord that was tested good is ever kept, so the band's
    guarantee does not rest on chords being good up to some point and bad after it; a long
    reach costs a few batches instead of one a ``_BATCH`` points."""
    n = len(chain)
    last = n - i  # the chord back to the first point closes the ring
    ks = np.arange(1, min(_BATCH, last) + 1)
    ok = _chords_from(chain, i, ks, allowed, forbidden)
    if not ok.all():
        first_bad = int(np.argmin(ok))
        return int(ks[first_bad - 1]) if first_bad > 0 else 1
    good, bad = int(ks[-1]), last + 1
    ks = (
        np.unique(np.geomspace(good + 1, last, num=_BATCH).astype(np.int64))
        if good < last
        else ks[:0]
    )
    while len(ks):
        ok = _chords_from(chain, i, ks, allowed, forbidden)
        if ok.all():
            good = int(ks[-1])
        else:
            first_bad = int(np.argmin(ok))
            bad = int(ks[first_bad])
            good = int(ks[first_bad - 1]) if first_bad > 0 else good
        ks = np.unique(np.linspace(good + 1, bad - 1, num=min(_BATCH, max(bad - good - 1, 0))))
        ks = ks.astype(np.int64)
    return good


def _chords_from(
    chain: np.ndarray,
    i: int,
    ks: np.ndarray,
    allowed: BaseGeometry | None,
    forbidden: BaseGeometry | None,
) -> np.ndarray:
    """Whether the chord from point ``i`` to each point ``i + k`` lies in the band."""
    ends = chain[(i + ks) % len(chain)]
    starts = np.broadcast_to(chain[i], ends.shape)
    return _chords_ok(np.stack([starts, ends], axis=1), allowed, forbidden)


def _chords_ok(
    segments: np.ndarray, allowed: BaseGeometry | None, forbidden: BaseGeometry | None
) -> np.ndarray:
    lines = shapely.linestrings(segments)
    ok = np.ones(len(lines), dtype=bool)
    if forbidden is not None:  # the cheaper test first: covers only what passes it
        ok = ~shapely.intersects(forbidden, lines)
    if allowed is not None:
        left = np.flatnonzero(ok)
        ok[left] = shapely.covers(allowed, lines[left])
    return ok
