"""Area clustering (DCAC): share the passes out in space first, then one small GTSP per vehicle.

The passes are put in a line and that line is cut into at most K runs of neighbours:

* ``"sweep"`` (default): by the pass line's offset across the pass direction, i.e. in
  boustrophedon order. Each vehicle gets a band of adjacent strips between two lines
  parallel to the passes, so no two vehicles' areas overlap (bands are disjoint slabs), and
  inside a band the boat can drive out and back along the passes.
* ``"bearing"``: by the bearing of the pass midpoints from the launch point, wrapping at the
  widest empty bearing (the land side of a shore launch): wedges from the launch point. Long
  passes stick out of their wedge, so wedges overlap more; kept for comparison.

The cut is the exact min-max one (:mod:`.split`) under an estimate of each group's route:

    sum over its passes (pass length + the turn to the neighbouring pass)
    + distance to its nearest pass + distance to its farthest pass,

i.e. coverage plus turns plus going out to the group's far end and back. Among the cuts
with the least estimated longest route, the one with the least sum of squared estimates is
taken, which uses every vehicle and evens out the others.

Each group's GTSP is independent of the others, so they run on an :class:`Executor`
(processes by default); each worker builds its own Dubins matrix, which is K times smaller
in total than the full one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from typing import Literal

import numpy as np

from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.multi.common import check_inputs, map_largest_first, time_share
from mission_planner.coverage.multi.executor import Executor, default_executor
from mission_planner.coverage.multi.result import MultiPlan, vehicle_plan
from mission_planner.coverage.multi.routes import GroupJob, solve_group
from mission_planner.coverage.multi.split import min_max_partition
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.types import Pass
from mission_planner.errors import InvalidOption

__all__ = ["ORDERINGS", "Ordering", "area_clustering", "group_estimates", "partition_passes"]


def _turn_lengths(widths_m: np.ndarray, turn_radius_m: float) -> np.ndarray:
    """Dubins length from one pass's end into its neighbour one strip over, reversed."""
    k = len(widths_m)
    a = np.column_stack([np.zeros(k), np.zeros(k), np.full(k, math.pi / 2)])
    b = np.column_stack([widths_m, np.zeros(k), np.full(k, -math.pi / 2)])
    return dubins_lengths(a, b, turn_radius_m)


def _bearing_order(midpoints: np.ndarray, start_xy: tuple[float, float]) -> np.ndarray:
    """Passes by bearing from the start, beginning just after the widest empty bearing gap."""
    rel = midpoints - np.asarray(start_xy, dtype=float)
    bearing = np.arctan2(rel[:, 1], rel[:, 0])
    order = np.argsort(bearing, kind="stable")
    ring = bearing[order]
    gaps = np.diff(np.concatenate([ring, [ring[0] + 2 * math.pi]]))
    return np.roll(order, -(int(np.argmax(gaps)) + 1))


