"""The coverage-target trim's greedy, compiled: which pass ends to cut and passes to drop.

:class:`~mission_planner.coverage.trim.Trimmer` builds the area model (lattice samples near
the pass ends) and hands it here as flat arrays, a :class:`KernelModel`, with a tour's
U-turns as a :class:`KernelTurns`. :func:`greedy` spends the uncovered-area budget where it
saves the most length per square metre, with a lazy priority queue (costs only grow as
coverage shrinks, so the greedy is exact for the model). It scores tens of thousands of moves
on a hundred or so samples each: numpy's call overhead was most of its time (measured on Lake
Murray ne10m: 70 us a move), so the sample loops run compiled (numba, cached on disk).
"""

from __future__ import annotations

import heapq
import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["TURN_SHARE", "KernelModel", "KernelTurns", "greedy"]

#: Share of a U-turn's change a cut of one of its two ends is credited with. Cutting both ends
#: of a turn alike saves their length and leaves the turn as it was, but each cut alone would
#: lengthen it by what it saves: with full credit neither is ever made. Half credit makes the
#: pair of cuts pay, and the end that sticks out still pays one and a half times its length.
TURN_SHARE = 0.5


class KernelModel(NamedTuple):
    """The area model as the compiled greedy reads it (flat arrays; numba takes named tuples)."""

    movable: np.ndarray
    droppable: np.ndarray
    depth: np.ndarray  # (n, 2) deepest cut per end, metres
    length: np.ndarray
    gain: np.ndarray  # turn a drop saves besides the pass, without a tour
    lo: np.ndarray  # each pass's ends along the sweep
    hi: np.ndarray
    p_off: np.ndarray  # pass i's samples: p_ids / p_tau [p_off[i]:p_off[i + 1]]
    p_ids: np.ndarray
    p_tau: np.ndarray
    e_off: np.ndarray  # end k = 2 i + end: e_ids / e_tau [e_off[k]:e_off[k + 1]]
    e_ids: np.ndarray
    e_tau: np.ndarray
    g: float
    cell: float
    max_levels: int
    min_length: float


class KernelTurns(NamedTuple):
    """A tour's U-turns as the compiled greedy reads them (``use`` False: no tour)."""

    partner: np.ndarray
    partner_end: np.ndarray
    drop_gain: np.ndarray
    use: bool


# The greedy scores tens of thousands of moves on a hundred or so samples each: numpy's call
# overhead was most of its time (measured on Lake Murray ne10m: 70 us a move), so the sample
# loops run compiled. A sample cell's covered share at one end is the ramp of how far the cap
# reaches past the cell's centre, clipped to [0, 1].


@njit(cache=True, inline="always")
def _ramp(x: float, inv_g: float) -> float:  # pragma: no cover - compiled
    return min(max(x * inv_g + 0.5, 0.0), 1.0)


@njit(cache=True)
def _best_cut(
    tau, ids, count, kind, top, bottom, cap, g, max_levels, cell, budget, here_v, other_v
):  # pragma: no cover - compiled
    """(score, cut, loss) of the best deeper cut of one end, one lattice step at a time up to
    ``max_levels`` steps or ``cap``; score -inf if none saves length within the budget. The
    area lost is that of samples no other pass covers; with a U-turn partner end at
    ``other_v`` (nan: none) the turn's change counts in the length saved."""
    inv = 1.0 / g
    here = top if kind == 0 else bottom
    n_levels = min(math.ceil((cap - here) / g), max_levels)
    loss = np.zeros(n_levels)
    for s in range(len(ids)):
        if count[ids[s]] != 1:
            continue
        e_top = _ramp(tau[s, 0] - top, inv)
        e_bottom = _ramp(tau[s, 1] - bottom, inv)
        if e_top * e_bottom <= 0.0:
            continue
        now, rest = (e_top, e_bottom) if kind == 0 else (e_bottom, e_top)
        t = tau[s, kind]
        for k in range(n_levels):
            level = min(here + g * (k + 1), cap)
            loss[k] += (now - _ramp(t - level, inv)) * rest
    best, best_cut, best_loss = -np.inf, 0.0, 0.0
    sign = -1.0 if kind == 0 else 1.0
    for k in range(n_levels):
        level = min(here + g * (k + 1), cap)
        lost = cell * loss[k]
        saved = level - here
        if not math.isnan(other_v):
            moved = here_v + sign * saved
            saved += TURN_SHARE * (abs(here_v - other_v) - abs(moved - other_v))
        if lost > budget or saved <= 0.0:
            continue
        score = saved / (lost + 1e-9 * cell)
        if score > best:
            best, best_cut, best_loss = score, level, lost
    return best, best_cut, best_loss


