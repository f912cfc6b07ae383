"""The GTSP of a coverage plan: two vertices per pass (driven up or down), Dubins transit weights.

Vertex 0 is the start/end point; pass i driven up is vertex 1 + 2i and driven down 2 + 2i. The
weight u -> v is the Dubins length from the exit pose of u to the entry pose of v; pass lengths
are the same for every tour and are left out. The start point has no heading of its own: the
vehicle leaves it facing the first pass's entry and comes back facing the start, which makes
those transits real Dubins paths too.
"""

from __future__ import annotations

import math

import numpy as np

from mission_planner.coverage.dubins import dubins_length_matrix, dubins_lengths
from mission_planner.coverage.solvers.problem import GtspProblem
from mission_planner.coverage.types import Pass, Pose, TourStep

__all__ = [
    "WeightCache",
    "arrival_pose",
    "arrival_poses",
    "build_problem",
    "departure_pose",
    "departure_poses",
    "entry_exit_arrays",
    "start_weights",
    "steps_from_tour",
    "vertices_from_steps",
]


def entry_exit_arrays(passes: list[Pass]) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit poses of vertices 1..2n as (2n, 3) arrays (up then down for each pass)."""
    if any(p.route is not None for p in passes):
        return _pose_arrays(passes)
    a = np.array([p.a for p in passes], dtype=float).reshape(-1, 2)
    b = np.array([p.b for p in passes], dtype=float).reshape(-1, 2)
    h = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0])
    n = len(passes)
    entries = np.empty((2 * n, 3))
    exits = np.empty((2 * n, 3))
    lead = np.array([p.lead_in_m for p in passes], dtype=float)[:, None]
    u = np.column_stack([np.cos(h), np.sin(h)])
    entries[0::2] = np.column_stack([a - lead * u, h])  # a lead-in starts before the pass
    exits[0::2] = np.column_stack([b, h])
    entries[1::2] = np.column_stack([b + lead * u, h + math.pi])
    exits[1::2] = np.column_stack([a, h + math.pi])
    return entries, exits


def _pose_arrays(passes: list[Pass]) -> tuple[np.ndarray, np.ndarray]:
    """The same arrays pose by pose: curved passes end at a heading of their own."""
    entries = np.array([p.entry(rev).as_array() for p in passes for rev in (False, True)])
    exits = np.array([p.exit(rev).as_array() for p in passes for rev in (False, True)])
    return entries.reshape(-1, 3), exits.reshape(-1, 3)


class WeightCache:
    """The last pass-to-pass Dubins matrix, reused where pass ends did not move.

    A tour-aware trim re-cuts a few per cent of the passes it was given (79 of 1,540 ends on
    Lake Murray ne10m), so rows and columns of unmoved ends are copied instead of solved.
    """

    def __init__(self) -> None:
        self._last: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None

    def matrix(self, exits: np.ndarray, entries: np.ndarray, turn_radius_m: float) -> np.ndarray:
        """``dubins_length_matrix(exits, entries, turn_radius_m)``, from the last one in part."""
        last = self._last
        if last is None or last[0] != turn_radius_m:
            out = dubins_length_matrix(exits, entries, turn_radius_m)
        else:
            rows, cols = _same_rows(last[1], exits), _same_rows(last[2], entries)
            old_r, old_c = rows >= 0, cols >= 0
            out = np.empty((len(exits), len(entries)))
            out[np.ix_(old_r, old_c)] = last[3][np.ix_(rows[old_r], cols[old_c])]
            out[~old_r] = dubins_length_matrix(exits[~old_r], entries, turn_radius_m)
            out[np.ix_(old_r, ~old_c)] = dubins_length_matrix(
                exits[old_r], entries[~old_c], turn_radius_m
            )
        self._last = (turn_radius_m, exits.copy(), entries.copy(), out)
        return out


def _same_rows(old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """For each row of ``new``, the index of a bit-identical row of ``old`` (-1: none)."""
    where = {row.tobytes(): i for i, row in enumerate(old)}
    return np.array([where.get(row.tobytes(), -1) for row in new], dtype=np.int64)


def departure_pose(start_xy: tuple[float, float], target: Pose) -> Pose:
    """The start point, facing the target's position."""
    heading = math.atan2(target.y_m - start_xy[1], target.x_m - start_xy[0])
    return Pose(start_xy[0], start_xy[1], heading)


