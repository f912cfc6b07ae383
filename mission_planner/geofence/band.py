"""The hot kernel of fence simplification: the fewest chords along a ring inside a band.

A fence must lie in a band: inside what it may not leave (the water, for an inclusion) and
clear of what it may not touch (the path plus its clearance; an island plus its margin). The
greedy walk below keeps, from each kept point of a ``chain`` that runs inside the band, a far
later point whose chord still lies in the band (the farthest its search finds: see
``_reach``); a chord is tested as a whole by shapely, so the result keeps the band's
guarantee however the chain was drawn. The caller checks the finished polygon again; this
stays a plain function so a faster kernel can replace it.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ["fewest_chords"]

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
    if allowed is not None:
        ok &= shapely.covers(allowed, lines)
    if forbidden is not None:
        ok &= ~shapely.intersects(forbidden, lines)
    return ok
