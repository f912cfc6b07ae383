"""Lakes with thousands of passes: solve the tour in spatial parts, memory linear in passes.

The dense GTSP needs (2n + 1)^2 weights: 0.9 GB at 5,000 passes, 17 GB at 23,000 (Saimaa at
60 m). Above ``DENSE_MAX_PASSES`` the passes are split by recursive bisection of their midpoints
into parts of at most ``max_part`` passes, the parts are ordered by a small TSP over their
centroids from the start, and each part is solved as its own dense GTSP: from the pose where the
previous part ended (with its heading) to the centroid of the next part. Two parts' matrices
exist at a time: the next part's is built, and its transits priced ahead, on a thread while
this one is solved. What this gives up: tours that weave between parts; the price is measured in
bench/scale.py against the whole-lake solve where both fit.

``transit_lower_bound`` is valid for the whole problem at any size: every pass is entered once,
by a Dubins transit at least as long as the Euclidean distance, so summing each pass's cheapest
possible entry (exact Dubins over its K nearest exits, the K+1-th distance for all others) bounds
the tour's transit from below.
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.graph import (
    build_problem,
    departure_poses,
    entry_exit_arrays,
    start_weights,
    steps_from_tour,
)
from mission_planner.coverage.lazy import (
    LazyRounds,
    PricedAhead,
    TransitModel,
    min_round_s,
    price_ahead,
    solve_lazily,
)
from mission_planner.coverage.reductions import reduce
from mission_planner.coverage.solvers import WARM_STARTS, GtspProblem, ProgressCallback, solve
from mission_planner.coverage.types import Pass, Pose, TourStep

__all__ = [
    "DENSE_MAX_PASSES",
    "PART_MAX_PASSES",
    "PartsTour",
    "solve_in_parts",
    "split_passes",
    "transit_lower_bound",
]

#: Up to this many passes the whole lake is one dense GTSP (about 0.6 GB of weights at 4,000).
DENSE_MAX_PASSES = 4000
#: Largest part of a lake solved in parts (each one a dense GTSP of its own).
PART_MAX_PASSES = 2000
#: The parts' visiting order is searched this many perturbations per part (within a second):
#: on 8 to 64 random centroids the same order as a whole second's search, in 15-280 ms
#: (Hartwell's boat: 8 parts, 1.0 s -> 0.02 s).
ORDER_ITERATIONS_PER_PART = 100


class PartsTour(NamedTuple):
    """The steps of a tour solved in parts, the solver's time, and with a transit model the
    parts' lazy rounds together (their pricing time; converged: every part's did)."""

    steps: tuple[TourStep, ...]
    solver_time_s: float
    lazy: LazyRounds | None = None


def _midpoints(passes: list[Pass]) -> np.ndarray:
    return np.array([((p.a[0] + p.b[0]) / 2, (p.a[1] + p.b[1]) / 2) for p in passes])


def split_passes(passes: list[Pass], max_part: int) -> list[np.ndarray]:
    """Pass indices in parts of at most ``max_part``, by median cuts across the longer side."""
    mids = _midpoints(passes)
    parts: list[np.ndarray] = []
    todo = [np.arange(len(passes))]
    while todo:
        idx = todo.pop()
        if len(idx) <= max_part:
            parts.append(idx)
            continue
        xy = mids[idx]
        axis = int(np.argmax(xy.max(axis=0) - xy.min(axis=0)))
        order = idx[np.argsort(xy[:, axis], kind="stable")]
        half = len(order) // 2
        todo += [order[:half], order[half:]]
    return parts


def _order_parts(
    centroids: np.ndarray,
    start_xy: tuple[float, float],
    solver: str,
    seed: int,
    iterations: int | None = None,
) -> list[int]:
    """Visiting order of the parts: a TSP over their centroids from the start point, searched
    for at most ``ORDER_ITERATIONS_PER_PART`` perturbations a part (fewer with ``iterations``)."""
    bound = ORDER_ITERATIONS_PER_PART * len(centroids)
    iterations = bound if iterations is None else min(iterations, bound)
    pts = np.vstack([np.asarray(start_xy)[None, :], centroids])
    weights = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    np.fill_diagonal(weights, np.inf)
    problem = GtspProblem(weights, tuple(np.array([i]) for i in range(len(pts))))
    tour = solve(problem, solver, time_limit_s=1.0, seed=seed, iterations=iterations).tour
    return [int(v) - 1 for v in tour[1:]]


def solve_in_parts(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    *,
    solver: str,
    time_limit_s: float,
    seed: int = 0,
    graph: str = "complete",
    max_part: int = PART_MAX_PASSES,
    progress: ProgressCallback | None = None,
    transits: TransitModel | None = None,
    closed: bool = True,
    iterations: int | None = None,
) -> PartsTour:
    """Tour steps over all passes, solved part by part, within ``time_limit_s`` of solver time.

    A tour that is not ``closed`` ends in the last part wherever its last pass ends.

    A ``graph`` reduction applies to each part's own graph (``specified`` then alternates
    directions within each part).
    """
    parts = split_passes(passes, max_part)
    mids = _midpoints(passes)
    centroids = np.array([mids[part].mean(axis=0) for part in parts])
    order = _order_parts(centroids, start_xy, solver, seed, iterations)
    shared = None if transits is None else _OneAtATime(transits)

    def prepare(rank: int) -> _Prepared:
        """Part ``rank``'s problem (its start row waits for the part before it to end) and,
        with a transit model, its transits priced ahead."""
        sub = [passes[int(i)] for i in parts[order[rank]]]
        last = rank + 1 == len(order)
        end = start_xy if last else tuple(centroids[order[rank + 1]])
        provisional = tuple(centroids[order[rank]])  # replaced by where the last part ends
        problem = build_problem(
            sub, provisional, turn_radius_m, end_xy=end, closed=closed or not last
        )
        if graph != "complete":
            problem = reduce(problem, graph)
        ahead = None if shared is None else price_ahead(problem, sub, shared, end)
        return _Prepared(sub, end, problem, ahead, entry_exit_arrays(sub)[0])

    steps: list[TourStep] = []
    here: tuple[float, float] | Pose = start_xy
    done = 0
    solver_s = 0.0
    part_rounds: list[LazyRounds] = []
    # the next part is prepared on a thread while this one is solved: Dubins weights and
    # pricing ahead need only its passes (numba and GEOS release the GIL, and the solver's
    # walks are compiled), so two parts' matrices exist at a time
    with ThreadPoolExecutor(1) as preparing:
        upcoming = preparing.submit(prepare, 0)
        for rank, k in enumerate(order):
            part = parts[k]
            ready = upcoming.result()
            if rank + 1 < len(order):
                upcoming = preparing.submit(prepare, rank + 1)
            sub, end, problem = ready.passes, ready.end, ready.problem
            problem.weights[0, 1:] = start_weights(here, ready.entries, turn_radius_m)
            last = rank + 1 == len(order)
            # what is left of the limit, shared by passes: one slow part does not starve the
            # rest for long, and the parts together stay within it
            left = time_limit_s - solver_s
            share = max(left * len(part) / (len(passes) - done), min_round_s(solver in WARM_STARTS))
            if shared is None:
                solution = solve(
                    problem, solver, time_limit_s=share, seed=seed, iterations=iterations
                )
                solver_s += solution.solve_time_s
            else:
                solution, rounds = solve_lazily(
                    problem,
                    sub,
                    here,
                    end,
                    shared,
                    lambda p, t, warm: solve(
                        p, solver, time_limit_s=t, seed=seed, initial=warm, iterations=iterations
                    ),
                    share,
                    price_returns=last and closed,
                    warm=solver in WARM_STARTS,
                    ahead=ready.ahead,
                )
                solver_s += rounds.solver_time_s
                part_rounds.append(rounds)
            for step in steps_from_tour(solution.tour):
                steps.append(TourStep(int(part[step.pass_index]), step.reverse))
            here = passes[steps[-1].pass_index].exit(steps[-1].reverse)
            done += len(part)
            if progress is not None:
                progress(done / len(passes), None)
    lazy = None
    if part_rounds:
        lazy = LazyRounds(
            rounds=sum(r.rounds for r in part_rounds),
            priced=sum(r.priced for r in part_rounds),
            raised=sum(r.raised for r in part_rounds),
            converged=all(r.converged for r in part_rounds),
            solver_time_s=solver_s,
            pricing_time_s=sum(r.pricing_time_s for r in part_rounds),
            closing_round=any(r.closing_round for r in part_rounds),
        )
    return PartsTour(tuple(steps), solver_s, lazy)


class _Prepared(NamedTuple):
    """A part ready to solve but for its start row (see ``solve_in_parts``)."""

    passes: list[Pass]
    end: tuple[float, float]
    problem: GtspProblem
    ahead: PricedAhead | None
    #: the passes' entry poses, for the start row: built on the preparing thread (Hartwell's
    #: boat parts, curved passes among them, took 60 ms each between two parts' solves)
    entries: np.ndarray


class _OneAtATime:
    """A transit model shared by the thread solving a part and the one pricing the next part
    ahead: one call at a time (a model keeps caches and its searches' scratch arrays), but
    for the methods the model lists as safe to call at once (its ``THREAD_SAFE``)."""

    def __init__(self, model: TransitModel) -> None:
        self._model = model
        self._lock = threading.Lock()
        self._free = getattr(model, "THREAD_SAFE", frozenset())

    def __getattr__(self, name: str) -> Any:
        found = getattr(self._model, name)
        if not callable(found) or name in self._free:
            return found

        def one_at_a_time(*args: Any, **kwargs: Any) -> Any:
            with self._lock:
                return found(*args, **kwargs)

        return one_at_a_time


def transit_lower_bound(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    k: int = 16,
    *,
    closed: bool = True,
) -> float:
    """A valid lower bound on any tour's transit length (metres), in O(n k) memory.

    The way back to the start counts only for a ``closed`` tour.
    """
    entries, exits = entry_exit_arrays(passes)
    n_v = len(entries)
    owner = np.arange(n_v) // 2
    k_query = min(n_v, k + 2)  # +2: a pass's own two endpoints never enter it
    dist, idx = cKDTree(exits[:, :2]).query(entries[:, :2], k=k_query)
    dist, idx = dist.reshape(n_v, -1), idx.reshape(n_v, -1)
    beyond = dist[:, -1] if k_query < n_v else np.full(n_v, np.inf)
    rows = np.repeat(np.arange(n_v), idx.shape[1])
    cand = idx.ravel()
    d = dubins_lengths(exits[cand], entries[rows], turn_radius_m).reshape(n_v, -1)
    d[owner[idx] == owner[:, None]] = np.inf
    from_start = dubins_lengths(departure_poses(start_xy, entries), entries, turn_radius_m)
    best_entry = np.minimum(np.minimum(d.min(axis=1), beyond), from_start)
    per_pass = best_entry.reshape(-1, 2).min(axis=1)
    if not closed:
        bound = float(per_pass.sum())
        return bound if math.isfinite(bound) else 0.0
    sx, sy = start_xy
    home = np.column_stack(
        [np.full(n_v, sx), np.full(n_v, sy), np.arctan2(sy - exits[:, 1], sx - exits[:, 0])]
    )
    into_start = float(dubins_lengths(exits, home, turn_radius_m).min())
    bound = float(per_pass.sum()) + into_start
    return bound if math.isfinite(bound) else 0.0
