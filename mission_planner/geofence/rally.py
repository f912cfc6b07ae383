"""Rally points a failsafe can reach: RTL drives straight to the nearest one.

ArduPilot's RTL goes to the rally point nearest in a straight line (``AP_Rally::
find_nearest_rally_point``; Rover ignores those outside the fence, ``AP_Rally_Rover::
is_valid``). A straight line from a boat's track to a point across a headland runs over land,
so the points are chosen for that rule: every launch site first (each mission's home), then,
walking the tracks, a point wherever the nearest one is not in a straight line through the
fence's free water, until every sample of the tracks sees its nearest point or the budget is
spent. The share of the track that does, and the farthest distance, are reported.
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
    while len(chosen) < budget and not seen.all():
        c = samples[int(np.argmin(seen))]
        chosen.append(c)
        nearest, dist, seen = _update(samples, c, len(chosen) - 1, nearest, dist, seen, free)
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


def _samples(track: np.ndarray) -> np.ndarray:
    out = [track[:1]]
    for a, b in itertools.pairwise(track):
        k = max(1, int(np.ceil(np.hypot(*(b - a)) / _SPACING_M)))
        out.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.concatenate(out)
