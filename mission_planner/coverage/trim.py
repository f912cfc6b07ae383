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

Once a tour is known, :meth:`Trimmer.trim` can trim again from the exact passes with the
tour's U-turns in the score (:func:`tour_turns`). A U-turn from one pass end into the
neighbouring pass, driven the other way, is as long as the ends are apart along the sweep plus
a constant (exact for Dubins when the passes are at least two turn radii apart), so cutting the
end that sticks out saves its length twice, in coverage and in the turn, and cutting the one
that is already short of its neighbour saves nothing. Trimming without the tour spends part of
its budget on the second kind.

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
import itertools
import math
from collections.abc import Sequence

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import MultiLineString, MultiPolygon, Polygon

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.tour import leg_lengths, transit_legs
from mission_planner.coverage.trim_greedy import KernelModel, KernelTurns, greedy
from mission_planner.coverage.types import Pass, Path, Pose, Tour
from mission_planner.coverage.verify import lines_coverage, pass_lines, path_lines
from mission_planner.errors import InvalidOption

__all__ = [
    "GRID_FRACTION",
    "Trimmer",
    "Turns",
    "check_coverage_target",
    "passes_coverage",
    "tour_turns",
    "trim_passes",
]

#: Lattice spacing of the area model, as a fraction of the swath.
GRID_FRACTION = 0.1
#: Share of the verified spare area the first greedy run may spend; the rest absorbs the
#: model's error.
BUDGET_MARGIN = 0.9
#: Share of the spare area a later trim may spend once the first has measured the model's error.
LEARNED_MARGIN = 0.97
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
    return Trimmer(passes, lake, swath_width_m, turn_radius_m, target).trim()[0]


@dataclasses.dataclass(frozen=True)
class Turns:
    """The U-turns of a tour, by pass end: ``partner[i, end]`` is the pass the tour turns into
    (or out of) at that end of pass i (-1: none), ``partner_end`` which end of it; and
    ``drop_gain[i]``, the transit the tour saves by going straight past pass i (nan: pass i
    is not on it)."""

    partner: np.ndarray
    partner_end: np.ndarray
    drop_gain: np.ndarray


class Trimmer:
    """One lake's trim model, built once, trimmed as often as asked (with or without a tour)."""

    def __init__(
        self,
        passes: Sequence[Pass],
        lake: MultiPolygon | Polygon,
        swath_width_m: float,
        turn_radius_m: float,
        target: float,
    ) -> None:
        self.passes = list(passes)
        self.lake = lake
        self.swath = swath_width_m
        self.target = check_coverage_target(target)
        self.model: _Model | None = None
        self.full = 1.0  # verified coverage of the exact passes (measured when trimming)
        self.spare_m2 = 0.0  # area the target lets go, verified on the exact passes
        self.error = 1.0  # area really lost per square metre the model counts, once measured
        #: What the last trim did: "trimmed", or why the passes came back exact.
        self.status = "not asked: coverage target 1"
        if self.target >= 1.0:
            return
        if not self.passes:
            self.status = "gave up: no passes"
            return
        self.full = passes_coverage(self.passes, lake, swath_width_m)
        if self.full <= self.target:
            self.status = (
                f"gave up: the exact passes cover {100 * self.full:.3f} %, no more than the "
                "target, so nothing can be let go"
            )
            return
        model = _Model(self.passes, lake, swath_width_m, turn_radius_m)
        if model.movable.any():
            self.model = model
            self.spare_m2 = (self.full - self.target) * float(lake.area)
            self.status = "not trimmed yet"
        else:
            self.status = "gave up: no pass end can move (only curved shoreline passes)"

    def trim(
        self, turns: Turns | None = None, dropped: Sequence[int] = ()
    ) -> tuple[list[Pass], list[int]]:
        """The trimmed passes (renumbered) and, for each, its index among the exact passes.

        ``turns`` (from :func:`tour_turns`) scores cuts by what they save on that tour too;
        ``dropped`` passes (exact indices: those the tour does not drive) stay dropped.
        """
        untouched = (list(self.passes), list(range(len(self.passes))))
        if self.model is None:
            return untouched
        # the first trim keeps a margin for the model's error; later ones know it
        margin = BUDGET_MARGIN if self.error == 1.0 else LEARNED_MARGIN
        budget = margin * self.spare_m2 / self.error
        for _ in range(MAX_TRIES):
            state = self.model.greedy(budget, turns, dropped)
            out, kept = self.model.trimmed(state)
            covered = passes_coverage(out, self.lake, self.swath)
            if covered >= self.target:
                lost = (self.full - covered) * float(self.lake.area)
                if state.spent > 0.01 * self.spare_m2 and lost > 0.0:
                    self.error = lost / state.spent
                self.status = "trimmed"
                return out, kept
            budget *= BACKOFF
        self.status = (
            f"gave up: no trimmed set verified at the target in {MAX_TRIES} tries; the exact "
            "passes are kept"
        )
        return untouched


