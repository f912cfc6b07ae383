"""One vehicle's route over a subset of the passes: vertex ids, best directions, one GTSP solve.

Pass ids here are positions in the plan's list of passes, and vertex ids are those of the full
problem (:mod:`mission_planner.coverage.graph`: 0 = start, 1 + 2i = pass i up, 2 + 2i = down).
A fixed pass order only ever uses O(n) transits (:class:`TourLegs`): out to each pass, on to the
next one, home from each; they come from a weight matrix when one exists, else from 8n Dubins
lengths, so cutting and re-directing a tour of any size needs no matrix. :func:`solve_group` is
the unit of work the executors run (one :func:`~mission_planner.coverage.solve_tour.solve_tour`,
so a big group is solved in parts); it is a module-level function of one picklable argument so
that it can run in another process.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.graph import arrival_poses, departure_poses, entry_exit_arrays
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.types import Pass

__all__ = [
    "GroupJob",
    "GroupRoute",
    "TourLegs",
    "best_directions",
    "directions_along",
    "dubins_legs",
    "legs_from_weights",
    "pass_vertices",
    "solve_group",
    "sub_problem",
]


def pass_vertices(pass_ids: np.ndarray | list[int] | tuple[int, ...]) -> np.ndarray:
    """(m, 2) vertex ids of the passes: column 0 driven up, column 1 driven down."""
    ids = np.asarray(pass_ids, dtype=np.int64).reshape(-1)
    return np.column_stack([1 + 2 * ids, 2 + 2 * ids])


@dataclass(frozen=True)
class TourLegs:
    """Every transit a fixed pass order can use, per direction (0 = up, 1 = down), metres.

    ``leave[k, d]``: start -> the k-th pass driven d; ``back[k, d]``: its exit -> start;
    ``step[k, d, e]``: the k-th pass driven d -> the (k+1)-th driven e.
    """

    leave: np.ndarray  # (n, 2)
    back: np.ndarray  # (n, 2)
    step: np.ndarray  # (n - 1, 2, 2)

    def __len__(self) -> int:
        return int(self.leave.shape[0])

    def piece(self, start: int, stop: int) -> TourLegs:
        """The legs of the order's run [start, stop) driven on its own from the start."""
        return TourLegs(
            self.leave[start:stop], self.back[start:stop], self.step[start : max(stop - 1, start)]
        )


def legs_from_weights(
    weights: np.ndarray, pass_ids: np.ndarray | list[int] | tuple[int, ...]
) -> TourLegs:
    """The legs of this order read from a full problem's weight matrix."""
    v = pass_vertices(pass_ids)
    return TourLegs(weights[0, v], weights[v, 0], weights[v[:-1, :, None], v[1:, None, :]])


def dubins_legs(
    passes: list[Pass] | tuple[Pass, ...],
    pass_ids: np.ndarray | list[int] | tuple[int, ...],
    start_xy: tuple[float, float],
    turn_radius_m: float,
) -> TourLegs:
    """The legs of this order as Dubins lengths: 8n of them, the same values a full matrix
    (:func:`~mission_planner.coverage.graph.build_problem`) would hold."""
    ids = np.asarray(pass_ids, dtype=np.int64).reshape(-1)
    n = len(ids)
    entries, exits = entry_exit_arrays([passes[int(i)] for i in ids])
    leave = dubins_lengths(departure_poses(start_xy, entries), entries, turn_radius_m)
    back = dubins_lengths(exits, arrival_poses(exits, start_xy), turn_radius_m)
    src = np.repeat(exits.reshape(n, 2, 3)[:-1, :, None, :], 2, axis=2)  # (n - 1, d, e, 3)
    dst = np.repeat(entries.reshape(n, 2, 3)[1:, None, :, :], 2, axis=1)
    step = dubins_lengths(src.reshape(-1, 3), dst.reshape(-1, 3), turn_radius_m)
    return TourLegs(leave.reshape(n, 2), back.reshape(n, 2), step.reshape(max(n - 1, 0), 2, 2))


