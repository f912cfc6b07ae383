"""Rally points a failsafe can reach: RTL drives straight to the nearest one.

ArduPilot's RTL goes to the rally point nearest in a straight line (``AP_Rally::
find_nearest_rally_point``; Rover ignores those outside the fence, ``AP_Rally_Rover::
is_valid``). A straight line from a boat's track to a point across a headland runs over land,
so the points are chosen for that rule: every launch site first (each mission's home), then,
for the first sample of the tracks whose nearest point is not in a straight line through the
fence's free water, a point there or out in open water away from the nearest fence edge,
whichever lets the most samples see their nearest point (that one included, none taken from
a point it saw); until all do or the budget is spent. The share of the track that does, and
the farthest distance, are reported. (Pushing out into open water: Monticello's 35 sorties
need 203 points, at most 15 a fence, against about 450 and up to 36 at the samples alone.)
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ["RallyChoice", "rally_points"]

#: Track samples every this many metres.
_SPACING_M = 25.0
#: How far out into open water a new rally point is also tried (metres).
_PUSH_M = (25.0, 50.0, 100.0, 200.0)
#: Rally points closer than this to one already chosen add nothing (metres).
_SAME_M = 1.0


@dataclass(frozen=True)
class RallyChoice:
    xy: np.ndarray
    reach_fraction: float
    farthest_m: float


def rally_points(tracks: Sequence[np.ndarray], free: BaseGeometry, budget: int) -> RallyChoice:
    """Rally points (metres) for ``tracks`` inside ``free`` (the fence less its exclusions)."""
    samples = np.concatenate([_samples(t) for t in tracks if len(t)])
    chosen: list[np.ndarray] = []
    for t in tracks:
        if len(t) and all(np.hypot(*(t[0] - c)) > _SAME_M for c in chosen):
            chosen.append(t[0])
    chosen = chosen[:budget]
    shapely.prepare(free)
    nearest = np.full(len(samples), -1)
    dist = np.full(len(samples), np.inf)
    seen = np.zeros(len(samples), dtype=bool)
    for k, c in enumerate(chosen):
        nearest, dist, seen = _update(samples, c, k, nearest, dist, seen, free)
    edge = free.boundary
    while len(chosen) < budget and not seen.all():
        k = int(np.argmin(seen))
        best = None
        for c in _candidates(samples[k], edge, free):
            trial = _update(samples, c, len(chosen), nearest, dist, seen, free)
            # it must let this sample see; one that takes another sample from a rally point
            # it saw to one it does not is no better than the sample itself
            score = (bool(trial[2][k]), not (seen & ~trial[2]).any(), int(trial[2].sum()))
            if best is None or score > best[0]:
                best = (score, c, trial)
        assert best is not None
        chosen.append(best[1])
        nearest, dist, seen = best[2]
    return RallyChoice(np.array(chosen).reshape(-1, 2), float(seen.mean()), float(dist.max()))


def _update(
    samples: np.ndarray,
    point: np.ndarray,
    index: int,
    nearest: np.ndarray,
    dist: np.ndarray,
    seen: np.ndarray,
    free: BaseGeometry,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nearest point and whether it is seen, with ``point`` added as number ``index``."""
    d = np.hypot(*(samples - point).T)
    closer = d < dist
    nearest, dist, seen = nearest.copy(), dist.copy(), seen.copy()
    nearest[closer] = index
    dist[closer] = d[closer]
    if closer.any():
        legs = np.stack([samples[closer], np.broadcast_to(point, samples[closer].shape)], axis=1)
        lines = shapely.linestrings(legs)
        at_point = d[closer] < 1e-9
        seen[closer] = at_point | shapely.covers(free, lines)
    return nearest, dist, seen


def _candidates(sample: np.ndarray, edge: BaseGeometry, free: BaseGeometry) -> list[np.ndarray]:
    """Where a new rally point may go for a sample that sees none: the sample itself, or out
    into open water away from the nearest fence edge (it sees round more of a bend)."""
    here = shapely.Point(sample)
    near = shapely.shortest_line(edge, here)
    a, b = np.asarray(near.coords)
    away = b - a
    length = float(np.hypot(*away))
    out = [sample]
    if length > 1e-9:
        for step in _PUSH_M:
            c = sample + step * away / length
            if shapely.contains_xy(free, c[0], c[1]):
                out.append(c)
    return out


def _samples(track: np.ndarray) -> np.ndarray:
    out = [track[:1]]
    for a, b in itertools.pairwise(track):
        k = max(1, int(np.ceil(np.hypot(*(b - a)) / _SPACING_M)))
        out.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.concatenate(out)
