"""plan(): the whole coverage pipeline, GeoJSON lake in, drivable verified path out.

geo (validate, UTM) -> simplify -> decompose -> passes -> GTSP -> solve -> path -> verify.
Each stage is a plain function of the previous one's value; this module only wires them and
times them. It never prints: progress goes to the optional callback.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point
from shapely.ops import nearest_points

from mission_planner.boat import (
    DEFAULT_SHORE_MARGIN_M,
    BoatLayout,
    WaterTransits,
    boat_checks,
    layout_boat,
)
from mission_planner.boat.water import inside_point
from mission_planner.coverage.decomposition import cells_as_polygons, decompose
from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.multi import (
    MultiPlan,
    min_separation,
    plan_vehicles,
    stagger_delays,
)
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.passes import covering_spans, make_passes
from mission_planner.coverage.reductions import parse_graph
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.trim import Trimmer, check_coverage_target
from mission_planner.coverage.trim_tour import solve_trimmed
from mission_planner.coverage.types import FINISHES, Cell, Pass, Path, Tour
from mission_planner.errors import InfeasiblePlan, InvalidOption, UnsafePlan
from mission_planner.fence import fence_figures, fenced_water, load_fence
from mission_planner.geo import Area, load_area
from mission_planner.verify import coverage_fraction

__all__ = [
    "Plan",
    "angle_cost_estimate",
    "choose_outline",
    "choose_sweep_angle",
    "plan",
    "start_point",
]

StageProgress = Callable[[str, float], None]

#: Outline tolerances tried, as fractions of the swath: all far below the footprint.
SIMPLIFY_FRACTIONS = (0.01, 0.03, 0.1, 0.2)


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
    summary: dict[str, Any] = field(default_factory=dict)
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
    swath_width: float,
    turn_radius: float,
    angle_deg: float | None = None,
    start_lonlat: tuple[float, float] | None = None,
    solver: str = "native",
    graph: str = "complete",
    time_limit_s: float = 10.0,
    seed: int = 0,
    speed_m_s: float = 2.0,
    vehicles: int = 1,
    clustering: str = "route",
    dense_max_passes: int = DENSE_MAX_PASSES,
    progress: StageProgress | None = None,
    vehicle: str = "plane",
    shore_margin_m: float = DEFAULT_SHORE_MARGIN_M,
    coverage_target: float = 1.0,
    stagger_s: float = 0.0,
    fence: str | FilePath | dict[str, Any] | None = None,
    finish: str = "start",
    iterations: int | None = None,
) -> Plan:
    """Plan the shortest Dubins coverage tour of a lake (all lengths in metres).

    ``angle_deg`` is the pass direction, compass-free: degrees counter-clockwise from east;
    None chooses it by the plan's cost estimate. ``start_lonlat`` defaults to the shore point
    nearest the first pass's entry (where a boat would be launched). Lakes with more than
    ``dense_max_passes`` passes are solved in spatial parts (linear memory). With ``vehicles`` > 1
    the passes are shared out by ``clustering`` ("route" or "area", thesis 4.4), every vehicle
    leaving from and returning to the start.

    ``vehicle`` "plane" is the thesis model (transits may cross land); "boat" keeps the whole
    path ``shore_margin_m`` inside the shoreline (see :mod:`mission_planner.boat`). A plane's
    ``fence`` (lon/lat GeoJSON) is an area the whole path must stay inside.

    ``coverage_target`` < 1 shortens and drops passes while the verified coverage stays at or
    above it (:mod:`mission_planner.coverage.trim`); 1 keeps every pass exact. ``stagger_s``
    delays vehicle k's start by (k - 1) x that many seconds in the separation report.

    ``finish`` "start" closes the tour at the start point; "anywhere" ends it where its last
    pass ends (one vehicle): the way home is then the mission's end action, not the plan's.

    ``iterations`` bounds every solve by work rather than time (native perturbations, OR-Tools
    solutions): with a ``seed``, the same plan on any machine, while ``time_limit_s`` only
    caps each solve.
    """
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(stage: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[stage] = timings.get(stage, 0.0) + now - clock
        clock = now
        if progress is not None:
            progress(stage, 1.0)

    _check_parameters(swath_width, turn_radius, time_limit_s, speed_m_s, vehicles)
    if iterations is not None and iterations < 0:
        raise InvalidOption(f"--iterations must be >= 0, got {iterations}")
    _check_vehicle_options(vehicle, turn_radius, fence, graph, vehicles)
    coverage_target = check_coverage_target(coverage_target)
    stagger_delays(vehicles, stagger_s)  # a bad --stagger-s fails before any work
    closed = _check_finish(finish, vehicles)
    parse_graph(graph)  # a typo in --graph fails before any work
    area = area_geojson if isinstance(area_geojson, Area) else load_area(area_geojson)
    _check_fits(area, swath_width)
    lap("geo")
    if angle_deg is None:
        sweep = choose_sweep_angle(area, swath_width, turn_radius)
    else:
        if not math.isfinite(angle_deg):
            raise InvalidOption(f"--angle must be a number of degrees or 'auto', got {angle_deg}")
        sweep = math.radians(angle_deg)
    lap("angle")
    layout = None
    transits = None
    fence_water = None
    if vehicle == "boat":
        launch = None if start_lonlat is None else start_point(area, [], start_lonlat)
        layout = layout_boat(area.polygon, swath_width, turn_radius, sweep, shore_margin_m, launch)
        mono, passes = layout.cells, layout.passes
        if not passes:
            raise InfeasiblePlan("no pass fits in the water left inside the shore margin")
        cells = cells_as_polygons(mono, sweep)
        water = layout.water
        outline = water.working
        launch_xy = launch if launch is not None else start_point(area, passes, None)
        start_xy = inside_point(water.routing, Point(launch_xy))
        transits = WaterTransits(water, turn_radius)
        lap("water")
    else:
        outline = choose_outline(area, swath_width, turn_radius, math.degrees(sweep))
        lap("simplify")
        mono = decompose(outline, sweep)
        cells = cells_as_polygons(mono, sweep)
        lap("decompose")
        passes = make_passes(mono, swath_width, sweep)
        lap("passes")
        start_xy = start_point(area, passes, start_lonlat)
    untrimmed = passes
    # a free plane's tour decides which pass ends meet in U-turns: trimmed again once it is known
    # (on the complete graph: a reduction's parity rules would not hold for the renumbered passes)
    trimmer = None
    free_plane = vehicle == "plane" and fence is None and vehicles == 1 and graph == "complete"
    if coverage_target < 1.0 and free_plane:
        trimmer = Trimmer(passes, area.polygon, swath_width, turn_radius, coverage_target)
        lap("trim")
    elif coverage_target < 1.0:
        trimmer = Trimmer(passes, area.polygon, swath_width, turn_radius, coverage_target)
        passes = trimmer.trim()[0]
        lap("trim")
    if fence is not None:
        fence_area = load_fence(fence, area)
        fence_water = fenced_water(fence_area, area, passes, turn_radius, swath_width, start_xy)
        start_xy = inside_point(fence_water.routing, Point(start_xy))
        transits = WaterTransits(fence_water, turn_radius)
        lap("fence")
    drive = None if transits is None else transits.path
    solver_progress = None if progress is None else _solver_progress(progress)
    fleet = None
    if vehicles == 1:
        common = {
            "solver": solver,
            "graph": graph,
            "time_limit_s": time_limit_s,
            "seed": seed,
            "progress": solver_progress,
            "dense_max_passes": dense_max_passes,
            "closed": closed,
            "iterations": iterations,
        }
        path = None
        if trimmer is not None and free_plane:
            trimmed = solve_trimmed(trimmer, start_xy, turn_radius, **common)
            passes, solved, path = trimmed.passes, trimmed.solved, trimmed.path
        else:
            solved = solve_tour(passes, start_xy, turn_radius, transits=transits, **common)
        tours = (solved.tour,)
        solve_figures = {
            "solver": solved.solver,
            "solve_mode": solved.mode,
            "solver_status": solved.tour.status,
            "lower_bound_m": solved.tour.lower_bound_m,
            "bound_method": solved.bound_method,
            "solve_time_s": solved.solve_time_s,
        }
        if solved.lazy is not None:
            solve_figures["solve_rounds"] = solved.lazy.rounds
        if trimmer is not None and free_plane:
            solve_figures["trim_rounds"] = trimmed.rounds
        lap("solve")
        if path is None:
            path = tour_to_path(solved.tour, passes, turn_radius, drive)
        paths = (path,)
    else:
        fleet = plan_vehicles(
            clustering,
            passes,
            start_xy,
            turn_radius,
            vehicles,
            solver=solver,
            time_limit_s=time_limit_s,
            seed=seed,
            dense_max_passes=dense_max_passes,
            iterations=iterations,
        )
        tours = tuple(v.tour for v in fleet.vehicles)
        paths = tuple(v.path for v in fleet.vehicles)
        if drive is not None:  # each boat's transits made safe after the split (not re-solved)
            paths = tuple(tour_to_path(t, passes, turn_radius, drive) for t in tours)
        solve_figures = {
            "solver": solver,
            "solve_mode": f"{clustering} clustering",
            "solver_status": "feasible",
            "lower_bound_m": None,
            "bound_method": None,
            "solve_time_s": fleet.planning_time_s,
        }
        lap("solve")
    lap("path")
    union = Path(tuple(seg for p in paths for seg in p.segments))
    covered, missed = coverage_fraction(area.polygon, union, swath_width)
    _check_target(covered, coverage_target)
    lap("verify")
    longest = max(p.length_m for p in paths)
    summary = {
        "area_km2": area.area_m2 / 1e6,
        "cells": len(cells),
        "passes": len(passes),
        "sweep_angle_deg": math.degrees(sweep) % 180.0,
        "coverage_length_m": union.coverage_length_m,
        "transit_length_m": union.transit_length_m,
        "total_length_m": union.length_m,
        "estimated_time_s": longest / speed_m_s,
        "speed_m_s": speed_m_s,
        "coverage_fraction": covered,
        "coverage_target": coverage_target,
        **_trim_figures(untrimmed, passes, trimmer),
        "graph": graph,
        "finish": finish,
        "iterations": iterations,
        **solve_figures,
        "vehicles": len(paths),
        "makespan_m": longest,
        "outline_vertices": int(shapely.get_num_coordinates(area.polygon)),
        "planning_vertices": int(shapely.get_num_coordinates(outline)),
    }
    if fleet is not None:
        summary |= _fleet_figures(fleet, paths, speed_m_s, stagger_s)
    summary["vehicle"] = vehicle
    if fence_water is not None:
        summary |= fence_figures(fence_water, paths)
    if layout is not None and transits is not None:
        summary |= _boat_figures(area, layout, transits, paths, missed)
        summary["launch_moved_m"] = math.dist(launch_xy, start_xy)
        lap("boat checks")
    _refuse_unsafe_path(summary, area, fenced=fence_water is not None, boat=layout is not None)
    return Plan(
        area=area,
        swath_width_m=swath_width,
        turn_radius_m=turn_radius,
        sweep_angle_rad=sweep,
        cells=cells,
        passes=passes,
        tours=tours,
        paths=paths,
        summary=summary,
        timings_s=timings,
        transits=transits,
    )


#: Closest approach between two boats (outside the launch zone) that earns a warning.
SEPARATION_WARNING_M = 20.0
#: Within this distance of the launch point boats are expected to be close.
LAUNCH_ZONE_M = 100.0


def _trim_figures(
    untrimmed: list[Pass], passes: list[Pass], trimmer: Trimmer | None
) -> dict[str, Any]:
    """What trimming to the coverage target changed, or why it changed nothing (nothing to
    say at target 1)."""
    if trimmer is None:
        return {}
    return {
        "passes_untrimmed": len(untrimmed),
        "untrimmed_coverage_length_m": float(sum(p.length_m for p in untrimmed)),
        "trim_status": trimmer.status,
    }


def _refuse_unsafe_path(summary: dict[str, Any], area: Area, *, fenced: bool, boat: bool) -> None:
    """A path that leaves its limit is never handed out: the check must read 100 %.

    The limit is safe water for a boat, the fence for a plane that has one. The figures are
    read strictly: a check that did not run (a renamed key) is an error, not a pass.
    """
    checks = []
    if fenced:
        checks.append(
            ("inside_fence_fraction", "first_outside_fence_xy", "the path leaves the fence", "")
        )
    if boat:
        margin = f" the {summary['shore_margin_m']:g} m margin"
        checks.append(
            (
                "inside_safe_water_fraction",
                "first_outside_safe_water_xy",
                "the boat path leaves safe water",
                margin,
            )
        )
    for key, where, what, margin in checks:
        inside = summary[key]
        if inside >= 1.0:
            continue
        x, y = summary[where]
        lon, lat = area.to_lonlat(np.array([x]), np.array([y]))
        raise UnsafePlan(
            f"{what} ({100 * inside:.3f} % inside{margin}; first at {lon[0]:.6f},{lat[0]:.6f}); "
            "no mission written: try a smaller --turn-radius, or a wider fence or a smaller "
            "--shore-margin"
        )


def _check_finish(finish: str, vehicles: int) -> bool:
    """Whether the tour is closed; an unknown finish, or an open one for a fleet, is refused."""
    if finish not in FINISHES:
        raise InvalidOption(f"--finish must be one of {', '.join(FINISHES)}, got {finish!r}")
    if finish == "anywhere" and vehicles > 1:
        raise InvalidOption(
            "--finish anywhere applies to one vehicle: a fleet's routes all come back to the "
            "start; use --finish start with --vehicles"
        )
    return finish == "start"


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
) -> dict[str, Any]:
    """Per-vehicle figures and the closest approach, vehicle k leaving (k - 1) x stagger late."""
    delays = stagger_delays(len(paths), stagger_s)
    sep = min_separation(
        list(paths), speed_m_s, 1.0, ignore_within_m=LAUNCH_ZONE_M, start_delays_s=delays
    )
    finish = max(d + p.length_m / speed_m_s for d, p in zip(delays, paths, strict=True))
    return {
        "stagger_s": stagger_s,
        "fleet_finish_s": finish,
        "clustering": fleet.method,
        "per_vehicle": [  # the paths driven (a boat's transits re-routed after the split)
            {
                "vehicle": i + 1,
                "passes": len(v.tour.steps),
                "coverage_length_m": p.coverage_length_m,
                "transit_length_m": p.transit_length_m,
                "total_length_m": p.length_m,
                "estimated_time_s": p.length_m / speed_m_s,
            }
            for i, (v, p) in enumerate(zip(fleet.vehicles, paths, strict=True))
        ],
        "min_separation_m": sep.min_distance_m if math.isfinite(sep.min_distance_m) else None,
        "min_separation_at_s": sep.time_s,
        "min_separation_vehicles": [i + 1 for i in sep.vehicles] if sep.vehicles else None,
        "separation_warning": bool(sep.min_distance_m < SEPARATION_WARNING_M),
    }


def _boat_figures(
    area: Area,
    layout: BoatLayout,
    transits: WaterTransits,
    paths: tuple[Path, ...],
    missed: Any,
) -> dict[str, Any]:
    """The boat's independent checks, its pass counts and the water it cannot reach."""
    water = layout.water
    unreachable = []
    for u in water.unreachable:
        lon, lat = area.to_lonlat(np.array([u.centroid_xy[0]]), np.array([u.centroid_xy[1]]))
        unreachable.append(
            {"area_m2": u.area_m2, "lon": float(lon[0]), "lat": float(lat[0]), "reason": u.reason}
        )
    return {
        "shore_margin_m": water.shore_margin_m,
        "straight_passes": layout.straight_passes,
        "shoreline_passes": len(layout.passes) - layout.straight_passes,
        "shoreline_rings": layout.rings,
        "transits_routed": transits.routed,
        "transits_failed": transits.failed,
        "unreachable": unreachable,
        **boat_checks(water, paths, missed).as_summary(),
    }