def arrival_pose(source: Pose, start_xy: tuple[float, float]) -> Pose:
    """The start point, reached facing away from the source (the way a straight run arrives)."""
    heading = math.atan2(start_xy[1] - source.y_m, start_xy[0] - source.x_m)
    return Pose(start_xy[0], start_xy[1], heading)


def build_problem(
    passes: list[Pass],
    start: tuple[float, float] | Pose,
    turn_radius_m: float,
    end_xy: tuple[float, float] | None = None,
    *,
    closed: bool = True,
    cache: WeightCache | None = None,
) -> GtspProblem:
    """The dense GTSP over passes x {up, down} plus the start/end vertex 0.

    ``start`` is a point (the vehicle leaves it facing the first pass) or a Pose (it leaves
    with that heading, e.g. the end of an earlier part of the tour). The tour ends at ``end_xy``
    (default: the start point), reached facing away from the last pass's exit; a tour that is
    not ``closed`` ends at its last pass, so every edge back to vertex 0 weighs nothing.
    ``cache`` keeps the pass-to-pass weights for the next build (see :class:`WeightCache`).
    """
    entries, exits = entry_exit_arrays(passes)
    n_v = 2 * len(passes) + 1
    weights = np.empty((n_v, n_v))
    if cache is None:
        weights[1:, 1:] = dubins_length_matrix(exits, entries, turn_radius_m)
    else:
        weights[1:, 1:] = cache.matrix(exits, entries, turn_radius_m)
    weights[0, 1:] = start_weights(start, entries, turn_radius_m)
    if end_xy is None:
        end_xy = (start.x_m, start.y_m) if isinstance(start, Pose) else start
    if closed:
        weights[1:, 0] = dubins_lengths(exits, arrival_poses(exits, end_xy), turn_radius_m)
    else:
        weights[1:, 0] = 0.0
    weights[0, 0] = 0.0
    np.fill_diagonal(weights, np.inf)  # never used: a vertex is visited once
    clusters = (np.array([0]),) + tuple(
        np.array([1 + 2 * i, 2 + 2 * i]) for i in range(len(passes))
    )
    return GtspProblem(weights=weights, clusters=clusters)


def start_weights(
    start: tuple[float, float] | Pose, entries: np.ndarray, turn_radius_m: float
) -> np.ndarray:
    """Row 0 of ``build_problem``'s weights: from the start to every entry. A problem built
    before its start was known (the next part of a lake, see ``coverage.partition``) gets
    its row here once it is."""
    return dubins_lengths(departure_poses(start, entries), entries, turn_radius_m)


def departure_poses(start: tuple[float, float] | Pose, entries: np.ndarray) -> np.ndarray:
    """Start poses towards every entry: the given Pose, or the point facing each entry."""
    if isinstance(start, Pose):
        return np.tile(start.as_array(), (len(entries), 1))
    sx, sy = start
    to_entry = np.arctan2(entries[:, 1] - sy, entries[:, 0] - sx)
    return np.column_stack([np.full(len(entries), sx), np.full(len(entries), sy), to_entry])


def arrival_poses(exits: np.ndarray, end_xy: tuple[float, float]) -> np.ndarray:
    """The end point, reached from every exit facing away from it (as ``arrival_pose``)."""
    ex, ey = end_xy
    from_exit = np.arctan2(ey - exits[:, 1], ex - exits[:, 0])
    return np.column_stack([np.full(len(exits), ex), np.full(len(exits), ey), from_exit])


def steps_from_tour(tour: np.ndarray) -> tuple[TourStep, ...]:
    """Tour vertex ids (starting at vertex 0) as passes with directions."""
    return tuple(
        TourStep(pass_index=(int(v) - 1) // 2, reverse=(int(v) - 1) % 2 == 1) for v in tour[1:]
    )


def vertices_from_steps(steps: tuple[TourStep, ...]) -> np.ndarray:
    """The inverse of ``steps_from_tour``: vertex ids from vertex 0 (a solver's warm start)."""
    ids = [1 + 2 * s.pass_index + (1 if s.reverse else 0) for s in steps]
    return np.array([0, *ids], dtype=np.int64)
