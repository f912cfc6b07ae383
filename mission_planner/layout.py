"""Layout: one strategy per vehicle kind, from the lake to cells, passes, start and transits.

* ``layout_plane``: the thesis model: the lake (its best simplified outline) decomposed into
  boustrophedon cells, sliced into passes; transits are Dubins paths, over land or not.
* ``layout_boat``: safe water inside the shore margin, straight passes where every turn fits,
  shoreline and pocket passes, and transits priced by water (:mod:`mission_planner.boat`).
* ``fence_layout``: a plane's layout kept inside a keep-in fence: the fence is the water.

The sweep direction and the plan's start point are chosen here too.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import MultiPolygon, Point, Polygon
from shapely.ops import nearest_points

from mission_planner.boat import BoatLayout, WaterTransits
from mission_planner.boat import layout_boat as boat_layout
from mission_planner.boat.fence import fenced_water, load_fence
from mission_planner.boat.water import Water, inside_point
from mission_planner.coverage.decomposition import MonotoneCell, cells_as_polygons, decompose
from mission_planner.coverage.dubins import dubins_lengths
from mission_planner.coverage.passes import covering_spans, make_passes
from mission_planner.coverage.types import Cell, Pass
from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.geo import Area
from mission_planner.request import PlanRequest

__all__ = [
    "SIMPLIFY_FRACTIONS",
    "Layout",
    "angle_cost_estimate",
    "cells_cost_estimate",
    "choose_outline",
    "choose_sweep_angle",
    "fence_layout",
    "layout_boat",
    "layout_plane",
    "start_point",
    "sweep_angle",
]

#: Outline tolerances tried, as fractions of the swath: all far below the footprint.
SIMPLIFY_FRACTIONS = (0.01, 0.03, 0.1, 0.2)


@dataclass(frozen=True)
class Layout:
    """What a vehicle kind's layout hands the solve: cells, passes, start, transit model.

    ``transits`` is None for a free plane (Dubins transits); ``boat`` and ``fence_water`` say
    which strategy made it, for the checks; ``launch_xy`` is where a boat was put in, before
    it was moved into routing water. ``planned_in``: the outline the passes were laid in, or
    None for a boat's, its working water (a figure only, built when asked: see
    :attr:`outline`).
    """

    cells: list[Cell]
    passes: list[Pass]
    start_xy: tuple[float, float]
    planned_in: MultiPolygon | None
    transits: WaterTransits | None = None
    boat: BoatLayout | None = None
    fence_water: Water | None = None
    launch_xy: tuple[float, float] | None = None

    @property
    def outline(self) -> Polygon | MultiPolygon:
        """The outline the passes were laid in (a boat's working water)."""
        if self.planned_in is not None:
            return self.planned_in
        assert self.boat is not None
        return self.boat.water.working


def sweep_angle(area: Area, request: PlanRequest) -> float:
    """The pass direction (radians CCW from east): the request's, or the estimate's best."""
    if request.angle_deg is None:
        return choose_sweep_angle(area, request.swath_width, request.turn_radius)
    return math.radians(request.angle_deg)


def layout_plane(area: Area, request: PlanRequest, sweep: float) -> Layout:
    """The thesis model: the best simplified outline, its cells, their passes (each entered
    by the request's lead-in, if any)."""
    w, r = request.swath_width, request.turn_radius
    outline = choose_outline(area, w, r, math.degrees(sweep))
    mono = decompose(outline, sweep)
    passes = make_passes(mono, w)
    if request.lead_in_m:
        passes = [dataclasses.replace(p, lead_in_m=request.lead_in_m) for p in passes]
    start = start_point(area, passes, request.start_lonlat)
    return Layout(cells_as_polygons(mono), passes, start, outline)


def layout_boat(area: Area, request: PlanRequest) -> Layout:
    """Passes that keep the boat in safe water, launched at the request's start (or the
    shore nearest the first pass), and transits priced by water. The sweep angle (the
    layout's ``boat.sweep_angle_rad``) is chosen beside the water, on a thread."""
    w, r = request.swath_width, request.turn_radius
    launch = None if request.start_lonlat is None else start_point(area, [], request.start_lonlat)
    sweep = functools.partial(sweep_angle, area, request)
    layout = boat_layout(area.polygon, w, r, sweep, request.shore_margin_m, launch)
    if not layout.passes:
        raise InfeasiblePlan("no pass fits in the water left inside the shore margin")
    water = layout.water
    launch_xy = launch if launch is not None else start_point(area, layout.passes, None)
    start = inside_point(water.routing, Point(launch_xy))
    return Layout(
        cells_as_polygons(layout.cells),
        layout.passes,
        start,
        None,
        layout.transits,
        boat=layout,
        launch_xy=launch_xy,
    )


def fence_layout(area: Area, request: PlanRequest, layout: Layout, passes: list[Pass]) -> Layout:
    """The plane's layout kept inside the request's fence (its water), over ``passes``."""
    assert request.fence is not None
    fence = load_fence(request.fence, area)
    water = fenced_water(
        fence, area, passes, request.turn_radius, request.swath_width, layout.start_xy
    )
    start = inside_point(water.routing, Point(layout.start_xy))
    return Layout(
        layout.cells,
        passes,
        start,
        layout.planned_in,
        WaterTransits(water, request.turn_radius),
        fence_water=water,
    )


def angle_cost_estimate(
    outline: MultiPolygon, swath_width_m: float, turn_radius_m: float, angle_deg: float
) -> float:
    """Coverage length + passes x the turn between neighbouring passes, at one pass direction."""
    cells = decompose(outline, math.radians(angle_deg))
    turn = _neighbour_turn_m(swath_width_m, turn_radius_m)
    return cells_cost_estimate(cells, swath_width_m, turn)


def cells_cost_estimate(cells: list[MonotoneCell], swath_width_m: float, turn_m: float) -> float:
    """Coverage length + passes x ``turn_m`` of the cells' real strips (cells of any sweep
    directions): what ``angle_cost_estimate`` ranks directions by."""
    spans = covering_spans(cells, swath_width_m)
    return float(np.sum(spans.hi - spans.lo)) + len(spans.lo) * turn_m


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
    """The request's start (lon, lat) in metres, or the shore point nearest the first pass."""
    if start_lonlat is not None:
        lon, lat = start_lonlat
        if not (-180 <= lon <= 180 and -90 <= lat <= 90):
            raise InvalidOption(f"--start {lon},{lat} is not a lon,lat position in degrees")
        x, y = area.from_lonlat_xy(np.array([lon]), np.array([lat]))
        return float(x[0]), float(y[0])
    first = Point(passes[0].a)
    shore = nearest_points(area.polygon.boundary, first)[0]
    return float(shore.x), float(shore.y)
