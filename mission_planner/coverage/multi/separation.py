"""Safety report between vehicles: how close do two boats come if all leave at the same time?

Every vehicle starts at t = 0 (or after its delay) and moves along its path at the planned
speed; one that has finished waits at its path's end, one that has not started waits at its
start. Positions are sampled every ``sample_dt_s`` on a common clock, all vehicles and times
at once (numpy), and the closest pair is reported. Boats that share a launch point are 0 m
apart at t = 0; ``ignore_within_m`` leaves out the moments when either boat of a pair is that
close to its own start point (the launch area, managed by hand).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mission_planner.coverage.types import Arc, Path
from mission_planner.errors import InvalidOption

__all__ = ["Separation", "min_separation", "positions_along", "stagger_delays"]


@dataclass(frozen=True)
class Separation:
    """The closest approach: distance (metres), when (seconds), and which two vehicles.

    ``vehicles`` is None, and the distance infinite, when fewer than two vehicles move or every
    moment was left out.
    """

    min_distance_m: float
    time_s: float
    vehicles: tuple[int, int] | None


def positions_along(path: Path, s_m: np.ndarray) -> np.ndarray:
    """(len(s_m), 2) positions at arc lengths ``s_m``, clipped to [0, path length]."""
    segs = path.segments
    s = np.asarray(s_m, dtype=float)
    if not segs:
        return np.zeros((len(s), 2))
    lengths = np.array([g.length_m for g in segs])
    ends = np.cumsum(lengths)
    s = np.clip(s, 0.0, ends[-1])
    k = np.minimum(np.searchsorted(ends, s, side="right"), len(segs) - 1)
    local = s - (ends[k] - lengths[k])
    x0 = np.array([g.start.x_m for g in segs])[k]
    y0 = np.array([g.start.y_m for g in segs])[k]
    h0 = np.array([g.start.heading_rad for g in segs])[k]
    is_arc = np.array([isinstance(g, Arc) for g in segs])[k]
    radius = np.array([g.radius_m if isinstance(g, Arc) else 1.0 for g in segs])[k]
    turn = np.array([g.turn if isinstance(g, Arc) else 0 for g in segs], dtype=float)[k]
    # straight: start + s * heading; arc: around its centre, heading h0 + turn * s / r
    phi = h0 + turn * local / radius
    arc_x = x0 + turn * radius * (np.sin(phi) - np.sin(h0))
    arc_y = y0 - turn * radius * (np.cos(phi) - np.cos(h0))
    x = np.where(is_arc, arc_x, x0 + local * np.cos(h0))
    y = np.where(is_arc, arc_y, y0 + local * np.sin(h0))
    return np.column_stack([x, y])


def stagger_delays(vehicles: int, stagger_s: float) -> list[float]:
    """Start delays of a staggered launch: vehicle k (from 0) leaves k * ``stagger_s`` late."""
    if not (math.isfinite(stagger_s) and stagger_s >= 0):
        raise InvalidOption(f"--stagger-s must be a number of seconds >= 0, got {stagger_s}")
    return [k * stagger_s for k in range(vehicles)]


def min_separation(
    paths: Sequence[Path],
    speed_m_s: float,
    sample_dt_s: float = 1.0,
    *,
    ignore_within_m: float = 0.0,
    start_delays_s: Sequence[float] | None = None,
) -> Separation:
    """Closest approach of any two vehicles driving ``paths`` at ``speed_m_s``.

    Vehicle i leaves at ``start_delays_s[i]`` (default: all at t = 0; see ``stagger_delays``).
    """
    if not (math.isfinite(speed_m_s) and speed_m_s > 0):
        raise InvalidOption(f"speed must be > 0 m/s, got {speed_m_s}")
    if not (math.isfinite(sample_dt_s) and sample_dt_s > 0):
        raise InvalidOption(f"sample interval must be > 0 s, got {sample_dt_s}")
    if not (math.isfinite(ignore_within_m) and ignore_within_m >= 0):
        raise InvalidOption(f"ignore_within_m must be >= 0 m, got {ignore_within_m}")
    delays = np.zeros(len(paths)) if start_delays_s is None else np.asarray(start_delays_s, float)
    if delays.shape != (len(paths),) or np.any(delays < 0) or not np.all(np.isfinite(delays)):
        raise InvalidOption("start_delays_s needs one finite delay >= 0 s per path")
    moving = [i for i, p in enumerate(paths) if p.segments]
    if len(moving) < 2:
        return Separation(math.inf, 0.0, None)
    horizon = max(delays[i] + paths[i].length_m / speed_m_s for i in moving)
    t = np.arange(0.0, horizon + sample_dt_s, sample_dt_s)
    t[-1] = min(t[-1], horizon)
    pos = np.stack([positions_along(paths[i], speed_m_s * (t - delays[i])) for i in moving])
    starts = np.array([[paths[i].start.x_m, paths[i].start.y_m] for i in moving])
    in_launch = np.hypot(*(pos - starts[:, None, :]).transpose(2, 0, 1)) < ignore_within_m
    a, b = np.triu_indices(len(moving), k=1)
    dist = np.hypot(*(pos[a] - pos[b]).transpose(2, 0, 1))  # (pairs, times)
    dist[in_launch[a] | in_launch[b]] = np.inf
    flat = int(np.argmin(dist))
    pair, when = np.unravel_index(flat, dist.shape)
    best = float(dist[pair, when])
    if not math.isfinite(best):
        return Separation(math.inf, 0.0, None)
    return Separation(best, float(t[when]), (moving[int(a[pair])], moving[int(b[pair])]))