def tour_turns(
    tour: Tour, passes: Sequence[Pass], kept: Sequence[int], trimmer: Trimmer, radius: float
) -> Turns | None:
    """The U-turns of a tour over trimmed ``passes`` (``kept``: their exact indices), by the
    exact passes' ends: a transit from one movable pass's end into the next pass's end on the
    same side, driven the other way, at most one and a half swaths across. And each pass's
    drop gain: the Dubins transits into and out of it less the one that would skip it."""
    model = trimmer.model
    if model is None:
        return None
    steps = tour.steps
    n = len(model.passes)
    partner = np.full((n, 2), -1, dtype=np.int64)
    partner_end = np.zeros((n, 2), dtype=np.int64)
    for s, t in itertools.pairwise(steps):
        i, j = kept[s.pass_index], kept[t.pass_index]
        if not (model.movable[i] and model.movable[j]):
            continue
        out_dir = model.unit[i] * (-1.0 if s.reverse else 1.0)
        in_dir = model.unit[j] * (-1.0 if t.reverse else 1.0)
        end_i = model.end_towards(i, out_dir)
        end_j = model.end_towards(j, -in_dir)
        across = abs(model.u[i] - model.u[j])
        if out_dir @ in_dir < -0.99 and end_i == end_j and across <= 3.0 * model.h:
            partner[i, end_i], partner_end[i, end_i] = j, end_j
            partner[j, end_j], partner_end[j, end_j] = i, end_i
    drop_gain = np.full(n, np.nan)
    drop_gain[[kept[s.pass_index] for s in steps]] = _skip_gains(tour, passes, radius)
    return Turns(partner, partner_end, drop_gain)


def _skip_gains(tour: Tour, passes: Sequence[Pass], radius: float) -> np.ndarray:
    """For each step of the tour: Dubins into it + out of it - from its predecessor straight to
    its successor (the start point at either end; nothing after the last of an open tour)."""
    legs = transit_legs(tour, list(passes))
    m = len(tour.steps)
    lengths = leg_lengths(legs, radius)
    into = lengths[:m]
    out = np.r_[lengths[1:], 0.0] if len(legs) == m else lengths[1:]
    start = (tour.start.x_m, tour.start.y_m)
    skips: list[tuple[Pose, Pose]] = []
    for k in range(m):  # from where step k is entered to where step k + 1 is
        source = legs[k][0]
        if k + 1 < m:
            target = legs[k + 1][1]
            if k == 0:
                source = departure_pose(start, target)
            skips.append((source, target))
        elif tour.closed and m > 1:
            skips.append((source, arrival_pose(source, start)))
    skip = leg_lengths(skips, radius)
    skip = np.r_[skip, np.zeros(m - len(skip))]
    return into + out - skip


