"""Coverage target: shorter passes, and fewer, for a little less than every square metre.

``make_passes`` gives every strip its exact covering segment: each end reaches past where the
strip's mid line leaves the lake, far enough for the half-swath disc to touch the strip's far
corner. Where the shore crosses the passes at a slant that overreach is long and the corner it
buys is thin, so the last metres of a pass cover little. Given a target fraction t < 1, this
module spends an uncovered-area budget of (1 - t) x the lake's area where it saves the most
length per square metre given up, greedily:

* shorten a pass end by d metres: saves d;
* drop a short pass: saves its length plus a turn (the U-turn into it when it is the edge of
  its cell; inside a cell, two U-turns less and one double-width turn more).

Area model. Only pass ends (down to ``DEEP_SWATHS`` and a half past where the mid line enters
the lake) and short passes change, so the lake is sampled there alone: lattice points every
``GRID_FRACTION`` x swath in the passes' own frame, kept where they fall inside the lake. Each
point stands for its lattice cell; a pass covers a fraction of the cell, linear in how far its
cap has moved through the cell, and a point that another pass still covers costs nothing. Costs
only grow as coverage shrinks, so a lazy priority queue keeps the greedy exact for the model.
The model is an estimate: the answer is verified (``verify.lines_coverage``, the planner's own
coverage measure, on the lake given: the original outline), and the budget is cut back until
the target is met.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
from collections.abc import Sequence

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import MultiLineString, MultiPolygon, Polygon

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.types import Pass, Path
from mission_planner.errors import InvalidOption
from mission_planner.verify import lines_coverage, pass_lines, path_lines

__all__ = ["GRID_FRACTION", "check_coverage_target", "passes_coverage", "trim_passes"]

#: Lattice spacing of the area model, as a fraction of the swath.
GRID_FRACTION = 0.1
#: Share of the verified spare area the first greedy run may spend; the rest absorbs the
#: model's error.
BUDGET_MARGIN = 0.9
#: Budget factor after a trimmed set fails verification, and how many tries before giving up.
BACKOFF = 0.6
MAX_TRIES = 6
#: Passes at most this many swaths long are sampled whole and may be dropped.
SHORT_PASS_SWATHS = 3.0
#: How much deeper than half a swath past the mid line's entry an end may be cut, in swaths:
#: there every metre gives up a full swath width, which only pays when the budget is left.
DEEP_SWATHS = 1.0
#: A shortened pass keeps at least this length (metres).
MIN_LENGTH_M = 1.0

_TOP, _BOTTOM, _DROP = 0, 1, 2
_MAX_LEVELS = 12  # cut depths one move considers, one lattice step apart
_PARALLEL_TOL = 1e-6


def check_coverage_target(target: float) -> float:
    """The target as a float, or InvalidOption saying what a valid one looks like."""
    number = isinstance(target, int | float) and not isinstance(target, bool)
    if not (number and math.isfinite(target) and 0.0 < target <= 1.0):
        raise InvalidOption(
            f"--coverage-target must be a fraction in (0, 1], e.g. 0.995 (1 = cover everything); "
            f"got {target!r}"
        )
    return float(target)


def passes_coverage(
    passes: Sequence[Pass], lake: MultiPolygon | Polygon, swath_width_m: float
) -> float:
    """Verified coverage of the lake by the passes alone (what any tour over them covers)."""
    return lines_coverage(lake, MultiLineString(pass_lines(passes)), swath_width_m)[0]


def trim_passes(
    passes: Sequence[Pass],
    lake: MultiPolygon | Polygon,
    swath_width_m: float,
    turn_radius_m: float,
    target: float,
) -> list[Pass]:
    """Passes shortened and thinned so that their verified coverage of ``lake`` stays >= target.

    ``target`` 1.0 returns the passes unchanged. Order is kept; dropped passes are left out and
    the rest renumbered (``index`` = position). Only straight passes along the common sweep
    direction change; others (shoreline passes) are kept and count as cover. When no trimmed set
    verifies, or the untrimmed passes leave no spare area, the passes come back unchanged.
    """
    target = check_coverage_target(target)
    if target >= 1.0 or not passes:
        return list(passes)
    spare = passes_coverage(passes, lake, swath_width_m) - target
    if spare <= 0.0:
        return list(passes)
    model = _Model(list(passes), lake, swath_width_m, turn_radius_m)
    if not model.movable.any():
        return list(passes)
    budget = BUDGET_MARGIN * spare * float(lake.area)
    for _ in range(MAX_TRIES):
        out = model.trimmed(model.greedy(budget))
        if passes_coverage(out, lake, swath_width_m) >= target:
            return out
        budget *= BACKOFF
    return list(passes)


def _ramp(x: np.ndarray, g: float) -> np.ndarray:
    """Fraction of a lattice cell (side g, centre at x = 0) on the covered side of a cap."""
    return np.minimum(np.maximum(x * (1.0 / g) + 0.5, 0.0), 1.0)


@dataclasses.dataclass(frozen=True)
class _Move:
    """One greedy move: its score, the new cut depth (0 for a drop), the area it gives up."""

    score: float
    cut: float
    loss: float


@dataclasses.dataclass
class _State:
    """Greedy state: metres cut off each pass's bottom (low v) and top end, and drops."""

    bottom: np.ndarray
    top: np.ndarray
    dropped: np.ndarray


