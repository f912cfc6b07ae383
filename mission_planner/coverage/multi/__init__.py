"""Several vehicles from one launch point: route clustering (DCRC) and area clustering (DCAC).

* :func:`route_clustering` solves one tour over all passes, cuts it exactly into at most K
  pieces with the least longest vehicle route, and re-solves each piece on its own.
* :func:`area_clustering` shares the passes out first, in bands of neighbouring strips (or
  wedges around the launch point), then solves one small GTSP per band, in parallel on an
  :class:`Executor`.
* :func:`min_separation` reports how close two boats come when all leave at once, or one
  after another (:func:`stagger_delays`).

Both planners return a :class:`MultiPlan` of :class:`VehiclePlan` (a Tour and its Path each);
:func:`plan_vehicles` picks one by name, as the CLI's ``--clustering`` does.
"""

from __future__ import annotations

from mission_planner.coverage.multi.area_clustering import (
    ORDERINGS,
    area_clustering,
    group_estimates,
    partition_passes,
)
from mission_planner.coverage.multi.executor import (
    Executor,
    ProcessExecutor,
    SerialExecutor,
    default_executor,
)
from mission_planner.coverage.multi.result import MultiPlan, VehiclePlan
from mission_planner.coverage.multi.route_clustering import route_clustering
from mission_planner.coverage.multi.separation import (
    Separation,
    min_separation,
    positions_along,
    stagger_delays,
)
from mission_planner.coverage.multi.split import TourSplit, min_max_partition, split_tour
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.types import Pass
from mission_planner.defaults import CLUSTERING
from mission_planner.errors import InvalidOption

__all__ = [
    "CLUSTERING",
    "ORDERINGS",
    "Executor",
    "MultiPlan",
    "ProcessExecutor",
    "Separation",
    "SerialExecutor",
    "TourSplit",
    "VehiclePlan",
    "area_clustering",
    "default_executor",
    "group_estimates",
    "min_max_partition",
    "min_separation",
    "partition_passes",
    "plan_vehicles",
    "positions_along",
    "route_clustering",
    "split_tour",
    "stagger_delays",
]


def plan_vehicles(
    method: str,
    passes: list[Pass],
    start_xy: tuple[float, float],
    turn_radius_m: float,
    vehicles: int,
    *,
    solver: str = "ortools",
    time_limit_s: float = 10.0,
    seed: int = 0,
    executor: Executor | None = None,
    dense_max_passes: int = DENSE_MAX_PASSES,
    iterations: int | None = None,
) -> MultiPlan:
    """Route (``"route"``) or area (``"area"``) clustering of ``passes`` over ``vehicles``.

    Tours over more than ``dense_max_passes`` passes are solved in spatial parts.
    """
    common = {
        "solver": solver,
        "time_limit_s": time_limit_s,
        "seed": seed,
        "executor": executor,
        "dense_max_passes": dense_max_passes,
        "iterations": iterations,
    }
    if method == "route":
        return route_clustering(passes, start_xy, turn_radius_m, vehicles, **common)
    if method == "area":
        return area_clustering(passes, start_xy, turn_radius_m, vehicles, **common)
    raise InvalidOption(f"unknown --clustering {method!r}; choose one of {', '.join(CLUSTERING)}")
