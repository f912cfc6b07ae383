"""The hot kernel of fence simplification: the fewest chords along a ring inside a band.

A fence must lie in a band: inside what it may not leave (the water, for an inclusion) and
clear of what it may not touch (the path plus its clearance; an island plus its margin). The
greedy walk below keeps, from each kept point of a ``chain`` that runs inside the band, the
farthest later point whose chord still lies in the band; a chord is tested as a whole by
shapely, so the result keeps the band's guarantee however the chain was drawn. On a fixed
chain the greedy farthest reach gives the fewest links (each step reaches at least as far as
any other choice could). The caller checks the finished polygon again; this stays a plain
function so a faster kernel can replace it.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ["fewest_chords"]

#: Chords tested at once (shapely's vectorised predicates).
_BATCH = 64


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
        reach = 1
        k = 1
        while k <= n - i:
            ks = np.arange(k, min(k + _BATCH, n - i + 1))
            ends = chain[(i + ks) % n]
            starts = np.broadcast_to(chain[i], ends.shape)
            ok = _chords_ok(np.stack([starts, ends], axis=1), allowed, forbidden)
            if ok.all():
                reach = int(ks[-1])
                k = reach + 1
                continue
            first_bad = int(np.argmin(ok))
            if first_bad > 0:
                reach = int(ks[first_bad - 1])
            break
        i += reach
        if i < n:
            kept.append(i)
    return np.asarray(kept)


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