class _Model:
    """The sampled lake near the pass ends, which passes cover each sample, and the greedy."""

    def __init__(
        self, passes: list[Pass], lake: MultiPolygon | Polygon, swath: float, radius: float
    ) -> None:
        self.passes = passes
        self.h = swath / 2.0
        self.g = GRID_FRACTION * swath
        self.cell = self.g * self.g
        self._frame(passes)
        if not self.movable.any():
            return
        self._zones(lake)
        self._sample(lake)
        self._cover(passes)
        self.gain = _drop_gains(passes, radius)

    # -------------------------------------------------------------------------- geometry

    def _frame(self, passes: list[Pass]) -> None:
        """Unit vectors along (e) and across (nrm) the sweep; which passes may change."""
        a = np.array([p.a for p in passes], dtype=float)
        b = np.array([p.b for p in passes], dtype=float)
        d = b - a
        length = np.hypot(*d.T)
        straight = np.array([getattr(p, "route", None) is None for p in passes])
        ref = int(np.argmax(np.where(straight, length, -1.0)))
        e = d[ref] / max(length[ref], 1e-12)
        nrm = np.array([-e[1], e[0]])
        unit = np.where(length[:, None] > 1e-9, d / np.maximum(length, 1e-12)[:, None], e)
        parallel = np.abs(unit @ nrm) <= _PARALLEL_TOL
        self.e, self.nrm, self.a, self.b, self.unit = e, nrm, a, b, unit
        self.movable = straight & parallel & (length[ref] > 0)
        va, vb = a @ e, b @ e
        self.flip = vb < va  # b is the low end
        self.lo, self.hi = np.minimum(va, vb), np.maximum(va, vb)
        self.u = 0.5 * (a + b) @ nrm
        self.length = self.hi - self.lo

    def _zones(self, lake: MultiPolygon | Polygon) -> None:
        """How deep each end may be cut, measured from where the mid line enters the lake."""
        n = len(self.passes)
        over_lo = self.length.copy()
        over_hi = self.length.copy()
        idx = np.flatnonzero(self.movable)
        lines = shapely.linestrings(np.stack([self.a[idx], self.b[idx]], axis=1))
        inside = shapely.intersection(lines, lake)
        xy, which = shapely.get_coordinates(inside, return_index=True)
        if len(xy):
            v = xy @ self.e
            v_min = np.full(len(idx), np.inf)
            v_max = np.full(len(idx), -np.inf)
            np.minimum.at(v_min, which, v)
            np.maximum.at(v_max, which, v)
            hit = np.isfinite(v_min)
            over_lo[idx[hit]] = np.maximum(v_min[hit] - self.lo[idx[hit]], 0.0)
            over_hi[idx[hit]] = np.maximum(self.hi[idx[hit]] - v_max[hit], 0.0)
        short = self.movable & (self.length <= SHORT_PASS_SWATHS * 2.0 * self.h)
        self.droppable = short
        deep = self.h + DEEP_SWATHS * 2.0 * self.h
        depth_lo = np.where(short, self.length, np.minimum(over_lo + deep, self.length))
        depth_hi = np.where(short, self.length, np.minimum(over_hi + deep, self.length))
        self.depth = np.zeros((n, 2))
        self.depth[:, _TOP] = np.where(self.movable, depth_hi, 0.0)
        self.depth[:, _BOTTOM] = np.where(self.movable, depth_lo, 0.0)

    def _sample(self, lake: MultiPolygon | Polygon) -> None:
        """Lattice points (m, k) * g of every end zone, deduplicated, inside the lake."""
        g, h = self.g, self.h
        blocks = []
        for i in np.flatnonzero(self.movable):
            m = np.arange(math.ceil((self.u[i] - h) / g), math.floor((self.u[i] + h) / g) + 1)
            for v0, v1 in (
                (self.hi[i] - self.depth[i, _TOP] - g, self.hi[i] + h + g),
                (self.lo[i] - h - g, self.lo[i] + self.depth[i, _BOTTOM] + g),
            ):
                k = np.arange(math.ceil(v0 / g), math.floor(v1 / g) + 1)
                mm, kk = np.meshgrid(m, k, indexing="ij")
                blocks.append(np.column_stack([mm.ravel(), kk.ravel()]))
        mk = _unique_rows(np.concatenate(blocks)) if blocks else np.zeros((0, 2), np.int64)
        xy = (mk[:, :1] * g) * self.nrm + (mk[:, 1:] * g) * self.e
        shapely.prepare(lake)
        keep = shapely.contains_xy(lake, xy[:, 0], xy[:, 1])
        self.mk, self.xy = mk[keep].astype(np.int64), xy[keep]
        self.k_min = int(self.mk[:, 1].min()) if len(self.mk) else 0
        self.k_span = int(self.mk[:, 1].max()) - self.k_min + 1 if len(self.mk) else 1
        self.keys = self.mk[:, 0] * self.k_span + (self.mk[:, 1] - self.k_min)  # sorted

    def _cover(self, passes: list[Pass]) -> None:
        """For every pass, the samples it covers and their cap slack at each end (metres)."""
        n = len(passes)
        self.idx: list[np.ndarray] = [np.zeros(0, np.int64)] * n
        self.tau: list[np.ndarray] = [np.zeros((0, 2))] * n
        self.count = np.zeros(len(self.xy), dtype=np.int64)
        self.near_end: list[tuple[np.ndarray, np.ndarray]] = [(np.zeros(0, np.int64),) * 2] * n
        for i in np.flatnonzero(self.movable):
            self.idx[i], self.tau[i] = self._stadium(i)
            np.add.at(self.count, self.idx[i], 1)
            reach = self.depth[i] + self.g  # samples an end's cut can reach, per end
            self.near_end[i] = (
                np.flatnonzero(self.tau[i][:, _TOP] < reach[_TOP]),
                np.flatnonzero(self.tau[i][:, _BOTTOM] < reach[_BOTTOM]),
            )
        self._fixed_cover(passes)

    def _stadium(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        g, h = self.g, self.h
        m = np.arange(math.ceil((self.u[i] - h) / g), math.floor((self.u[i] + h) / g) + 1)
        k0 = max(math.ceil((self.lo[i] - h - g) / g) - self.k_min, 0)
        k1 = min(math.floor((self.hi[i] + h + g) / g) - self.k_min, self.k_span - 1)
        if k1 < k0:
            return np.zeros(0, np.int64), np.zeros((0, 2))
        starts = np.searchsorted(self.keys, m * self.k_span + k0)
        stops = np.searchsorted(self.keys, m * self.k_span + k1, "right")
        idx = np.concatenate([np.arange(s, t) for s, t in zip(starts, stops, strict=True)])
        u = self.mk[idx, 0] * g - self.u[i]
        v = self.mk[idx, 1] * g
        reach = np.sqrt(np.maximum(h * h - u * u, 0.0))
        tau = np.column_stack([self.hi[i] + reach - v, v - self.lo[i] + reach])  # top, bottom
        ok = (np.abs(u) <= h) & (tau[:, 0] > -g / 2) & (tau[:, 1] > -g / 2)
        return idx[ok], tau[ok]

    def _fixed_cover(self, passes: list[Pass]) -> None:
        """Passes that never change (shoreline, off-direction) still cover samples."""
        fixed = np.flatnonzero(~self.movable)
        if not len(fixed) or not len(self.xy):
            return
        tree = cKDTree(self.xy)
        points = shapely.points(self.xy)
        for i in fixed:
            drive = Path(passes[i].segments(False))
            line = path_lines(drive, kind=None)
            along = np.concatenate([run[:, :2] for run in drive.sample(self.h)])
            near = tree.query_ball_point(along, 1.5 * self.h)
            cand = np.unique(np.concatenate([np.asarray(c, np.int64) for c in near]))
            if len(cand):
                hit = cand[shapely.dwithin(line, points[cand], self.h)]
                self.count[hit] += 1

    # ---------------------------------------------------------------------------- greedy

    def _ends(self, i: int, state: _State, sub: np.ndarray | None = None) -> np.ndarray:
        """(m, 2): share of pass i's sample cells (``sub`` of them) inside its two caps."""
        cut = np.array([state.top[i], state.bottom[i]])
        tau = self.tau[i] if sub is None else self.tau[i][sub]
        return _ramp(tau - cut[None, :], self.g)

    def _fraction(self, i: int, state: _State, sub: np.ndarray | None = None) -> np.ndarray:
        """Share of each of pass i's sample cells (``sub`` of them) that it covers."""
        ends = self._ends(i, state, sub)
        return ends[:, 0] * ends[:, 1]

    def _option(self, i: int, kind: int, state: _State, budget: float) -> _Move | None:
        """Pass i's best move of this kind within the budget, if it has one."""
        if state.dropped[i] or not self.movable[i]:
            return None
        if kind == _DROP:
            if not self.droppable[i]:
                return None
            f = self._fraction(i, state)
            loss = self.cell * float(f[self.count[self.idx[i]] == 1].sum())
            saved = self.length[i] - state.top[i] - state.bottom[i] + self.gain[i]
            if loss > budget:
                return None
            return _Move(float(_score(saved, loss, self.cell)), 0.0, loss)
        cuts = (state.top, state.bottom)
        here, other = cuts[kind][i], cuts[1 - kind][i]
        cap = min(self.depth[i, kind], self.length[i] - other - MIN_LENGTH_M)
        if cap <= here + 1e-9:
            return None
        step = self.g
        count = min(math.ceil((cap - here) / step), _MAX_LEVELS)  # longer cuts: several moves
        levels = np.minimum(here + step * np.arange(1, count + 1), cap)
        saved = levels - here
        sub = self.near_end[i][kind]
        ends = self._ends(i, state, sub)
        live = (self.count[self.idx[i][sub]] == 1) & (ends[:, 0] * ends[:, 1] > 0.0)
        now, rest = ends[live, kind], ends[live, 1 - kind]
        tau = self.tau[i][sub, kind][live]
        after = _ramp(tau[None, :] - levels[:, None], self.g)
        loss = self.cell * ((now[None, :] - after) * rest[None, :]).sum(axis=1)
        score = np.where(loss <= budget, _score(saved, loss, self.cell), -np.inf)
        j = int(np.argmax(score))
        if not np.isfinite(score[j]):
            return None
        return _Move(float(score[j]), float(levels[j]), float(loss[j]))

    def _apply(self, i: int, kind: int, cut: float, state: _State) -> None:
        if kind == _DROP:
            state.dropped[i] = True
            gone = self.idx[i][self._fraction(i, state) > 0.0]
        else:
            sub = self.near_end[i][kind]  # only samples near this end can change
            before = self._fraction(i, state, sub) > 0.0
            (state.top, state.bottom)[kind][i] = cut
            gone = self.idx[i][sub[before & ~(self._fraction(i, state, sub) > 0.0)]]
        np.subtract.at(self.count, gone, 1)

    def greedy(self, budget: float) -> _State:
        """Moves by metres saved per square metre given up, lazily re-scored, within budget."""
        n = len(self.passes)
        state = _State(np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool))
        saved_count = self.count.copy()
        version = np.zeros((n, 3), dtype=np.int64)
        heap: list[tuple[float, int, int, int, int]] = []
        tick = 0

        def offer(i: int, kinds: tuple[int, ...]) -> None:
            nonlocal tick
            for kind in kinds:
                version[i, kind] += 1
                opt = self._option(i, kind, state, budget)
                if opt is not None:
                    heapq.heappush(heap, (-opt.score, tick, i, kind, int(version[i, kind])))
                    tick += 1

        for i in np.flatnonzero(self.movable):
            offer(int(i), (_TOP, _BOTTOM, _DROP))
        while heap:
            _, _, i, kind, ver = heapq.heappop(heap)
            if ver != version[i, kind]:
                continue
            opt = self._option(i, kind, state, budget)
            if opt is None:
                continue
            rival = -heap[0][0] if heap else -math.inf
            if opt.score < rival:
                heapq.heappush(heap, (-opt.score, tick, i, kind, ver))
                tick += 1
                continue
            self._apply(i, kind, opt.cut, state)
            budget -= opt.loss
            # The other end's samples are its own unless the pass is short (sampled whole);
            # its stale entry is re-scored when it comes up anyway.
            again = (_TOP, _BOTTOM, _DROP) if self.droppable[i] else (kind,)
            offer(i, () if kind == _DROP else again)
        self.count = saved_count
        return state

    def trimmed(self, state: _State) -> list[Pass]:
        """The passes with the state's cuts applied, dropped ones left out, renumbered."""
        out: list[Pass] = []
        for i, p in enumerate(self.passes):
            if state.dropped[i]:
                continue
            low, high = state.bottom[i], state.top[i]
            if not self.movable[i] or (low == 0.0 and high == 0.0):
                out.append(dataclasses.replace(p, index=len(out)))
                continue
            cut_a, cut_b = (high, low) if self.flip[i] else (low, high)
            a = self.a[i] + cut_a * self.unit[i]
            b = self.b[i] - cut_b * self.unit[i]
            out.append(
                dataclasses.replace(
                    p, index=len(out), a=(float(a[0]), float(a[1])), b=(float(b[0]), float(b[1]))
                )
            )
        return out