def directions_along(legs: TourLegs) -> tuple[np.ndarray, float]:
    """Directions (True = down) and transit length of the passes driven in the legs' order.

    The vehicle leaves the start and comes back to it. For a fixed order the best direction of
    every pass is a shortest path through a layered graph of two vertices per pass (Viterbi),
    exact in O(m); solvers and tour cuts leave directions that this can only improve.
    """
    m = len(legs)
    if m == 0:
        return np.zeros(0, dtype=bool), 0.0
    cost = legs.leave[0].astype(float)
    back = np.zeros((max(m - 1, 0), 2), dtype=np.int8)
    for k in range(m - 1):
        via = cost[:, None] + legs.step[k]
        back[k] = np.argmin(via, axis=0)
        cost = via[back[k], (0, 1)]
    cost = cost + legs.back[-1]
    d = int(np.argmin(cost))
    total = float(cost[d])
    down = np.empty(m, dtype=bool)
    down[-1] = d == 1
    for k in range(m - 2, -1, -1):
        d = int(back[k, d])
        down[k] = d == 1
    return down, total


def best_directions(
    weights: np.ndarray, pass_ids: np.ndarray | list[int] | tuple[int, ...]
) -> tuple[np.ndarray, float]:
    """:func:`directions_along` for this order, its legs read from ``weights``."""
    if len(np.asarray(pass_ids).reshape(-1)) == 0:
        return np.zeros(0, dtype=bool), 0.0
    return directions_along(legs_from_weights(weights, pass_ids))


def sub_problem(weights: np.ndarray, pass_ids: tuple[int, ...]) -> np.ndarray:
    """The full problem's weights restricted to the start and these passes, renumbered locally.

    Local pass k (vertices 1 + 2k, 2 + 2k) is ``pass_ids[k]``: the same layout as
    :func:`~mission_planner.coverage.graph.build_problem` on those passes, without recomputing
    a single Dubins length.
    """
    idx = np.concatenate([[0], pass_vertices(pass_ids).reshape(-1)])
    return weights[np.ix_(idx, idx)]


@dataclass(frozen=True)
class GroupJob:
    """One vehicle's GTSP: its passes (global ids, and the Pass values in that order), where it
    starts, and how to solve it. The worker computes its own Dubins lengths, which parallelises
    that too; groups above ``dense_max_passes`` are solved in spatial parts."""

    pass_ids: tuple[int, ...]
    start_xy: tuple[float, float]
    turn_radius_m: float
    solver: str
    time_limit_s: float
    seed: int
    passes: tuple[Pass, ...]
    dense_max_passes: int = DENSE_MAX_PASSES
    iterations: int | None = None


@dataclass(frozen=True)
class GroupRoute:
    """A vehicle's passes in driving order with directions, and its transit length (metres)."""

    pass_ids: tuple[int, ...]
    reverse: tuple[bool, ...]
    transit_m: float
    status: Literal["optimal", "feasible"]
    graph_time_s: float = 0.0
    solve_time_s: float = 0.0
    mode: str = "dense"


def solve_group(job: GroupJob) -> GroupRoute:
    """Solve one vehicle's tour from the start (dense or in parts), then re-choose directions."""
    t0 = time.perf_counter()
    passes = list(job.passes)
    if len(passes) != len(job.pass_ids):
        raise ValueError("GroupJob needs one Pass per pass id")
    status: Literal["optimal", "feasible"] = "optimal"  # one pass: the direction DP is exact
    local, mode, solve_s = [0], "dense", 0.0
    if len(passes) > 1:
        solved = solve_tour(
            passes,
            job.start_xy,
            job.turn_radius_m,
            solver=job.solver,
            time_limit_s=job.time_limit_s,
            seed=job.seed,
            dense_max_passes=job.dense_max_passes,
            iterations=job.iterations,
        )
        local = [s.pass_index for s in solved.tour.steps]
        status, mode, solve_s = solved.tour.status, solved.mode, solved.solve_time_s
    down, transit = directions_along(dubins_legs(passes, local, job.start_xy, job.turn_radius_m))
    total_s = time.perf_counter() - t0
    return GroupRoute(
        pass_ids=tuple(job.pass_ids[int(k)] for k in local),
        reverse=tuple(bool(x) for x in down),
        transit_m=transit,
        status=status,
        graph_time_s=max(total_s - solve_s, 0.0),
        solve_time_s=solve_s,
        mode=mode,
    )