def _sweep_order(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Passes by their offset across the pass direction: neighbouring strips stay together."""
    d = b - a
    flip = (d @ d[np.argmax(np.hypot(*d.T))]) < 0  # one orientation for every pass
    d[flip] *= -1
    unit = d.sum(axis=0) / max(float(np.hypot(*d.sum(axis=0))), 1e-12)
    mid = 0.5 * (a + b)
    offset = mid[:, 1] * unit[0] - mid[:, 0] * unit[1]
    along = mid @ unit
    return np.lexsort((along, offset))


Ordering = Literal["sweep", "bearing"]
#: The ways to line passes up before the cut; the first is the default.
ORDERINGS: tuple[Ordering, ...] = ("sweep", "bearing")


def _pass_figures(
    passes: list[Pass], start_xy: tuple[float, float], turn_radius_m: float, ordering: Ordering
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pass order, per-pass work (length + neighbour turn) and distance from the start."""
    a = np.array([p.a for p in passes], dtype=float)
    b = np.array([p.b for p in passes], dtype=float)
    widths = np.array([p.width_m for p in passes], dtype=float)
    s = np.asarray(start_xy, dtype=float)
    work = np.hypot(*(b - a).T) + _turn_lengths(widths, turn_radius_m)
    reach = np.minimum(np.hypot(*(a - s).T), np.hypot(*(b - s).T))
    if ordering == "sweep":
        order = _sweep_order(a, b)
    elif ordering == "bearing":
        order = _bearing_order(0.5 * (a + b), start_xy)
    else:
        raise InvalidOption(f"unknown ordering {ordering!r}; choose one of {', '.join(ORDERINGS)}")
    return order, work, reach


def _group_columns(work: np.ndarray, reach: np.ndarray) -> Callable[[], Iterator[np.ndarray]]:
    """Estimated route of every run i..j of the lined-up passes, column by column."""
    cum = np.concatenate([[0.0], np.cumsum(work)])

    def columns() -> Iterator[np.ndarray]:
        for j in range(len(work)):
            seg = reach[j::-1]
            near = np.minimum.accumulate(seg)[::-1]
            far = np.maximum.accumulate(seg)[::-1]
            yield (cum[j + 1] - cum[: j + 1]) + near + far

    return columns


def partition_passes(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    vehicles: int,
    ordering: Ordering = "sweep",
) -> tuple[tuple[int, ...], ...]:
    """At most ``vehicles`` groups of pass ids, each a run of neighbours in ``ordering``.

    Groups, and the ids within each, come in that order.
    """
    order, work, reach = _pass_figures(passes, start_xy, turn_radius_m, ordering)
    runs, _ = min_max_partition(
        _group_columns(work[order], reach[order]), len(order), vehicles, spread="squares"
    )
    return tuple(tuple(int(p) for p in order[i:j]) for i, j in runs)


def group_estimates(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    groups: tuple[tuple[int, ...], ...],
) -> list[float]:
    """The partition's estimate of each group's route length (metres), for reports and tests."""
    _, work, reach = _pass_figures(passes, start_xy, turn_radius_m, "sweep")
    return [
        float(work[list(g)].sum() + reach[list(g)].min() + reach[list(g)].max()) for g in groups
    ]


def area_clustering(
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    vehicles: int,
    *,
    solver: str = "ortools",
    time_limit_s: float = 10.0,
    seed: int = 0,
    executor: Executor | None = None,
    ordering: Ordering = "sweep",
    dense_max_passes: int = DENSE_MAX_PASSES,
    iterations: int | None = None,
) -> MultiPlan:
    """Plan ``vehicles`` routes from ``start_xy``: groups first, then one GTSP per group.

    ``ordering`` is how passes are lined up before the cut (see the module). Each group's
    solver gets its share of ``time_limit_s`` by pass count, so the solvers together use about
    one time limit of CPU; on ``executor`` (default: processes) the wall time is that divided
    by the workers. Groups above ``dense_max_passes`` are solved in spatial parts.
    """
    check_inputs(passes, vehicles, time_limit_s)
    t0 = time.perf_counter()
    groups = partition_passes(passes, start_xy, turn_radius_m, vehicles, ordering)
    t1 = time.perf_counter()
    n = len(passes)
    jobs = [
        GroupJob(
            pass_ids=g,
            start_xy=start_xy,
            turn_radius_m=turn_radius_m,
            solver=solver,
            time_limit_s=time_share(time_limit_s, len(g), n),
            seed=seed + k,
            passes=tuple(passes[i] for i in g),
            dense_max_passes=dense_max_passes,
            iterations=iterations,
        )
        for k, g in enumerate(groups)
    ]
    routes = map_largest_first(
        executor or default_executor(), solve_group, jobs, lambda j: len(j.pass_ids)
    )
    t2 = time.perf_counter()
    plans = tuple(
        vehicle_plan(k, start_xy, route, passes, turn_radius_m) for k, route in enumerate(routes)
    )
    t3 = time.perf_counter()
    return MultiPlan(
        method="area",
        vehicles_requested=vehicles,
        vehicles=plans,
        planning_time_s=t3 - t0,
        timings_s={
            "partition": t1 - t0,
            "solve": t2 - t1,
            "path": t3 - t2,
            "graph_cpu": sum(r.graph_time_s for r in routes),
            "solve_cpu": sum(r.solve_time_s for r in routes),
        },
        solve_modes=tuple(sorted({r.mode for r in routes})),
    )