def _unique_rows(mk: np.ndarray) -> np.ndarray:
    """Distinct integer (m, k) rows, sorted by m then k."""
    lo = mk.min(axis=0)
    span = int(mk[:, 1].max() - lo[1]) + 1
    key = np.unique((mk[:, 0] - lo[0]) * span + (mk[:, 1] - lo[1]))
    return np.column_stack([key // span + lo[0], key % span + lo[1]]).astype(np.int64)


def _score(saved: np.ndarray | float, loss: np.ndarray | float, cell: float) -> np.ndarray:
    """Metres saved per square metre given up; a free move ranks by the metres it saves."""
    return np.asarray(saved) / (np.asarray(loss) + 1e-9 * cell)


def _drop_gains(passes: list[Pass], radius: float) -> np.ndarray:
    """Turn length a dropped pass saves besides its own length (never negative).

    At the edge of its cell the tour turns into the pass once less; inside a cell two U-turns
    one strip over become one U-turn two strips over.
    """
    width = np.array([p.width_m for p in passes], dtype=float)
    one = _u_turns(width, radius)
    two = _u_turns(2.0 * width, radius)
    cells = np.array([p.cell_index for p in passes])
    same_before = np.r_[False, cells[1:] == cells[:-1]]
    same_after = np.r_[cells[:-1] == cells[1:], False]
    inside = same_before & same_after
    return np.maximum(np.where(inside, 2.0 * one - two, one), 0.0)


def _u_turns(offsets_m: np.ndarray, radius: float) -> np.ndarray:
    """Dubins length from a pass end into the reversed pass ``offsets_m`` to the side."""
    k = len(offsets_m)
    a = np.column_stack([np.zeros(k), np.zeros(k), np.full(k, math.pi / 2)])
    b = np.column_stack([offsets_m, np.zeros(k), np.full(k, -math.pi / 2)])
    return dubins_lengths(a, b, radius)
