"""Lazy edge evaluation: solve on cheap weights, price the edges the tour uses, solve again.

The GTSP weights are Dubins lengths, which ignore obstacles. A transit model (a boat's water,
a plane's fence) knows the real length of a transit, but pricing all 4n^2 of them would cost
far more than the solve. Every Dubins length is a lower bound on the real one, so: solve, price
the edges the tour actually uses, raise their weights, and solve again until the tour uses only
priced edges. The last tour is then optimal for the real lengths whenever the solver proved it
optimal for the weights (every unpriced weight is still a lower bound).

One priced detour also teaches the solver about its neighbours: if the way from exit ``u`` to
entry ``v`` is ``L`` long, the way between any exit ``u'`` near ``u`` and entry ``v'`` near ``v``
is at least ``L - |uu'| - |vv'| - slack`` (the triangle inequality on water distances; the slack
covers the turns at both ends), in either direction. "Near" means joined by a straight line in
the water: the model's exact answer where it has one (``clear_lines``), else the same
boustrophedon cell (a straight line between two points of one cell stays in it, give or take
its curved ends), while two points a stone's throw apart across a peninsula are far apart by
water. Raising those weights at once keeps the next solve from trying every hop across the same
peninsula one round at a time.

A model that prices Dubins words in bulk (``word_lengths``) prices the likely transits before
the first solve (:meth:`_Pricer.ahead`). Even so, on real lakes each solve finds a few dozen
new cheap-looking transits across land, round after round; when the rounds run out, a closing
solve over priced transits only (:func:`_closing_solve`) ends with a tour that used no other.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.spatial import cKDTree

from mission_planner.coverage.graph import arrival_pose, departure_pose, entry_exit_arrays
from mission_planner.coverage.smallest import nearest_per_row
from mission_planner.coverage.solvers import GtspProblem, GtspSolution, tour_cost
from mission_planner.coverage.types import Pass, Pose, Segment

__all__ = [
    "FAILED_TRANSIT_M",
    "LazyRounds",
    "PricedAhead",
    "TransitModel",
    "min_round_s",
    "price_ahead",
    "solve_lazily",
]

#: Weight of a transit the model found no way through: a tour uses one only if it must.
FAILED_TRANSIT_M = 1e9
#: Solves at most (the first with most of the time limit, the rest with a share of it).
MAX_ROUNDS = 8
#: Further solves allowed while the tour still uses a transit the model found no way through.
EXTRA_ROUNDS = 4
#: The first solve's share of the time limit; the later ones share what is left.
FIRST_ROUND_SHARE = 0.6
#: Time of a later solve, as a share of the limit: from scratch, or from the tour before it
#: (a warm start needs far less: on Lake Monticello, boat at 60/8 m, 0.1 planned in 24 s what
#: 0.35 planned in 42 s, and 0.2 km shorter).
LATER_ROUND_SHARE = 0.35
WARM_ROUND_SHARE = 0.1
#: A later solve from scratch gets at least this long, even past the limit (OR-Tools may find
#: no tour at all in less); one from the last tour needs only its descent.
COLD_ROUND_MIN_S = 0.5
WARM_ROUND_MIN_S = 0.01
#: Before the first solve, each exit's this many cheapest entries (by Dubins weight) are priced
#: in bulk where the model can (a Dubins word that stays in the water; routing still waits).
AHEAD_PER_EXIT = 12
#: ... and then, a few times over, each exit's this many cheapest by the weights so far are
#: priced outright (routed if need be): the transits a tour uses most are then real.
AHEAD_ROUTED_PER_EXIT = 4
AHEAD_ROUTED_PASSES = 3


def min_round_s(warm: bool) -> float:
    """The least time a solve gets once the limit is spent: a warm-starting solver only
    descends from the tour it is given, a cold one needs a moment to find any tour."""
    return WARM_ROUND_MIN_S if warm else COLD_ROUND_MIN_S


class TransitModel(Protocol):
    """The real transit between two poses: its length (inf if impossible) and its path."""

    def length(self, a: Pose, b: Pose) -> float: ...

    def path(self, a: Pose, b: Pose) -> tuple[Segment, ...]: ...

    @property
    def slack_m(self) -> float:
        """How much longer than the water distance between two points a transit can be."""
        ...


@dataclass(frozen=True)
class LazyRounds:
    """What the lazy loop did: solves run, edges priced, and edges whose weight went up."""

    rounds: int
    priced: int
    raised: int
    converged: bool
    #: the solver's own time over all rounds, within the time limit (see ``solve_lazily``)
    solver_time_s: float = 0.0
    #: the transit model's time, pricing the tours' edges
    pricing_time_s: float = 0.0
    #: converged by a closing solve over priced transits only (see ``solve_lazily``)
    closing_round: bool = False


SolveOnce = Callable[[GtspProblem, float, np.ndarray | None], GtspSolution]
"""(problem, seconds, tour to start from or None) -> solution."""


def solve_lazily(
    problem: GtspProblem,
    passes: list[Pass],
    start: tuple[float, float] | Pose,
    end_xy: tuple[float, float] | None,
    model: TransitModel,
    solve_once: SolveOnce,
    time_limit_s: float,
    *,
    price_returns: bool = True,
    initial: np.ndarray | None = None,
    warm: bool = False,
    ahead: PricedAhead | None = None,
) -> tuple[GtspSolution, LazyRounds]:
    """Solve ``problem`` (built by ``build_problem`` from the same arguments) with real transits.

    ``problem.weights`` is updated in place. With ``price_returns`` False the edges back to
    vertex 0 keep their weights (a part of a bigger tour whose "end" is only a proxy, or a tour
    that ends anywhere, whose returns weigh nothing). The first solve starts from ``initial``
    (if given), every later one from the tour before it: its weights went up only where it
    was wrong, so the search starts next to the answer; ``warm`` says the solver does start
    there, so a later solve gets the shorter ``WARM_ROUND_SHARE`` of the time limit.

    ``time_limit_s`` bounds the solver's time over all rounds: the first gets
    ``FIRST_ROUND_SHARE`` of it, the later ones a share each of what is left. Once it is
    spent the rounds end (by the closing solve), unless the tour uses a transit with no way
    through: past it, a warm start only descends from the last tour, a cold one still gets
    ``COLD_ROUND_MIN_S``. (Rounds of descent only, past the limit, were 72 -> 43-48 solves
    and their pricing on Hartwell's boat in parts, for tours 0.3-1 % shorter.)
    Pricing is the transit model's work, not the search's: it is timed apart
    (``LazyRounds.pricing_time_s``). The first solve's lower bound holds for every later one
    (weights only rise), so they take it as known instead of each proving a new one (on Lake
    Murray's boat the proofs were 3.1 s of the 10 s search); the bound reported is the first's.
    ``ahead``: this problem's :func:`price_ahead`, done already (e.g. on another thread while
    an earlier part was solved); else it is done here.
    """
    if end_xy is None:
        end_xy = (start.x_m, start.y_m) if isinstance(start, Pose) else start
    if ahead is None:
        ahead = price_ahead(problem, passes, model, end_xy)
    assert ahead.pricer.problem is problem, "priced ahead for another problem"
    pricer = ahead.pricer
    pricer.start = start
    raised, pricing_s = ahead.raised, ahead.seconds
    solution = solve_once(problem, FIRST_ROUND_SHARE * time_limit_s, initial)
    solver_s = solution.solve_time_s
    if solution.lower_bound is not None:  # the rounds only raise weights: it holds for them
        problem = dataclasses.replace(problem, known_lower_bound=solution.lower_bound)
    for rounds in range(1, MAX_ROUNDS + EXTRA_ROUNDS + 1):
        t_pricing = time.perf_counter()
        tour = np.asarray(solution.tour)
        used = [
            (int(u), int(v))
            for u, v in zip(tour, np.roll(tour, -1), strict=True)
            if price_returns or v != 0
        ]
        changed = pricer.price([edge for edge in used if edge not in pricer.priced])
        raised += changed
        pricing_s += time.perf_counter() - t_pricing
        failed = bool((problem.weights[tour, np.roll(tour, -1)] >= FAILED_TRANSIT_M).any())
        share = WARM_ROUND_SHARE if warm else LATER_ROUND_SHARE
        later = max(min(time_limit_s * share, time_limit_s - solver_s), min_round_s(warm))
        # past MAX_ROUNDS or the time limit, solve again only to get rid of a transit with no
        # way through: else the closing solve ends the rounds
        more = rounds < MAX_ROUNDS and solver_s < time_limit_s
        if changed and rounds < MAX_ROUNDS + EXTRA_ROUNDS and (more or failed):
            solution = solve_once(problem, later, np.asarray(solution.tour))
            solver_s += solution.solve_time_s
            continue
        closing = bool(changed)
        if closing:
            solution = _closing_solve(
                problem, pricer.priced, solution, solve_once, later, price_returns
            )
            solver_s += solution.solve_time_s
        solves = rounds + closing
        found = LazyRounds(solves, len(pricer.priced), raised, True, solver_s, pricing_s, closing)
        return solution, found
    raise AssertionError("unreachable")  # pragma: no cover


@dataclass(frozen=True)
class PricedAhead:
    """A problem's likely transits priced before its first solve (:meth:`_Pricer.ahead`):
    the pricer that did it, how many weights went up, and in how long."""

    pricer: _Pricer
    raised: int
    seconds: float


def price_ahead(
    problem: GtspProblem,
    passes: list[Pass],
    model: TransitModel,
    end_xy: tuple[float, float],
) -> PricedAhead:
    """Price ``problem``'s likely transits (pass to pass: its start may not be known yet)."""
    t0 = time.perf_counter()
    pricer = _Pricer(problem, passes, model, None, end_xy)
    raised = pricer.ahead()
    return PricedAhead(pricer, raised, time.perf_counter() - t0)


#: Weight of an unpriced transit in the closing solve: no tour of priced ones is that long.
CLOSING_BARRIER_M = 1e8


def _closing_solve(
    problem: GtspProblem,
    priced: set[tuple[int, int]],
    last: GtspSolution,
    solve_once: SolveOnce,
    seconds: float,
    price_returns: bool,
) -> GtspSolution:
    """The rounds ran out with a tour that was priced only after its solve: solve once more
    from it with every unpriced transit barred (``CLOSING_BARRIER_M``), so the tour that comes
    back is one whose every transit was real before the solve (the last tour itself is one:
    every transit of it is priced now). Returns to vertex 0 keep their weights when they
    are not priced (``price_returns`` False). The weights keep the bars.

    The tour is then only "feasible": a bound or proof over barred weights says nothing
    about the real problem, so the last unbarred solve's bound is kept.
    """
    weights = problem.weights
    u, v = (np.array(side, dtype=np.int64) for side in zip(*priced, strict=True))
    kept = weights[u, v].copy()
    returns = weights[:, 0].copy()
    weights[np.isfinite(weights)] = CLOSING_BARRIER_M
    weights[u, v] = kept
    if not price_returns:
        weights[:, 0] = returns
    solution = solve_once(problem, seconds, np.asarray(last.tour))
    tour = np.asarray(solution.tour)
    if (weights[tour, np.roll(tour, -1)] >= CLOSING_BARRIER_M).any():
        tour = np.asarray(last.tour)
        solution = dataclasses.replace(solution, tour=tour, cost=tour_cost(weights, tour))
    return dataclasses.replace(solution, status="feasible", lower_bound=last.lower_bound)


class _Pricer:
    """One problem's edges priced by the transit model: the weights raised, what is priced."""

    def __init__(
        self,
        problem: GtspProblem,
        passes: list[Pass],
        model: TransitModel,
        start: tuple[float, float] | Pose | None,
        end_xy: tuple[float, float],
    ) -> None:
        """``start`` may wait (None) until the first solve: pricing ahead needs no start."""
        self.problem = problem
        self.entries, self.exits = entry_exit_arrays(passes)
        self.cells = np.repeat([p.cell_index for p in passes], 2)
        # the pass ends near a priced transit's, found for every raise (_spread)
        self.trees = pose_trees(self.exits, self.entries)
        self.model = model
        self.start, self.end_xy = start, end_xy
        self.priced: set[tuple[int, int]] = set()

    def _joined(
        self, xy: np.ndarray, cell: int, points: np.ndarray, cells: np.ndarray
    ) -> np.ndarray:
        """Which points (n, 2) a straight line from ``xy`` reaches in the water: the model's
        exact answer where it has one (``clear_lines``), else those in the same boustrophedon
        cell (a straight line between two points of one cell stays in it, give or take its
        curved ends; a curved pass has no cell, -1)."""
        clear = getattr(self.model, "clear_lines", None)
        if clear is not None:
            return clear(xy, points)
        return (cells == cell) & (cell >= 0)

    def _spreads(self, u: int, v: int) -> bool:
        """Whether a raised weight u -> v raises its neighbours': always with a model that
        answers ``clear_lines``; by cells only between two different cells."""
        if hasattr(self.model, "clear_lines"):
            return True
        cu, cv = self.cells[u - 1], self.cells[v - 1]
        return bool(cu >= 0 and cv >= 0 and cu != cv)

    def price(self, edges: list[tuple[int, int]]) -> int:
        """Price the edges (u, v), raise their weights (and by the triangle inequality their
        neighbours', see the module's docstring), mark them priced; how many went up."""
        weights, raised = self.problem.weights, 0
        for u, v in edges:
            self.priced.add((u, v))
            a, b = _edge_poses(u, v, self.entries, self.exits, self.start, self.end_xy)
            real = self.model.length(a, b)
            real = real if math.isfinite(real) else FAILED_TRANSIT_M
            if real > weights[u, v] + 1e-6:
                if u and v and real < FAILED_TRANSIT_M and self._spreads(u, v):
                    slack = self.model.slack_m
                    _spread(
                        weights,
                        self.exits,
                        self.entries,
                        self.trees,
                        self.cells,
                        u,
                        v,
                        real,
                        slack,
                        self._joined,
                    )
                weights[u, v] = real
                raised += 1
        return raised

    def ahead(self) -> int:
        """Price the transits a tour is most likely to use before the first solve; how many
        weights went up.

        Only for a model that prices Dubins words in bulk (its ``word_lengths``): each exit's
        ``AHEAD_PER_EXIT`` cheapest entries that way, then each exit's
        ``AHEAD_ROUTED_PER_EXIT`` cheapest by the weights so far outright, routed if need be,
        until those are all real (at most ``AHEAD_ROUTED_PASSES`` times). The first solve
        then sees real prices where tours go most, and fewer surprises are left to the
        rounds (Lake Murray's boat tour: 4,662 -> 4,616 km with the closing solve).
        """
        bulk = getattr(self.model, "word_lengths", None)
        weights = self.problem.weights[1:, 1:]  # pass to pass (a view)
        if bulk is None or weights.shape[1] < 2:
            return 0
        rows, cols = _cheapest(weights, AHEAD_PER_EXIT)
        lengths = bulk(self.exits[rows], self.entries[cols])
        found = np.isfinite(lengths)
        rows, cols, real = rows[found], cols[found], lengths[found]
        up = real > weights[rows, cols] + 1e-6
        weights[rows[up], cols[up]] = real[up]
        self.priced.update(zip((rows + 1).tolist(), (cols + 1).tolist(), strict=True))
        raised = int(up.sum())
        for _ in range(AHEAD_ROUTED_PASSES):
            rows, cols = _cheapest(weights, AHEAD_ROUTED_PER_EXIT)
            todo = [(r + 1, c + 1) for r, c in zip(rows.tolist(), cols.tolist(), strict=True)]
            todo = [edge for edge in todo if edge not in self.priced]
            if not todo:
                break
            raised += self.price(todo)
        return raised


def _cheapest(weights: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Each row's ``k`` lowest finite weights to another pass, as (rows, cols) index arrays."""
    k = min(k, weights.shape[1] - 1)
    cols, values = nearest_per_row(weights, k)
    rows = np.repeat(np.arange(len(weights)), k)
    cols, values = cols.ravel(), values.ravel()
    keep = np.isfinite(values) & (rows // 2 != cols // 2)
    return rows[keep], cols[keep]


def _spread(
    weights: np.ndarray,
    exits: np.ndarray,
    entries: np.ndarray,
    trees: tuple[cKDTree, cKDTree],
    cells: np.ndarray,
    u: int,
    v: int,
    real: float,
    slack: float,
    joined: Callable[[np.ndarray, int, np.ndarray, np.ndarray], np.ndarray],
) -> None:
    """Raise the weights between exits near u and entries near v (and back) to their bound.

    ``trees`` index the exits' and the entries' positions. ``joined(xy, cell, points,
    cells)`` says which points a straight line from ``xy`` (of ``cell``) reaches in the
    water: only those are near in the triangle inequality's sense.
    """
    excess = real - slack - weights[u, v]
    if excess <= 0:
        return
    radius = excess / 2
    # from near u's exit to near v's entry, and back: the water distance is symmetric, so
    # a way from near v's entry to near u's exit is bounded the same (from those two points)
    x_u, e_v, cu, cv = exits[u - 1, :2], entries[v - 1, :2], cells[u - 1], cells[v - 1]
    for a_xy, b_xy, cell_a, cell_b in ((x_u, e_v, cu, cv), (e_v, x_u, cv, cu)):
        rows, near_a = _within(trees[0], exits, a_xy, radius)
        cols, near_b = _within(trees[1], entries, b_xy, radius)
        joined_a = joined(a_xy, cell_a, exits[rows, :2], cells[rows])
        joined_b = joined(b_xy, cell_b, entries[cols, :2], cells[cols])
        rows, near_a, cols, near_b = (
            rows[joined_a],
            near_a[joined_a],
            cols[joined_b],
            near_b[joined_b],
        )
        if len(rows) == 0 or len(cols) == 0:
            continue
        bound = real - slack - near_a[:, None] - near_b[None, :]
        block = weights[np.ix_(rows + 1, cols + 1)]
        weights[np.ix_(rows + 1, cols + 1)] = np.maximum(block, bound)


def pose_trees(exits: np.ndarray, entries: np.ndarray) -> tuple[cKDTree, cKDTree]:
    """Spatial indexes of the exits' and the entries' positions (for :func:`_spread`)."""
    return cKDTree(exits[:, :2]), cKDTree(entries[:, :2])


def _within(
    tree: cKDTree, poses: np.ndarray, xy: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """The poses (indices, in order) strictly within ``radius`` of ``xy``, and how far."""
    found = np.sort(np.asarray(tree.query_ball_point(xy, radius), dtype=np.int64))
    dist = np.hypot(*(poses[found, :2] - xy).T)
    keep = dist < radius
    return found[keep], dist[keep]


def _edge_poses(
    u: int,
    v: int,
    entries: np.ndarray,
    exits: np.ndarray,
    start: tuple[float, float] | Pose | None,
    end_xy: tuple[float, float],
) -> tuple[Pose, Pose]:
    """The poses an edge joins, as ``build_problem`` weighs it (vertex 0: start or end)."""
    if u == 0:
        assert start is not None, "an edge from the start priced before the start is known"
        target = Pose(*entries[v - 1])
        source = start if isinstance(start, Pose) else departure_pose(start, target)
        return source, target
    source = Pose(*exits[u - 1])
    if v == 0:
        return source, arrival_pose(source, end_xy)
    return source, Pose(*entries[v - 1])
