"""What a multi-vehicle plan produced: one tour and path per vehicle, and the fleet's figures."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mission_planner.coverage.multi.routes import GroupRoute
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.types import Pass, Path, Pose, Tour, TourStep

__all__ = ["MultiPlan", "VehiclePlan", "vehicle_plan"]


@dataclass(frozen=True)
class VehiclePlan:
    """One vehicle's share: its tour (global pass ids), the path it drives, and its lengths."""

    index: int
    tour: Tour = field(repr=False)
    path: Path = field(repr=False)
    coverage_length_m: float
    transit_length_m: float
    total_length_m: float

    @property
    def pass_indices(self) -> tuple[int, ...]:
        return tuple(s.pass_index for s in self.tour.steps)


@dataclass(frozen=True)
class MultiPlan:
    """Every vehicle's plan; the makespan is the longest vehicle route (metres).

    ``base_tour_length_m`` is the length of the single-vehicle tour that route clustering cut,
    with its directions re-chosen best (None for area clustering). ``solve_modes`` says how the
    tours were solved: route clustering's single tour ("given", "dense" or "parts") and then
    the modes its re-solves used; area clustering's group modes. ``vehicles`` may be fewer
    than ``vehicles_requested``: route clustering leaves a vehicle idle when it would not
    shorten the makespan, and no plan has more vehicles than passes.
    """

    method: str
    vehicles_requested: int
    vehicles: tuple[VehiclePlan, ...]
    planning_time_s: float
    timings_s: dict[str, float] = field(default_factory=dict)
    base_tour_length_m: float | None = None
    solve_modes: tuple[str, ...] = ()

    @property
    def makespan_m(self) -> float:
        return max((v.total_length_m for v in self.vehicles), default=0.0)

    @property
    def total_m(self) -> float:
        return float(sum(v.total_length_m for v in self.vehicles))

    @property
    def paths(self) -> list[Path]:
        return [v.path for v in self.vehicles]

    def summary(self, speed_m_s: float | None = None) -> dict[str, Any]:
        """Plain figures for plan.json: fleet totals and one entry per vehicle."""

        def seconds(m: float) -> float | None:
            return None if speed_m_s is None else m / speed_m_s

        return {
            "method": self.method,
            "vehicles_requested": self.vehicles_requested,
            "vehicles_used": len(self.vehicles),
            "makespan_m": self.makespan_m,
            "total_length_m": self.total_m,
            "estimated_makespan_s": seconds(self.makespan_m),
            "planning_time_s": self.planning_time_s,
            "base_tour_length_m": self.base_tour_length_m,
            "per_vehicle": [
                {
                    "vehicle": v.index + 1,
                    "passes": len(v.tour.steps),
                    "coverage_length_m": v.coverage_length_m,
                    "transit_length_m": v.transit_length_m,
                    "total_length_m": v.total_length_m,
                    "estimated_time_s": seconds(v.total_length_m),
                }
                for v in self.vehicles
            ],
        }


def vehicle_plan(
    index: int,
    start_xy: tuple[float, float],
    route: GroupRoute,
    passes: list[Pass],
    turn_radius_m: float,
) -> VehiclePlan:
    """Turn a solved route into the vehicle's Tour and drivable Path (lengths from the path)."""
    steps = tuple(
        TourStep(pass_index=p, reverse=r)
        for p, r in zip(route.pass_ids, route.reverse, strict=True)
    )
    tour = Tour(
        start=Pose(start_xy[0], start_xy[1], 0.0),
        steps=steps,
        transit_length_m=route.transit_m,
        status=route.status,
    )
    path = tour_to_path(tour, passes, turn_radius_m)
    return VehiclePlan(
        index=index,
        tour=tour,
        path=path,
        coverage_length_m=path.coverage_length_m,
        transit_length_m=path.transit_length_m,
        total_length_m=path.length_m,
    )
