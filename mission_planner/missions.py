"""A plan's missions, checked: the mission stage of the pipeline, as a library function.

``plan_missions(result, MissionOptions(...))`` builds every vehicle's mission (or sorties) from
a :class:`~mission_planner.planner.Plan` and refuses, with :class:`UnsafePlan`, what must
never reach an autopilot, whoever the caller:

* a boat's sorties go out and back by water (the plan's own water transits), never straight;
* every boat mission is checked as the autopilot drives it, straight from item to item (RTL
  included): any point outside safe water, give or take the arc tolerance, is refused;
* every vehicle's items must cover its share of the passes (``MISSION_SHARE_MIN``).

The CLI calls this and only prints; a library user going plan() -> plan_missions() -> upload
gets the same checks. The figures go into the returned summary (``mission_share_coverage``,
per vehicle too, and ``vehicle_parameters``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mission_planner.coverage.types import Path
from mission_planner.errors import InvalidOption, UnsafePlan
from mission_planner.mission import (
    Mission,
    ToLonLat,
    build_mission,
    get_profile,
    split_mission,
)
from mission_planner.mission.check import LEG_TOLERANCE_M, fleet_share_coverage, track_inside
from mission_planner.mission.params import vehicle_parameters
from mission_planner.mission.split import TransitFn
from mission_planner.summary import PlanSummary

__all__ = [
    "MissionOptions",
    "PlannedMission",
    "PlannedMissions",
    "plan_missions",
    "refuse_missions_leaving_water",
    "vehicle_missions",
]


@dataclass(frozen=True)
class MissionOptions:
    """How a plan becomes MAVLink missions (the ``plan`` command's mission options).

    ``vehicle``, ``speed_m_s`` and ``turn_radius_m`` None mean the plan's own; any other None
    means the vehicle profile's value. ``split`` (or a ``max_length_m``) makes sorties from
    and back to the launch point, each within the item limit.
    """

    vehicle: str | None = None
    max_items: int | None = None
    arc_tolerance_m: float = 0.3
    camera_trigger_m: float | None = None
    pass_markers: bool = False
    split: bool = False
    max_length_m: float | None = None
    altitude_m: float | None = None
    speed_m_s: float | None = None
    acceptance_radius_m: float | None = None
    end: str | None = None
    land_heading_deg: float | None = None
    turn_radius_m: float | None = None


@dataclass(frozen=True)
class PlannedMission:
    """One mission file set: its vehicle (from 0), the file stem it is written as, the items."""

    vehicle_index: int
    stem: str
    mission: Mission


@dataclass(frozen=True)
class PlannedMissions:
    """Every checked mission of a plan, and the plan's summary with the mission figures."""

    missions: tuple[PlannedMission, ...]
    summary: PlanSummary


def plan_missions(result: Any, options: MissionOptions) -> PlannedMissions:
    """The missions of ``result`` (a Plan) as ``options`` ask, checked; raises UnsafePlan."""
    options = _for_plan(result, options)
    start = result.tours[0].start
    lon, lat = result.area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    home = (float(lon[0]), float(lat[0]))
    # A boat's (or a fenced plane's) way out and back keeps to its water; a free plane flies
    # them straight, as its transits may cross land anyway.
    transit = None if result.transits is None else result.transits.polyline
    missions = []
    for v, path in enumerate(result.paths):
        base = "mission" if len(result.paths) == 1 else f"vehicle-{v + 1}"
        built = vehicle_missions(path, result.area.to_lonlat, home, options, transit=transit)
        for k, mission in enumerate(built, start=1):
            missions.append(PlannedMission(v, base if len(built) == 1 else f"{base}_{k}", mission))
    refuse_missions_leaving_water(result, missions, options.arc_tolerance_m)
    shares = _share_coverage(result, missions, options)
    needs = tuple(vehicle_parameters([m.mission for m in missions]))
    return PlannedMissions(tuple(missions), result.summary.with_missions(shares, needs))


def _for_plan(result: Any, options: MissionOptions) -> MissionOptions:
    """The options with the plan's vehicle, speed and turn radius where they say None; a
    mission for another vehicle than the plan's is refused (a plane's plan may cross land)."""
    planned = result.summary.vehicle
    if options.vehicle not in (None, planned):
        raise InvalidOption(
            f"a {planned} plan cannot become {options.vehicle} missions: plan it again with "
            f"vehicle={options.vehicle!r}"
        )
    return replace(
        options,
        vehicle=planned,
        speed_m_s=result.summary.speed_m_s if options.speed_m_s is None else options.speed_m_s,
        turn_radius_m=(
            result.turn_radius_m if options.turn_radius_m is None else options.turn_radius_m
        ),
    )


def vehicle_missions(
    path: Path,
    to_lonlat: ToLonLat,
    home_lonlat: tuple[float, float],
    options: MissionOptions,
    *,
    transit: TransitFn | None = None,
) -> list[Mission]:
    """One vehicle's mission for ``path`` (metres), or its sorties, as ``options`` ask.

    ``transit(from_xy, to_xy) -> (k, 2)`` routes a sortie's way out and back; without it they
    are straight lines, which suits a free plane only (a boat's are checked and refused).
    """
    if options.vehicle is None:
        raise InvalidOption("MissionOptions.vehicle is needed to build a mission without a plan")
    profile = get_profile(
        options.vehicle,
        speed_m_s=options.speed_m_s,
        turn_radius_m=options.turn_radius_m,
        altitude_m=options.altitude_m,
        acceptance_radius_m=options.acceptance_radius_m,
        end=options.end,
    )
    common: dict[str, Any] = {
        "home_lonlat": home_lonlat,
        "arc_tolerance_m": options.arc_tolerance_m,
        "camera_trigger_m": options.camera_trigger_m,
        "max_items": options.max_items,
        "land_heading_deg": options.land_heading_deg,
        "pass_markers": options.pass_markers,
    }
    if options.split or options.max_length_m is not None:
        return split_mission(
            path,
            to_lonlat,
            profile,
            max_length_m=options.max_length_m,
            transit=transit if transit is not None else "straight",
            **common,
        )
    return [build_mission(path, to_lonlat, profile, **common)]


def refuse_missions_leaving_water(
    result: Any, missions: Sequence[PlannedMission], arc_tolerance_m: float
) -> None:
    """A boat mission is checked as the autopilot drives it, straight from item to item.

    The path was checked at 1 m; the items add chords of its arcs (within the arc tolerance
    and the merge, 1.5 x it), a sortie's way out and back, and the end action's way home.
    """
    boat = result.summary.boat
    if boat is None or result.transits is None:
        return
    slack = 1.5 * arc_tolerance_m + LEG_TOLERANCE_M
    region = result.transits.water.safe.buffer(slack)
    for planned in missions:
        inside, first = track_inside(planned.mission, result.area.from_lonlat_xy, region)
        if first is None:
            continue
        lon, lat = result.area.to_lonlat(np.array([first[0]]), np.array([first[1]]))
        raise UnsafePlan(
            f"{planned.stem}: the mission's straight legs leave safe water ({100 * inside:.3f} "
            f"% inside the {boat.shore_margin_m:g} m margin; first at "
            f"{lon[0]:.6f},{lat[0]:.6f}); no mission written"
        )


def _share_coverage(
    result: Any, missions: list[PlannedMission], options: MissionOptions
) -> tuple[float, ...]:
    """Each vehicle's mission checked against its share of the passes: the share covered.

    The check reads the mission items back to metres (``mission.check``) and raises when a
    vehicle's items miss its share.
    """
    shares = [[result.passes[s.pass_index] for s in tour.steps] for tour in result.tours]
    mine = [[m.mission for m in missions if m.vehicle_index == v] for v in range(len(shares))]
    area = result.area
    found = fleet_share_coverage(
        shares,
        mine,
        area.polygon,
        result.swath_width_m,
        area.from_lonlat_xy,
        options.arc_tolerance_m,  # chords of a curved pass stray this far
    )
    return tuple(c.fraction for c in found)
