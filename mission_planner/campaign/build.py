"""A sortie's steps from a site -> its tour, path and mission, checked against the limits.

The sortie is a closed tour from the site, driven as the plan drives (Dubins, or a boat's
transits by water, the ways out and back included), written with the mission builder. Its
length is measured on the items. One over the length budget or the item cap (the split's
estimates were short) is cut again, by the exact split over its own steps with tighter limits,
until every piece fits.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mission_planner.boat import WaterTransits
from mission_planner.campaign.split import NoSortieFits, exact_split
from mission_planner.campaign.types import LaunchSite, Sortie
from mission_planner.campaign.ways import (
    SiteWays,
    StepFigures,
    WaterLegs,
    site_ways,
    step_figures,
)
from mission_planner.coverage.solve_tour import solve_tour
from mission_planner.coverage.tour import Transit, tour_to_path
from mission_planner.coverage.types import (
    COVERAGE,
    TRANSIT,
    Pass,
    Path,
    Pose,
    Segment,
    Straight,
    Tour,
    TourStep,
)
from mission_planner.errors import MissionPlannerError, UnsafePlan
from mission_planner.mission.build import ToLonLat, build_mission, mission_length_m
from mission_planner.mission.profiles import VehicleProfile

__all__ = ["FIXED_ITEMS", "SORTIE_ITERATIONS", "SortieBuilder"]

#: Items every mission has besides its waypoints: home, takeoff, speed, the end (up to 3).
FIXED_ITEMS = 6
#: The items' length is measured on a sphere, locally flat (``mission_length_m``); on the
#: WGS84 ellipsoid a leg differs by up to about 0.3 % with latitude and direction. A sortie
#: must fit its budget by either measure, so the budget is checked with this margin.
LENGTH_MEASURE_SLACK = 0.005
#: Native solver iterations a sortie's own GTSP gets (small, and warm-started).
SORTIE_ITERATIONS = 300
#: The time cap of one sortie's solve (the iterations bound it first).
SORTIE_SOLVE_S = 10.0
# How much tighter each re-cut of a sortie over its limits is than the overshoot alone.
_RECUT_SHARE = 0.97


@dataclass(frozen=True)
class SortieBuilder:
    """Everything that turns a site and steps into a checked sortie (one vehicle's)."""

    passes: Sequence[Pass]
    turn_radius_m: float
    transits: WaterTransits | None
    to_lonlat: ToLonLat
    profile: VehicleProfile
    arc_tolerance_m: float
    camera_trigger_m: float | None
    pass_markers: bool
    land_heading_deg: float | None
    budget_m: float
    max_items: int
    #: the plan's pass each of ``passes`` is (a piece of: ``campaign.pieces``); empty: itself
    plan_passes: tuple[int, ...] = ()

    def plan_pass(self, k: int) -> int:
        """The plan's number of pass ``k`` of ``passes``, as errors name it."""
        return self.plan_passes[k] if self.plan_passes else k

    @property
    def items_per_pass(self) -> int:
        """Markers or camera triggers the builder adds at each pass's two ends."""
        return 2 if (self.pass_markers or self.camera_trigger_m is not None) else 0

    def figures(self, steps: Sequence[TourStep]) -> StepFigures:
        """The split's figures of ``steps`` flown in order (``ways.step_figures``)."""
        return step_figures(
            steps,
            self.passes,
            self.turn_radius_m,
            self.transits,
            self.arc_tolerance_m,
            self.items_per_pass,
        )

    def ways(self, sites_xy: Sequence[tuple[float, float]], fig: StepFigures) -> SiteWays:
        """The ways between the sites and ``fig``'s steps (``ways.site_ways``)."""
        return site_ways(sites_xy, fig, self.turn_radius_m, self.arc_tolerance_m, self._water)

    @functools.cached_property
    def _water(self) -> WaterLegs | None:
        """A boat's routes from its sites to the pass ends, each site's found once."""
        return None if self.transits is None else WaterLegs(self.passes, self.transits)

    def build(self, vehicle: int, site: LaunchSite, steps: Sequence[TourStep]) -> Sortie:
        """The sortie as written, whether or not it fits (see :meth:`fits`)."""
        tour = Tour(Pose(*site.xy_m, 0.0), tuple(steps), 0.0, closed=True)
        drive = None if self.transits is None else self._drive(site.xy_m)
        path = tour_to_path(tour, list(self.passes), self.turn_radius_m, drive)
        mission = build_mission(
            path,
            self.to_lonlat,
            self.profile,
            home_lonlat=site.lonlat,
            arc_tolerance_m=self.arc_tolerance_m,
            camera_trigger_m=self.camera_trigger_m,
            max_items=0xFFFF,  # checked against the real cap by fits(): a sortie is re-cut
            land_heading_deg=self.land_heading_deg,
            pass_markers=self.pass_markers,
        )
        tour = Tour(tour.start, tour.steps, path.transit_length_m, closed=True)
        length = mission_length_m(mission.items)
        return Sortie(
            vehicle, 0, site.index, tour, path, mission, length, _way_m(path), len(mission.items)
        )

    def _drive(self, site_xy: tuple[float, float]) -> Transit:
        """The plan's transits, but the ways out from the site and back to it by water as
        straight legs (see :func:`way_by_water`)."""
        transits = self.transits
        assert transits is not None

        def drive(a: Pose, b: Pose) -> tuple[Segment, ...]:
            if (a.x_m, a.y_m) == site_xy:
                return way_by_water(transits, a, b, outbound=True)
            if (b.x_m, b.y_m) == site_xy:
                return way_by_water(transits, a, b, outbound=False)
            return transits.path(a, b)

        return drive

    def fits(self, sortie: Sortie) -> bool:
        """Within the item cap and the length budget, with the margin of the length measure."""
        length = sortie.length_m * (1.0 + LENGTH_MEASURE_SLACK)
        return sortie.items <= self.max_items and length <= self.budget_m

    def order_from_site(
        self, site: LaunchSite, steps: Sequence[TourStep], *, iterations: int, seed: int
    ) -> tuple[TourStep, ...] | None:
        """The steps' passes re-solved as a GTSP from the site (warm-started from their order),
        the transits priced as driven; None if no tour is found."""
        own = [dataclasses.replace(self.passes[s.pass_index], index=k) for k, s in enumerate(steps)]
        initial = tuple(TourStep(k, s.reverse) for k, s in enumerate(steps))
        try:
            solved = solve_tour(
                own,
                site.xy_m,
                self.turn_radius_m,
                solver="native",
                time_limit_s=SORTIE_SOLVE_S,
                seed=seed,
                transits=self.transits,
                initial=initial,
                iterations=iterations,
            )
        except MissionPlannerError:
            return None
        return tuple(TourStep(steps[s.pass_index].pass_index, s.reverse) for s in solved.tour.steps)

    def build_drivable(self, vehicle: int, site: LaunchSite, steps: Sequence[TourStep]) -> Sortie:
        """The sortie in the given order, or re-ordered from the site where a way out or back
        in that order has no safe transit (a boat's site near the shore, facing the wrong way)."""
        try:
            return self.build(vehicle, site, steps)
        except UnsafePlan:
            order = self.order_from_site(site, steps, iterations=SORTIE_ITERATIONS, seed=0)
            if order is None:
                raise
            return self.build(vehicle, site, order)

    def build_fitting(
        self, vehicle: int, site: LaunchSite, steps: Sequence[TourStep]
    ) -> list[Sortie]:
        """The sortie, or the pieces it is cut into so that each fits the limits."""
        sortie = self.build_drivable(vehicle, site, steps)
        if self.fits(sortie):
            return [sortie]
        if len(steps) == 1:
            raise SortieTooLong(sortie)
        share = _RECUT_SHARE * min(
            self.budget_m / sortie.length_m, self.max_items / sortie.items, 1.0
        )
        fig = self.figures(steps)
        ways = self.ways([site.xy_m], fig)
        budget = share * self.budget_m
        cap = max(FIXED_ITEMS + 2, math.floor(share * self.max_items))
        try:
            cuts = exact_split(fig, ways, budget, cap, FIXED_ITEMS)
        except NoSortieFits:
            cuts = []
        if len(cuts) <= 1:  # the estimates still say one piece (or none): halve it
            half = len(steps) // 2
            parts = [steps[:half], steps[half:]]
        else:
            parts = [steps[c.first : c.stop] for c in cuts]
        return [s for part in parts for s in self.build_fitting(vehicle, site, part)]


class SortieTooLong(Exception):
    """One pass alone, out and back, is over the limits (internal; the caller explains it)."""

    def __init__(self, sortie: Sortie) -> None:
        super().__init__(sortie.length_m)
        self.sortie = sortie


def way_by_water(
    transits: WaterTransits, a: Pose, b: Pose, *, outbound: bool
) -> tuple[Segment, ...]:
    """A sortie's way between its site and a pass end: the shortest water route as straight
    legs, as the autopilot drives from waypoint to waypoint, and a transit (Dubins, or routed)
    between its corner nearest the pass and the pass end, so the boat is aligned with the pass.

    The legs bend only inside routing water, a turning clearance from the shore, so the turn
    the autopilot makes at each corner stays in safe water (the mission check samples the
    legs as written); a way with fillets at every corner cost a far pass 670 items. Where the
    route is straight, or its connector has no safe way, the plan's own transit is used.
    """
    line = transits.polyline(np.array([a.x_m, a.y_m]), np.array([b.x_m, b.y_m]))
    if len(line) <= 2:
        return transits.path(a, b)
    try:
        if outbound:
            corner = line[-2]
            connector = transits.path(Pose(*corner, _bearing(line[-3], corner)), b)
            return _straights(line[:-1]) + connector
        corner = line[1]
        connector = transits.path(a, Pose(*corner, _bearing(corner, line[2])))
        return connector + _straights(line[1:])
    except UnsafePlan:
        return transits.path(a, b)


def _straights(points: np.ndarray) -> tuple[Segment, ...]:
    """Straight transit legs through ``points`` (k, 2), in order."""
    return tuple(
        Straight(Pose(*p, _bearing(p, q)), float(np.hypot(*(q - p))), TRANSIT)
        for p, q in itertools.pairwise(points)
        if np.hypot(*(q - p)) > 1e-9
    )


def _bearing(p: np.ndarray, q: np.ndarray) -> float:
    return float(math.atan2(q[1] - p[1], q[0] - p[0]))


def _way_m(path: Path) -> float:
    """Length before the first coverage segment and after the last: the ways out and back."""
    segs = path.segments
    first = next((k for k, s in enumerate(segs) if s.kind == COVERAGE), len(segs))
    last = next((k for k in range(len(segs) - 1, -1, -1) if segs[k].kind == COVERAGE), -1)
    return float(sum(s.length_m for s in segs[:first]) + sum(s.length_m for s in segs[last + 1 :]))