def _solver_progress(progress: StageProgress) -> Callable[[float, float | None], None]:
    def report(fraction: float, _best: float | None) -> None:
        progress("solve", min(max(fraction, 0.0), 0.999))

    return report


def angle_cost_estimate(
    outline: MultiPolygon, swath_width_m: float, turn_radius_m: float, angle_deg: float
) -> float:
    """Coverage length + passes x the turn between neighbouring passes, at one pass direction."""
    spans = [covering_spans(c, swath_width_m) for c in decompose(outline, math.radians(angle_deg))]
    turn = _neighbour_turn_m(swath_width_m, turn_radius_m)
    return sum(float(np.sum(hi - lo)) + len(lo) * turn for _, lo, hi, _ in spans)


def choose_outline(
    area: Area, swath_width_m: float, turn_radius_m: float, angle_deg: float
) -> MultiPolygon:
    """The simplified outline (of ``SIMPLIFY_FRACTIONS``) with the lowest plan estimate.

    A finer outline hugs the shore (shorter passes) but every extra wiggle can start a cell
    and a pass; a coarser one closes narrow inlets. Which wins depends on the lake, so the
    estimate decides; coverage is verified on the original outline either way.
    """
    candidates = [area.simplified(f * swath_width_m) for f in SIMPLIFY_FRACTIONS]
    return min(
        candidates,
        key=lambda outline: angle_cost_estimate(outline, swath_width_m, turn_radius_m, angle_deg),
    )


