"""plan(): the whole coverage pipeline, GeoJSON lake in, drivable verified path out.

As ``../shared/design.md`` draws it, each stage a plain function of the previous one's value:

    request  PlanRequest: every option checked before any work       (request.py)
    geo      read, validate, UTM                                      (geo/)
    layout   per vehicle kind: plane, boat, fenced plane -> Layout    (layout.py)
    trim     to the coverage target, if one is asked                 (coverage/trim.py)
    solve    one vehicle (GTSP, lazy transits) or a fleet             (coverage/)
    checks   coverage on the original outline, safe water, fence     -> summary

This module only wires and times them. It never prints: progress goes to the optional
callback. The missions and their checks are the next stage (``missions.plan_missions``).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from mission_planner.boat import BoatLayout, UnreachableWater, Water, WaterTransits, boat_checks
from mission_planner.boat.checks import inside_share
from mission_planner.coverage.multi import MultiPlan, min_separation, plan_vehicles, stagger_delays
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.trim import Trimmer
from mission_planner.coverage.trim_tour import solve_trimmed
from mission_planner.coverage.types import Cell, Pass, Path, Tour
from mission_planner.coverage.verify import coverage_fraction
from mission_planner.errors import InfeasiblePlan, InvalidOption, UnsafePlan
from mission_planner.gc_tuning import survivors_frozen
from mission_planner.geo import Area, load_area
from mission_planner.layout import (
    Layout,
    angle_cost_estimate,
    choose_outline,
    choose_sweep_angle,
    fence_layout,
    layout_boat,
    layout_plane,
    start_point,
    sweep_angle,
)
from mission_planner.request import PlanRequest
from mission_planner.summary import (
    BoatFigures,
    FenceFigures,
    FleetFigures,
    PlanSummary,
    SolveFigures,
    TrimFigures,
    UnreachableFigures,
    VehicleFigures,
)

__all__ = [
    "Plan",
    "PlanRequest",
    "angle_cost_estimate",
    "choose_outline",
    "choose_sweep_angle",
    "plan",
    "plan_request",
    "start_point",
]

StageProgress = Callable[[str, float], None]


@dataclass(frozen=True)
class Plan:
    """Everything a plan produced: the area, its passes, one tour and path per vehicle, figures."""

    area: Area
    swath_width_m: float
    turn_radius_m: float
    sweep_angle_rad: float
    cells: list[Cell] = field(repr=False)
    passes: list[Pass] = field(repr=False)
    tours: tuple[Tour, ...] = field(repr=False)
    paths: tuple[Path, ...] = field(repr=False)
    summary: PlanSummary = field(repr=False)
    timings_s: dict[str, float] = field(default_factory=dict)
    #: The water (a boat's, or a plane's fence) every transit keeps to; None for a free plane.
    transits: WaterTransits | None = field(default=None, repr=False)

    @property
    def tour(self) -> Tour:
        """The tour of a single-vehicle plan."""
        self._check_single()
        return self.tours[0]

    @property
    def path(self) -> Path:
        """The path of a single-vehicle plan."""
        self._check_single()
        return self.paths[0]

    def _check_single(self) -> None:
        if len(self.paths) != 1:
            raise InvalidOption(f"this plan has {len(self.paths)} vehicles: use .paths / .tours")


def plan(
    area_geojson: str | FilePath | dict[str, Any] | Area,
    *,
    progress: StageProgress | None = None,
    executor: Executor | None = None,
    **options: Any,
) -> Plan:
    """Plan the shortest Dubins coverage tour of a lake (all lengths in metres).

    ``options`` are a :class:`~mission_planner.request.PlanRequest`'s fields, checked before
    any work: ``swath_width`` and ``turn_radius`` (required); ``angle_deg`` the pass direction
    in degrees counter-clockwise from east (None: chosen by the plan's cost estimate);
    ``start_lonlat`` (default: the shore point nearest the first pass's entry, where a boat
    would be launched); ``solver``, ``graph``, ``time_limit_s``, ``seed`` and ``iterations``
    (a bound by work instead of time: with a seed, the same plan on any machine, the time
    limit only capping each solve); ``vehicles`` and ``clustering`` ("route" or "area",
    thesis 4.4), every vehicle leaving from and returning to the start; ``dense_max_passes``
    (above it the lake is solved in spatial parts, linear memory).

    ``vehicle`` (required, as there is no neutral default) "plane" is the thesis model
    (transits may cross land); "boat" keeps the whole path ``shore_margin_m`` inside the
    shoreline (see :mod:`mission_planner.boat`). ``speed_m_s`` defaults to the vehicle
    profile's cruise speed, as on the command line. A plane's
    ``fence`` (lon/lat GeoJSON) is an area the whole path must stay inside. A path that leaves
    its limit raises :class:`UnsafePlan`.

    ``coverage_target`` < 1 shortens and drops passes while the verified coverage stays at or
    above it (:mod:`mission_planner.coverage.trim`); 1 keeps every pass exact. ``stagger_s``
    delays vehicle k's start by (k - 1) x that many seconds in the separation report.
    ``finish`` "start" closes the tour at the start point; "anywhere" ends it where its last
    pass ends (one vehicle): the way home is then the mission's end action, not the plan's.

    ``executor`` (any ``concurrent.futures`` executor, e.g. a Dask client's) solves a fleet's
    parts, one per vehicle; by default this machine's processes.
    """
    request = PlanRequest(**options)
    return plan_request(area_geojson, request, progress=progress, executor=executor)


@survivors_frozen()
def plan_request(
    area_geojson: str | FilePath | dict[str, Any] | Area,
    request: PlanRequest,
    *,
    progress: StageProgress | None = None,
    executor: Executor | None = None,
) -> Plan:
    """The pipeline on a validated request: geo, layout, trim, solve, checks, summary (a
    fleet's parts solved on ``executor``)."""
    laps = _Laps(progress)
    area = area_geojson if isinstance(area_geojson, Area) else load_area(area_geojson)
    _check_fits(area, request.swath_width)
    laps("geo")
    if request.vehicle == "boat":
        layout = layout_boat(area, request)  # the sweep angle is chosen beside the water
        assert layout.boat is not None
        sweep = layout.boat.sweep_angle_rad
        laps("water")
    else:
        sweep = sweep_angle(area, request)
        laps("angle")
        layout = layout_plane(area, request, sweep)
        laps("passes")
    trimmer, passes = _trim(area, request, layout.passes)
    if trimmer is not None:
        laps("trim")
    if request.fence is not None:
        layout = fence_layout(area, request, layout, passes)
        laps("fence")
    with ThreadPoolExecutor(1) as background:
        # a boat's water left out is only reported: built while the tour is solved, at the
        # lowest priority, in the cores the solve leaves idle (GEOS releases the GIL)
        reports = None if layout.boat is None else background.submit(_left_out, layout.boat)
        if request.vehicles == 1:
            solved = _solve_one(request, layout, passes, trimmer, progress)
        else:
            solved = _solve_fleet(request, layout, passes, executor)
        laps("solve")  # the path is built with the tour
        if reports is not None:
            reports.result()
        summary = _checked_summary(area, request, layout, trimmer, solved, sweep)
    laps("verify")  # coverage, and a boat's safe water with it
    return Plan(
        area=area,
        swath_width_m=request.swath_width,
        turn_radius_m=request.turn_radius,
        sweep_angle_rad=sweep,
        cells=layout.cells,
        passes=solved.passes,
        tours=solved.tours,
        paths=solved.paths,
        summary=summary,
        timings_s=laps.timings,
        transits=layout.transits,
    )


class _Laps:
    """Stage timings, reported to the progress callback as each stage ends."""

    def __init__(self, progress: StageProgress | None) -> None:
        self.progress = progress
        self.timings: dict[str, float] = {}
        self._clock = time.perf_counter()

    def __call__(self, stage: str) -> None:
        now = time.perf_counter()
        self.timings[stage] = self.timings.get(stage, 0.0) + now - self._clock
        self._clock = now
        if self.progress is not None:
            self.progress(stage, 1.0)


@dataclass(frozen=True)
class _Solved:
    """The solve stage's result: the passes driven (trimmed), tours, paths and figures."""

    passes: list[Pass]
    tours: tuple[Tour, ...]
    paths: tuple[Path, ...]
    figures: SolveFigures
    fleet: MultiPlan | None = None


def _trim(
    area: Area, request: PlanRequest, passes: list[Pass]
) -> tuple[Trimmer | None, list[Pass]]:
    """The trim model (None at target 1) and the passes to solve over: a free plane's are
    trimmed with its tour later (``solve_trimmed``), the others once, here."""
    if request.coverage_target >= 1.0:
        return None, passes
    w, r = request.swath_width, request.turn_radius
    trimmer = Trimmer(passes, area.polygon, w, r, request.coverage_target)
    return trimmer, passes if request.free_plane else trimmer.trim()[0]


def _solve_one(
    request: PlanRequest,
    layout: Layout,
    passes: list[Pass],
    trimmer: Trimmer | None,
    progress: StageProgress | None,
) -> _Solved:
    """One vehicle: the GTSP tour (priced by water for a boat or a fence) and its path."""
    common: dict[str, Any] = {
        "solver": request.solver,
        "graph": request.graph,
        "time_limit_s": request.time_limit_s,
        "seed": request.seed,
        "progress": None if progress is None else _solver_progress(progress),
        "dense_max_passes": request.dense_max_passes,
        "closed": request.closed,
        "iterations": request.iterations,
    }
    start, r = layout.start_xy, request.turn_radius
    trim_rounds = None
    if trimmer is not None and request.free_plane:
        trimmed = solve_trimmed(trimmer, start, r, **common)
        passes, solved, path = trimmed.passes, trimmed.solved, trimmed.path
        trim_rounds = trimmed.rounds
    else:
        solved = solve_tour(passes, start, r, transits=layout.transits, **common)
        path = solved.path
        if path is None:
            drive = None if layout.transits is None else layout.transits.path
            path = tour_to_path(solved.tour, passes, r, drive)
    figures = SolveFigures(
        solver=solved.solver,
        solve_mode=solved.mode,
        solver_status=solved.tour.status,
        lower_bound_m=solved.tour.lower_bound_m,
        bound_method=solved.bound_method,
        solve_time_s=solved.solve_time_s,
        solve_rounds=None if solved.lazy is None else solved.lazy.rounds,
        transits_converged=None if solved.lazy is None else solved.lazy.converged,
        transits_closing_round=None if solved.lazy is None else solved.lazy.closing_round,
        trim_rounds=trim_rounds,
        pricing_time_s=None if solved.lazy is None else solved.lazy.pricing_time_s,
    )
    return _Solved(passes, (solved.tour,), (path,), figures)


def _solve_fleet(
    request: PlanRequest, layout: Layout, passes: list[Pass], executor: Executor | None
) -> _Solved:
    """Several vehicles: route or area clustering, each vehicle's part solved on ``executor``;
    a boat's transits made safe after the split (not re-solved)."""
    r = request.turn_radius
    fleet = plan_vehicles(
        request.clustering,
        passes,
        layout.start_xy,
        r,
        request.vehicles,
        solver=request.solver,
        time_limit_s=request.time_limit_s,
        seed=request.seed,
        dense_max_passes=request.dense_max_passes,
        iterations=request.iterations,
        executor=executor,
    )
    tours = tuple(v.tour for v in fleet.vehicles)
    paths = tuple(v.path for v in fleet.vehicles)
    if layout.transits is not None:
        paths = tuple(tour_to_path(t, passes, r, layout.transits.path) for t in tours)
    figures = SolveFigures(
        solver=request.solver,
        solve_mode=f"{request.clustering} clustering",
        solver_status="feasible",
        lower_bound_m=None,
        bound_method=None,
        solve_time_s=fleet.planning_time_s,
    )
    return _Solved(passes, tours, paths, figures, fleet)


def _checked_summary(
    area: Area,
    request: PlanRequest,
    layout: Layout,
    trimmer: Trimmer | None,
    solved: _Solved,
    sweep: float,
) -> PlanSummary:
    """Coverage verified on the original outline, the target, the boat's and the fence's
    checks (an unsafe path raises), and every figure of the plan."""
    paths = solved.paths
    union = Path(tuple(seg for p in paths for seg in p.segments))
    boat = None
    # the coverage on a thread while a boat's path is checked: each has single-threaded
    # steps (the cascaded union, the deep-water buffer) the other fills (Hartwell's boat:
    # the checks 7.1 -> 5.7 s on 2 cores)
    with ThreadPoolExecutor(1) as pool:
        coverage = pool.submit(coverage_fraction, area.polygon, union, request.swath_width)
        if layout.boat is not None and layout.transits is not None:
            assert layout.launch_xy is not None
            moved = math.dist(layout.launch_xy, layout.start_xy)
            boat = _boat_figures(
                area, layout.boat, layout.transits, paths, lambda: coverage.result()[1], moved
            )
        covered = coverage.result()[0]
    _check_target(covered, request.coverage_target)
    longest = max(p.length_m for p in paths)
    speed = request.speed_m_s
    summary = PlanSummary(
        vehicle=request.vehicle,
        area_km2=area.area_m2 / 1e6,
        cells=len(layout.cells),
        passes=len(solved.passes),
        sweep_angle_deg=math.degrees(sweep) % 180.0,
        coverage_length_m=union.coverage_length_m,
        transit_length_m=union.transit_length_m,
        total_length_m=union.length_m,
        estimated_time_s=longest / speed,
        speed_m_s=speed,
        coverage_fraction=covered,
        coverage_target=request.coverage_target,
        graph=request.graph,
        finish=request.finish,
        iterations=request.iterations,
        vehicles=len(paths),
        makespan_m=longest,
        outline_vertices=int(shapely.get_num_coordinates(area.polygon)),
        planning_vertices=int(shapely.get_num_coordinates(layout.outline)),
        solve=solved.figures,
        trim=_trim_figures(layout.passes, solved.passes, trimmer),
        fleet=None
        if solved.fleet is None
        else _fleet_figures(solved.fleet, paths, speed, request.stagger_s),
        fence=None if layout.fence_water is None else _fence_figures(layout.fence_water, paths),
        boat=boat,
    )
    _refuse_unsafe_path(summary, area)
    return summary


#: Closest approach between two boats (outside the launch zone) that earns a warning.
SEPARATION_WARNING_M = 20.0
#: Within this distance of the launch point boats are expected to be close.
LAUNCH_ZONE_M = 100.0


def _trim_figures(
    untrimmed: list[Pass], passes: list[Pass], trimmer: Trimmer | None
) -> TrimFigures | None:
    """What trimming to the coverage target changed, or why it changed nothing (nothing to
    say at target 1)."""
    if trimmer is None:
        return None
    return TrimFigures(
        passes_untrimmed=len(untrimmed),
        untrimmed_coverage_length_m=float(sum(p.length_m for p in untrimmed)),
        trim_status=trimmer.status,
    )


def _refuse_unsafe_path(summary: PlanSummary, area: Area) -> None:
    """A path that leaves its limit is never handed out: the check must read 100 %.

    The limit is safe water for a boat, the fence for a plane that has one.
    """
    checks = []
    if summary.fence is not None:
        fence = summary.fence
        checks.append(
            (
                fence.inside_fence_fraction,
                fence.first_outside_fence_xy,
                "the path leaves the fence",
                "",
            )
        )
    if summary.boat is not None:
        boat = summary.boat
        checks.append(
            (
                boat.inside_safe_water_fraction,
                boat.first_outside_safe_water_xy,
                "the boat path leaves safe water",
                f" the {boat.shore_margin_m:g} m margin",
            )
        )
    for inside, where, what, margin in checks:
        if inside >= 1.0:
            continue
        assert where is not None
        lon, lat = area.to_lonlat(np.array([where[0]]), np.array([where[1]]))
        raise UnsafePlan(
            f"{what} ({100 * inside:.3f} % inside{margin}; first at {lon[0]:.6f},{lat[0]:.6f}); "
            "no mission written: try a smaller --turn-radius, or a wider fence or a smaller "
            "--shore-margin"
        )


def _check_target(covered: float, coverage_target: float) -> None:
    """Never hand out a plan whose verified coverage is below the target it was asked for."""
    if coverage_target < 1.0 and covered < coverage_target:
        raise InfeasiblePlan(
            f"the plan covers {100 * covered:.3f} % of the lake (verified), below "
            f"--coverage-target {100 * coverage_target:g} %: even the untrimmed passes miss "
            "more than that allows (a shore margin leaves water out); lower the target, or "
            "use 1 to plan without one"
        )


def _fleet_figures(
    fleet: MultiPlan, paths: tuple[Path, ...], speed_m_s: float, stagger_s: float = 0.0
) -> FleetFigures:
    """Per-vehicle figures and the closest approach, vehicle k leaving (k - 1) x stagger late."""
    delays = stagger_delays(len(paths), stagger_s)
    sep = min_separation(
        list(paths), speed_m_s, 1.0, ignore_within_m=LAUNCH_ZONE_M, start_delays_s=delays
    )
    finish = max(d + p.length_m / speed_m_s for d, p in zip(delays, paths, strict=True))
    per_vehicle = tuple(  # the paths driven (a boat's transits re-routed after the split)
        VehicleFigures(
            vehicle=i + 1,
            passes=len(v.tour.steps),
            coverage_length_m=p.coverage_length_m,
            transit_length_m=p.transit_length_m,
            total_length_m=p.length_m,
            estimated_time_s=p.length_m / speed_m_s,
        )
        for i, (v, p) in enumerate(zip(fleet.vehicles, paths, strict=True))
    )
    close = None if sep.vehicles is None else (sep.vehicles[0] + 1, sep.vehicles[1] + 1)
    return FleetFigures(
        stagger_s=stagger_s,
        fleet_finish_s=finish,
        clustering=fleet.method,
        per_vehicle=per_vehicle,
        min_separation_m=sep.min_distance_m if math.isfinite(sep.min_distance_m) else None,
        min_separation_at_s=sep.time_s,
        min_separation_vehicles=close,
        separation_warning=bool(sep.min_distance_m < SEPARATION_WARNING_M),
    )


def _fence_figures(water: Water, paths: tuple[Path, ...]) -> FenceFigures:
    """Share of the path's 1 m samples inside the fence, and where it first leaves."""
    inside, first = inside_share(water, paths)
    return FenceFigures(inside_fence_fraction=inside, first_outside_fence_xy=first)


def _left_out(layout: BoatLayout) -> tuple[UnreachableWater, ...]:
    """The boat's water left out (cached on its water, for the figures), built by a thread
    at the lowest priority where Linux lets a thread have its own (nice is per thread
    there), so that it takes only the cores the solve leaves idle."""
    if sys.platform == "linux":
        with contextlib.suppress(OSError):
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
    return layout.water.unreachable


def _boat_figures(
    area: Area,
    layout: BoatLayout,
    transits: WaterTransits,
    paths: tuple[Path, ...],
    missed: Callable[[], BaseGeometry],
    launch_moved_m: float,
) -> BoatFigures:
    """The boat's independent checks, its pass counts and the water it cannot reach
    (``missed``: the lake the coverage check left uncovered, asked for last)."""
    water = layout.water
    unreachable = []
    for u in water.unreachable:
        lon, lat = area.to_lonlat(np.array([u.centroid_xy[0]]), np.array([u.centroid_xy[1]]))
        unreachable.append(UnreachableFigures(u.area_m2, float(lon[0]), float(lat[0]), u.reason))
    checks = boat_checks(water, paths, missed)
    return BoatFigures(
        shore_margin_m=water.shore_margin_m,
        straight_passes=layout.straight_passes,
        shoreline_passes=len(layout.passes) - layout.straight_passes,
        shoreline_rings=layout.rings,
        transits_routed=transits.routed,
        transits_failed=transits.failed,
        unreachable=tuple(unreachable),
        inside_safe_water_fraction=checks.inside_safe_fraction,
        first_outside_safe_water_xy=checks.first_outside_xy,
        min_shore_distance_m=checks.min_shore_distance_m,
        reachable_coverage_fraction=checks.reachable_coverage,
        unreachable_area_m2=checks.unreachable_area_m2,
        launch_moved_m=launch_moved_m,
    )


def _solver_progress(progress: StageProgress) -> Callable[[float, float | None], None]:
    def report(fraction: float, _best: float | None) -> None:
        progress("solve", min(max(fraction, 0.0), 0.999))

    return report


def _check_fits(area: Area, swath_width: float) -> None:
    """A swath wider than the lake is a typo (feet for metres?), not a plan."""
    across = min(_rectangle_sides(shapely.minimum_rotated_rectangle(area.polygon)))
    if swath_width > across:
        raise InvalidOption(
            f"--swath-width {swath_width:g} m is wider than the lake ({across:.0f} m across "
            "at its narrowest bounding width); check the units"
        )


def _rectangle_sides(rect: Any) -> tuple[float, float]:
    xy = shapely.get_coordinates(rect)
    if len(xy) < 4:
        return (0.0, 0.0)
    return (float(np.hypot(*(xy[1] - xy[0]))), float(np.hypot(*(xy[2] - xy[1]))))
