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
covers the turns at both ends), in either direction. "Near" means in the same boustrophedon
cell: a straight line between two points of one cell stays in it, give or take its curved
ends, while two points a stone's throw apart across a peninsula are far apart by water.
Raising those weights at once keeps the next solve from trying every hop across the same
peninsula one round at a time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from mission_planner.coverage.graph import arrival_pose, departure_pose, entry_exit_arrays
from mission_planner.coverage.solvers import GtspProblem, GtspSolution
from mission_planner.coverage.types import Pass, Pose, Segment

__all__ = ["FAILED_TRANSIT_M", "LazyRounds", "TransitModel", "min_round_s", "solve_lazily"]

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
) -> tuple[GtspSolution, LazyRounds]:
    """Solve ``problem`` (built by ``build_problem`` from the same arguments) with real transits.

    ``problem.weights`` is updated in place. With ``price_returns`` False the edges back to
    vertex 0 keep their weights (a part of a bigger tour whose "end" is only a proxy, or a tour
    that ends anywhere, whose returns weigh nothing). The first solve starts from ``initial``
    (if given), every later one from the tour before it: its weights went up only where it
    was wrong, so the search starts next to the answer; ``warm`` says the solver does start
    there, so a later solve gets the shorter ``WARM_ROUND_SHARE`` of the time limit.

    ``time_limit_s`` bounds the solver's time over all rounds: the first gets
    ``FIRST_ROUND_SHARE`` of it, the later ones a share each of what is left (past it, a warm
    start only descends from the last tour; a cold one still gets ``COLD_ROUND_MIN_S``).
    Pricing is the transit model's work, not the search's: it is timed apart
    (``LazyRounds.pricing_time_s``).
    """
    entries, exits = entry_exit_arrays(passes)
    cells = np.repeat([p.cell_index for p in passes], 2)
    if end_xy is None:
        end_xy = (start.x_m, start.y_m) if isinstance(start, Pose) else start
    priced: set[tuple[int, int]] = set()
    raised = 0
    solution = solve_once(problem, FIRST_ROUND_SHARE * time_limit_s, initial)
    solver_s = solution.solve_time_s
    pricing_s = 0.0
    for rounds in range(1, MAX_ROUNDS + EXTRA_ROUNDS + 1):
        changed = False
        t_pricing = time.perf_counter()
        tour = np.asarray(solution.tour)
        for u, v in zip(tour, np.roll(tour, -1), strict=True):
            u, v = int(u), int(v)
            if (u, v) in priced or (v == 0 and not price_returns):
                continue
            priced.add((u, v))
            a, b = _edge_poses(u, v, entries, exits, start, end_xy)
            real = model.length(a, b)
            real = real if math.isfinite(real) else FAILED_TRANSIT_M
            if real > problem.weights[u, v] + 1e-6:
                if u and v and math.isfinite(real) and real < FAILED_TRANSIT_M:
                    _spread(problem.weights, exits, entries, cells, u, v, real, model.slack_m)
                problem.weights[u, v] = real
                raised += 1
                changed = True
        pricing_s += time.perf_counter() - t_pricing
        failed = bool((problem.weights[tour, np.roll(tour, -1)] >= FAILED_TRANSIT_M).any())
        # past MAX_ROUNDS, solve again only to get rid of a transit with no way through
        if (
            not changed
            or rounds >= MAX_ROUNDS + EXTRA_ROUNDS
            or (rounds >= MAX_ROUNDS and not failed)
        ):
            found = LazyRounds(rounds, len(priced), raised, not changed, solver_s, pricing_s)
            return solution, found
        share = WARM_ROUND_SHARE if warm else LATER_ROUND_SHARE
        later = max(min(time_limit_s * share, time_limit_s - solver_s), min_round_s(warm))
        solution = solve_once(problem, later, np.asarray(solution.tour))
        solver_s += solution.solve_time_s
    raise AssertionError("unreachable")  # pragma: no cover


def _spread(
    weights: np.ndarray,
    exits: np.ndarray,
    entries: np.ndarray,
    cells: np.ndarray,
    u: int,
    v: int,
    real: float,
    slack: float,
) -> None:
    """Raise the weights between exits near u and entries near v (and back) to their bound."""
    excess = real - slack - weights[u, v]
    cu, cv = cells[u - 1], cells[v - 1]
    if excess <= 0 or cu < 0 or cv < 0 or cu == cv:
        return
    radius = excess / 2
    ends = ((exits[u - 1, :2], entries[v - 1, :2]), (exits[v - 1, :2], entries[u - 1, :2]))
    for (a_xy, b_xy), (ca, cb) in zip(ends, ((cu, cv), (cv, cu)), strict=True):
        near_a = np.hypot(*(exits[:, :2] - a_xy).T)
        near_b = np.hypot(*(entries[:, :2] - b_xy).T)
        rows = np.flatnonzero((near_a < radius) & (cells == ca))
        cols = np.flatnonzero((near_b < radius) & (cells == cb))
        if len(rows) == 0 or len(cols) == 0:
            continue
        bound = real - slack - near_a[rows][:, None] - near_b[cols][None, :]
        block = weights[np.ix_(rows + 1, cols + 1)]
        weights[np.ix_(rows + 1, cols + 1)] = np.maximum(block, bound)


def _edge_poses(
    u: int,
    v: int,
    entries: np.ndarray,
    exits: np.ndarray,
    start: tuple[float, float] | Pose,
    end_xy: tuple[float, float],
) -> tuple[Pose, Pose]:
    """The poses an edge joins, as ``build_problem`` weighs it (vertex 0: start or end)."""
    if u == 0:
        target = Pose(*entries[v - 1])
        source = start if isinstance(start, Pose) else departure_pose(start, target)
        return source, target
    source = Pose(*exits[u - 1])
    if v == 0:
        return source, arrival_pose(source, end_xy)
    return source, Pose(*entries[v - 1])