def choose_sweep_angle(
    area: Area, swath_width_m: float, turn_radius_m: float, step_deg: float = 10.0
) -> float:
    """Pass direction (radians) minimising ``angle_cost_estimate``.

    Scored on a coarse outline (tolerance half a swath): the estimate only ranks angles. A coarse
    scan is refined once around the best angle.
    """
    coarse = area.simplified(0.5 * swath_width_m)

    def cost(angle_deg: float) -> float:
        return angle_cost_estimate(coarse, swath_width_m, turn_radius_m, angle_deg)

    scan = np.arange(0.0, 180.0, step_deg)
    best = min(scan, key=cost)
    fine = best + np.arange(-step_deg / 2, step_deg / 2 + 1e-9, step_deg / 4)
    return math.radians(float(min(fine, key=cost)) % 180.0)


def _neighbour_turn_m(swath_width_m: float, turn_radius_m: float) -> float:
    """Dubins length of the turn from one pass's end into the next, reversed, one swath over."""
    a = np.array([[0.0, 0.0, math.pi / 2]])
    b = np.array([[swath_width_m, 0.0, -math.pi / 2]])
    return float(dubins_lengths(a, b, turn_radius_m)[0])


def start_point(
    area: Area, passes: list[Pass], start_lonlat: tuple[float, float] | None
) -> tuple[float, float]:
    if start_lonlat is not None:
        lon, lat = start_lonlat
        if not (-180 <= lon <= 180 and -90 <= lat <= 90):
            raise InvalidOption(f"--start {lon},{lat} is not a lon,lat position in degrees")
        x, y = area.from_lonlat_xy(np.array([lon]), np.array([lat]))
        return float(x[0]), float(y[0])
    first = Point(passes[0].a)
    shore = nearest_points(area.polygon.boundary, first)[0]
    return float(shore.x), float(shore.y)