@dataclasses.dataclass
class _State:
    """Greedy state: metres cut off each pass's bottom (low v) and top end, and drops."""

    bottom: np.ndarray
    top: np.ndarray
    dropped: np.ndarray
    spent: float = 0.0  # area given up, as the model counts it (m^2)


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
        self.gain = _drop_gains(passes, radius)
        self._cover(passes)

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

    def end_towards(self, i: int, direction: np.ndarray) -> int:
        """The end of pass i that lies in ``direction`` (a unit vector along the pass)."""
        return _TOP if float(direction @ self.e) > 0.0 else _BOTTOM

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
        i = np.flatnonzero(self.movable)
        m0, m1 = np.ceil((self.u[i] - h) / g), np.floor((self.u[i] + h) / g)
        top = (self.hi[i] - self.depth[i, _TOP] - g, self.hi[i] + h + g)
        bottom = (self.lo[i] - h - g, self.lo[i] + self.depth[i, _BOTTOM] + g)
        k0 = np.ceil(np.r_[top[0], bottom[0]] / g)
        k1 = np.floor(np.r_[top[1], bottom[1]] / g)
        mk = _lattice_blocks(np.r_[m0, m0], np.r_[m1, m1], k0, k1)
        mk = _unique_rows(mk) if len(mk) else np.zeros((0, 2), np.int64)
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
        # per pass end: the samples its cut can reach, as (ids, tau) ready for the kernels
        empty = (np.zeros(0, np.int64), np.zeros((0, 2)))
        end_samples: list[tuple[tuple[np.ndarray, np.ndarray], ...]] = [(empty, empty)] * n
        for i in np.flatnonzero(self.movable):
            self.idx[i], self.tau[i] = self._stadium(i)
            np.add.at(self.count, self.idx[i], 1)
            reach = self.depth[i] + self.g  # samples an end's cut can reach, per end
            near = [np.flatnonzero(self.tau[i][:, end] < reach[end]) for end in (_TOP, _BOTTOM)]
            end_samples[i] = tuple(
                (self.idx[i][s], np.ascontiguousarray(self.tau[i][s])) for s in near
            )
        self._fixed_cover(passes)
        self.arrays = self._kernel_arrays(end_samples)

    def _kernel_arrays(self, end_samples: list) -> KernelModel:
        """The model as the compiled greedy reads it: flags, sizes, and the samples of every
        pass and of every pass end (``end_samples``: ids and tau) as offsets into flat arrays."""
        n = len(self.passes)
        sizes = np.array([len(self.idx[i]) for i in range(n)], dtype=np.int64)
        p_off = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        ends = [end_samples[i][k] for i in range(n) for k in (_TOP, _BOTTOM)]
        e_sizes = np.array([len(ids) for ids, _ in ends], dtype=np.int64)
        e_off = np.concatenate([[0], np.cumsum(e_sizes)]).astype(np.int64)

        def flat(parts: list[np.ndarray], width: int) -> np.ndarray:
            shape = (0, width) if width else (0,)
            kept = [np.asarray(x).reshape((-1, width) if width else -1) for x in parts]
            return np.ascontiguousarray(np.concatenate(kept)) if kept else np.zeros(shape)

        return KernelModel(
            self.movable.astype(np.bool_),
            self.droppable.astype(np.bool_),
            np.ascontiguousarray(self.depth, dtype=float),
            self.length.astype(float),
            self.gain.astype(float),
            self.lo.astype(float),
            self.hi.astype(float),
            p_off,
            flat(self.idx, 0).astype(np.int64),
            flat(self.tau, 2).astype(float),
            e_off,
            flat([ids for ids, _ in ends], 0).astype(np.int64),
            flat([tau for _, tau in ends], 2).astype(float),
            float(self.g),
            float(self.cell),
            _MAX_LEVELS,
            MIN_LENGTH_M,
        )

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
            cand = _distinct(np.concatenate([np.asarray(c, np.int64) for c in near]))
            if len(cand):
                hit = cand[shapely.dwithin(line, points[cand], self.h)]
                self.count[hit] += 1

    # ---------------------------------------------------------------------------- greedy

    def greedy(
        self, budget: float, turns: Turns | None = None, dropped: Sequence[int] = ()
    ) -> _State:
        """The greedy's answer within ``budget`` (m^2): metres cut off each end, drops, and the
        area they cost as the model counts it (``trim_greedy.greedy``, compiled). ``dropped``
        passes are given up first, whatever they cost; ``turns`` puts a tour's U-turns in the
        score.
        """
        n = len(self.passes)
        forced = np.zeros(n, dtype=np.bool_)
        forced[np.asarray(dropped, dtype=np.int64)] = True
        if turns is None:
            none = np.full((n, 2), -1, np.int64)
            tour = KernelTurns(none, np.zeros((n, 2), np.int64), self.gain, False)
        else:
            tour = KernelTurns(turns.partner, turns.partner_end, turns.drop_gain, True)
        top, bottom, gone, spent = greedy(float(budget), self.count, forced, self.arrays, tour)
        return _State(bottom, top, gone, float(spent))

    def trimmed(self, state: _State) -> tuple[list[Pass], list[int]]:
        """The passes with the state's cuts applied, dropped ones left out, renumbered; and the
        index each had."""
        out: list[Pass] = []
        kept: list[int] = []
        for i, p in enumerate(self.passes):
            if state.dropped[i]:
                continue
            kept.append(i)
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
        return out, kept


def _distinct(values: np.ndarray) -> np.ndarray:
    """``np.unique`` of an integer array, by sorting: numpy 2.4 hashes integers instead, which
    took 2.4 s on 2 million keys here, against 0.03 s sorted."""
    ordered = np.sort(values)
    return ordered[np.r_[True, ordered[1:] != ordered[:-1]]] if len(ordered) else ordered


def _lattice_blocks(m0: np.ndarray, m1: np.ndarray, k0: np.ndarray, k1: np.ndarray) -> np.ndarray:
    """Every integer (m, k) with m0 <= m <= m1 and k0 <= k <= k1, block after block, as rows
    (one meshgrid per block was 0.1 s of Python on a lake's 1,500 pass ends)."""
    nm = np.maximum(m1 - m0 + 1, 0).astype(np.int64)
    nk = np.maximum(k1 - k0 + 1, 0).astype(np.int64)
    size = nm * nk
    block = np.repeat(np.arange(len(size)), size)
    offset = np.arange(len(block)) - np.repeat(np.cumsum(size) - size, size)
    m = m0.astype(np.int64)[block] + offset // nk[block]
    k = k0.astype(np.int64)[block] + offset % nk[block]
    return np.column_stack([m, k])


def _unique_rows(mk: np.ndarray) -> np.ndarray:
    """Distinct integer (m, k) rows, sorted by m then k."""
    lo = mk.min(axis=0)
    span = int(mk[:, 1].max() - lo[1]) + 1
    key = _distinct((mk[:, 0] - lo[0]) * span + (mk[:, 1] - lo[1]))
    return np.column_stack([key // span + lo[0], key % span + lo[1]]).astype(np.int64)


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