@njit(cache=True)
def _sole_cover(tau, ids, count, top, bottom, g):  # pragma: no cover - compiled
    """Sample cells (in cell units) that only this pass covers, as far as it covers them."""
    inv = 1.0 / g
    total = 0.0
    for s in range(len(ids)):
        if count[ids[s]] == 1:
            total += _ramp(tau[s, 0] - top, inv) * _ramp(tau[s, 1] - bottom, inv)
    return total


@njit(cache=True)
def _uncover(tau, ids, count, top, bottom, new_top, new_bottom, g, kind=-1):  # pragma: no cover
    """Take the pass off the count of every sample it covered and no longer does (a drop:
    ``kind`` -1, every sample it covered)."""
    inv = 1.0 / g
    for s in range(len(ids)):
        before = _ramp(tau[s, 0] - top, inv) * _ramp(tau[s, 1] - bottom, inv) > 0.0
        if not before:
            continue
        if kind >= 0:
            after = _ramp(tau[s, 0] - new_top, inv) * _ramp(tau[s, 1] - new_bottom, inv)
            if after > 0.0:
                continue
        count[ids[s]] -= 1


@njit(cache=True)
def _end_v(i, kind, top, bottom, lo, hi):  # pragma: no cover - compiled
    """Where that end of pass i lies along the sweep, as cut so far."""
    return hi[i] - top[i] if kind == 0 else lo[i] + bottom[i]


@njit(cache=True)
def _option(i, kind, top, bottom, dropped, budget, count, m, t):  # pragma: no cover
    """(score, cut, loss) of pass i's best move of this kind within the budget; score -inf if
    it has none. ``m`` holds the model's arrays, ``t`` the tour's U-turns (see greedy)."""
    if dropped[i] or not m.movable[i]:
        return -np.inf, 0.0, 0.0
    cut_top, cut_bottom = top[i], bottom[i]
    if kind == 2:
        if not m.droppable[i]:
            return -np.inf, 0.0, 0.0
        a, b = m.p_off[i], m.p_off[i + 1]
        sole = _sole_cover(m.p_tau[a:b], m.p_ids[a:b], count, cut_top, cut_bottom, m.g)
        loss = m.cell * sole
        bonus = m.gain[i]
        if t.use and not math.isnan(t.drop_gain[i]):
            bonus = max(t.drop_gain[i], 0.0)
        if loss > budget:
            return -np.inf, 0.0, 0.0
        saved = m.length[i] - cut_top - cut_bottom + bonus
        return saved / (loss + 1e-9 * m.cell), 0.0, loss
    here, other = (cut_top, cut_bottom) if kind == 0 else (cut_bottom, cut_top)
    cap = min(m.depth[i, kind], m.length[i] - other - m.min_length)
    if cap <= here + 1e-9:
        return -np.inf, 0.0, 0.0
    other_v = np.nan  # where the U-turn partner's end lies along the sweep, if any
    if t.use:
        j = t.partner[i, kind]
        if j >= 0 and not dropped[j]:
            other_v = _end_v(j, t.partner_end[i, kind], top, bottom, m.lo, m.hi)
    k = 2 * i + kind
    a, b = m.e_off[k], m.e_off[k + 1]
    here_v = _end_v(i, kind, top, bottom, m.lo, m.hi)
    return _best_cut(
        m.e_tau[a:b], m.e_ids[a:b], count, kind, cut_top, cut_bottom, cap, m.g, m.max_levels,
        m.cell, budget, here_v, other_v,
    )  # fmt: skip