def _check_parameters(
    swath_width: float, turn_radius: float, time_limit_s: float, speed_m_s: float, vehicles: int
) -> None:
    checks = [
        (
            math.isfinite(swath_width) and swath_width > 0,
            f"--swath-width must be > 0 m, got {swath_width}",
        ),
        (
            math.isfinite(turn_radius) and turn_radius >= 0,
            f"--turn-radius must be >= 0 m, got {turn_radius}",
        ),
        (turn_radius <= 100_000, f"--turn-radius {turn_radius} m is absurd (over 100 km)"),
        (
            math.isfinite(time_limit_s) and time_limit_s > 0,
            f"--time-limit must be > 0 s, got {time_limit_s}",
        ),
        (math.isfinite(speed_m_s) and speed_m_s > 0, f"--speed must be > 0 m/s, got {speed_m_s}"),
        (vehicles >= 1, f"--vehicles must be >= 1, got {vehicles}"),
    ]
    for ok, message in checks:
        if not ok:
            raise InvalidOption(message)


def _check_vehicle_options(
    vehicle: str, turn_radius: float, fence: object, graph: str, vehicles: int
) -> None:
    """Option combinations that cannot work, refused before any work."""
    if vehicle not in ("plane", "boat"):
        raise InvalidOption(f"vehicle must be 'plane' or 'boat', got {vehicle!r}")
    if vehicle == "boat" and fence is not None:
        raise InvalidOption("--fence is for planes: a boat's path keeps to the lake already")
    if vehicle == "boat" and turn_radius <= 0:
        raise InvalidOption(
            "--turn-radius must be > 0 m for a boat: its turns are kept inside the water with "
            "clearance proportional to the radius (the boat profile's is 8 m)"
        )
    if graph != "complete" and vehicles > 1:
        raise InvalidOption("--graph reductions apply to one vehicle; use --vehicles 1")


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