@njit(cache=True)
def _apply(i, kind, cut, top, bottom, dropped, count, m):  # pragma: no cover - compiled
    cut_top, cut_bottom = top[i], bottom[i]
    if kind == 2:
        dropped[i] = True
        a, b = m.p_off[i], m.p_off[i + 1]
        _uncover(m.p_tau[a:b], m.p_ids[a:b], count, cut_top, cut_bottom, cut_top, cut_bottom, m.g)
        return
    k = 2 * i + kind  # only samples near this end can change
    a, b = m.e_off[k], m.e_off[k + 1]
    new_top, new_bottom = (cut, cut_bottom) if kind == 0 else (cut_top, cut)
    _uncover(m.e_tau[a:b], m.e_ids[a:b], count, cut_top, cut_bottom, new_top, new_bottom, m.g, kind)
    if kind == 0:
        top[i] = cut
    else:
        bottom[i] = cut


@njit(cache=True)
def greedy(budget, count, forced, m, t):  # pragma: no cover - compiled
    """Moves by metres saved per square metre given up, from a lazily re-scored heap, within
    budget: returns the cuts (top, bottom), the drops and the area the model says they cost.
    ``forced`` passes are dropped first. With U-turns (``t``) a cut changes what its
    partner's end would save, so that end is scored again at once (its score may rise, which
    the lazy heap alone would miss)."""
    n = len(m.movable)
    top, bottom = np.zeros(n), np.zeros(n)
    dropped = np.zeros(n, dtype=np.bool_)
    count = count.copy()
    spent = 0.0
    for i in range(n):
        if forced[i]:
            score, _, loss = _option(i, 2, top, bottom, dropped, np.inf, count, m, t)
            if score > -np.inf:
                spent += loss
            _apply(i, 2, 0.0, top, bottom, dropped, count, m)
    budget -= spent
    version = np.zeros((n, 3), dtype=np.int64)
    heap = [(0.0, 0, 0, 0, 0)]  # typed by its first entry
    heap.pop()
    tick = 0
    for i in range(n):
        if m.movable[i] and not dropped[i]:
            for kind in range(3):
                tick = _offer(
                    heap, tick, version, i, kind, top, bottom, dropped, budget, count, m, t
                )
    while heap:
        _, _, i, kind, ver = heapq.heappop(heap)
        if ver != version[i, kind]:
            continue
        score, cut, loss = _option(i, kind, top, bottom, dropped, budget, count, m, t)
        if score == -np.inf:
            continue
        if heap and score < -heap[0][0]:
            heapq.heappush(heap, (-score, tick, i, kind, ver))
            tick += 1
            continue
        _apply(i, kind, cut, top, bottom, dropped, count, m)
        budget -= loss
        spent += loss
        if kind == 2:
            continue
        # The other end's samples are its own unless the pass is short (sampled whole); its
        # stale entry is re-scored when it comes up anyway.
        for again in range(3):
            if again == kind or m.droppable[i]:
                tick = _offer(
                    heap, tick, version, i, again, top, bottom, dropped, budget, count, m, t
                )
        j = t.partner[i, kind]
        if t.use and j >= 0:
            j_end = t.partner_end[i, kind]
            tick = _offer(heap, tick, version, j, j_end, top, bottom, dropped, budget, count, m, t)
    return top, bottom, dropped, spent


@njit(cache=True)
def _offer(
    heap, tick, version, i, kind, top, bottom, dropped, budget, count, m, t
):  # pragma: no cover
    """Score pass i's move of this kind afresh (older entries go stale) and queue it if it has
    one; returns the next tie-break tick."""
    version[i, kind] += 1
    score, _, _ = _option(i, kind, top, bottom, dropped, budget, count, m, t)
    if score > -np.inf:
        heapq.heappush(heap, (-score, tick, i, kind, version[i, kind]))
        tick += 1
    return tick
