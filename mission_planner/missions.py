"""A plan's missions, checked: the mission stage of the pipeline, as a library function.

``plan_missions(result, MissionOptions(...))`` builds every vehicle's mission (or sorties) from
a :class:`~mission_planner.planner.Plan` and refuses, with :class:`UnsafePlan`, what must
never reach an autopilot, whoever the caller:

* a tour that does not fit one mission (items, endurance) becomes a campaign of sorties
  (:mod:`.campaign`), each checked against the same limits as written;
* a boat's sorties go out and back by water (the plan's own water transits), never straight;
* every boat mission is checked as the autopilot drives it, straight from item to item (RTL
  included): any point outside safe water, give or take the arc tolerance, is refused;
* every vehicle's items must cover its share of the passes (``MISSION_SHARE_MIN``).

The CLI calls this and only prints; a library user going plan() -> plan_missions() -> upload
gets the same checks. The figures go into the returned summary (``mission_share_coverage``,
per vehicle too, and ``vehicle_parameters``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from mission_planner.coverage.types import Path
from mission_planner.defaults import DEFAULT_RESERVE
from mission_planner.errors import InvalidOption, TooManyItems, UnsafePlan
from mission_planner.gc_tuning import survivors_frozen
from mission_planner.mission import (
    Mission,
    ToLonLat,
    VehicleProfile,
    build_mission,
    get_profile,
    mission_length_m,
    track_points,
)
from mission_planner.mission.check import LEG_TOLERANCE_M, fleet_share_coverage, track_inside
from mission_planner.mission.params import vehicle_parameters
from mission_planner.summary import PlanSummary

if TYPE_CHECKING:  # the campaign stage pulls in the solver and the water model: loaded on use
    from mission_planner.campaign import Campaign, CampaignLimits, SortieBuilder
    from mission_planner.campaign.pieces import PassPieces
    from mission_planner.geofence import FenceOptions, SafetyNet

__all__ = [
    "MissionOptions",
    "PlannedMission",
    "PlannedMissions",
    "default_arc_tolerance_m",
    "plan_missions",
    "refuse_missions_leaving_water",
    "whole_mission",
]


@dataclass(frozen=True)
class MissionOptions:
    """How a plan becomes MAVLink missions (the ``plan`` command's mission options).

    ``vehicle``, ``speed_m_s`` and ``turn_radius_m`` None mean the plan's own; any other None
    means the vehicle profile's value, but ``arc_tolerance_m`` None means
    :func:`default_arc_tolerance_m` of the plan. A vehicle's tour that does not fit one mission (the
    item limit, ``endurance_h`` less the ``reserve`` share, ``max_length_m``), or any plan
    with ``launches`` (lon, lat sites), becomes a campaign of sorties (:mod:`.campaign`);
    ``single_mission`` refuses instead. ``optimise`` False stops at the exact split of the
    tour (a benchmark's baseline).
    """

    vehicle: str | None = None
    max_items: int | None = None
    arc_tolerance_m: float | None = None
    camera_trigger_m: float | None = None
    pass_markers: bool = False
    single_mission: bool = False
    max_length_m: float | None = None
    endurance_h: float | None = None
    reserve: float = DEFAULT_RESERVE
    launches: tuple[tuple[float, float], ...] | None = None
    optimise: bool = True
    altitude_m: float | None = None
    speed_m_s: float | None = None
    acceptance_radius_m: float | None = None
    end: str | None = None
    land_heading_deg: float | None = None
    turn_radius_m: float | None = None
    #: the safety net (:mod:`.geofence`): None draws no fence or rally points
    geofence: FenceOptions | None = None


@dataclass(frozen=True)
class PlannedMission:
    """One mission file set: its vehicle (from 0), the file stem it is written as, the items."""

    vehicle_index: int
    stem: str
    mission: Mission


@dataclass(frozen=True)
class PlannedMissions:
    """Every checked mission of a plan, the plan's summary with the mission figures, and the
    campaign the missions are the sorties of (None: one whole mission per vehicle)."""

    missions: tuple[PlannedMission, ...]
    summary: PlanSummary
    campaign: Campaign | None = None
    #: the fences and rally points (``MissionOptions.geofence``), None when not asked for
    net: SafetyNet | None = None


@survivors_frozen()
def plan_missions(result: Any, options: MissionOptions) -> PlannedMissions:
    """The missions of ``result`` (a Plan) as ``options`` ask, checked; raises UnsafePlan."""
    from mission_planner.campaign import plan_campaign
    from mission_planner.campaign.figures import campaign_figures
    from mission_planner.campaign.pieces import pass_pieces

    options = _for_plan(result, options)
    profile = _profile(options)
    limits = _limits(options, profile)
    whole, reason = _whole_missions(result, options, limits)
    campaign = None
    builders: list[SortieBuilder] = []  # a campaign's (the safety net re-cuts with them)
    if whole is not None:
        missions = whole
    else:
        pieces = pass_pieces(result.passes, result.tours, limits.budget_m)
        builders = [_builder(result, pieces, options, profile, limits)] * len(result.tours)
        campaign = plan_campaign(
            result,
            builders,
            limits,
            options.launches,
            tours=pieces.tours,
            optimise=options.optimise,
        )
        missions = _sortie_missions(campaign, len(result.tours))
    net = None
    if options.geofence is not None:
        net, campaign, missions = _safety_net(
            result, options.geofence, campaign, missions, builders
        )
    refuse_missions_leaving_water(result, missions, options.arc_tolerance_m)
    shares = _share_coverage(result, missions, options, campaign)
    needs = tuple(vehicle_parameters([m.mission for m in missions]))
    figures = None
    if campaign is not None:
        figures = campaign_figures(result, campaign, missions, limits, reason, options)
    summary = result.summary.with_missions(shares, needs, figures)
    if net is not None:
        summary = replace(summary, geofence=net.figures(summary.vehicle))
    return PlannedMissions(tuple(missions), summary, campaign, net)


def _safety_net(
    result: Any,
    options: FenceOptions,
    campaign: Campaign | None,
    missions: list[PlannedMission],
    builders: list[SortieBuilder],
) -> tuple[SafetyNet, Campaign | None, list[PlannedMission]]:
    """The fences and rally points; sorties whose own fence does not fit the vehicle's fence
    storage are first cut into the fewest pieces whose fences do (one pass that still does
    not is flown without, and reported)."""
    from mission_planner.campaign import recut_campaign
    from mission_planner.geofence import FenceShape, fence_fits, plan_safety_net, refuse_unfenced

    shape = FenceShape.of(result, options)  # one, so that no fence is drawn twice
    net = plan_safety_net(result, missions, options, shape)
    if net.unfenced and campaign is not None and options.recut:
        unfit = {k for k, m in enumerate(missions) if m.stem in {u.stem for u in net.unfenced}}
        fits = fence_fits(result, options, shape)
        before = len(campaign.sorties)
        campaign = recut_campaign(campaign, builders, lambda s: fits(s.mission), unfit)
        missions = _sortie_missions(campaign, len(result.tours))
        recut = (len(unfit), len(unfit) + len(campaign.sorties) - before)
        net = replace(plan_safety_net(result, missions, options, shape), recut=recut)
    refuse_unfenced(net, options)
    return net, campaign, missions


def _profile(options: MissionOptions) -> VehicleProfile:
    if options.vehicle is None:
        raise InvalidOption("MissionOptions.vehicle is needed to build a mission without a plan")
    return get_profile(
        options.vehicle,
        speed_m_s=options.speed_m_s,
        turn_radius_m=options.turn_radius_m,
        altitude_m=options.altitude_m,
        acceptance_radius_m=options.acceptance_radius_m,
        end=options.end,
        endurance_h=options.endurance_h,
    )


def _limits(options: MissionOptions, profile: VehicleProfile) -> CampaignLimits:
    from mission_planner.campaign import CampaignLimits

    reserve = options.reserve
    if not (math.isfinite(reserve) and 0 <= reserve < 1):
        raise InvalidOption(f"--reserve must be a share from 0 up to (not) 1, got {reserve:g}")
    if options.max_length_m is not None and not (
        math.isfinite(options.max_length_m) and options.max_length_m > 0
    ):
        raise InvalidOption(f"--max-length must be > 0 m, got {options.max_length_m}")
    cap = profile.max_items if options.max_items is None else options.max_items
    if not 2 <= cap <= 0xFFFF:
        raise InvalidOption(f"--max-items must be 2..65535, got {cap}")
    return CampaignLimits(
        profile.endurance_h, reserve, profile.speed_m_s, cap, options.max_length_m
    )


def _whole_missions(
    result: Any, options: MissionOptions, limits: CampaignLimits
) -> tuple[list[PlannedMission] | None, str]:
    """One mission per vehicle from the plan's start, if each fits the limits; else None and
    why the survey becomes sorties (``single_mission`` refuses instead)."""
    if options.launches and not options.single_mission:
        return None, "launch sites given"
    start = result.tours[0].start
    lon, lat = result.area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    home = (float(lon[0]), float(lat[0]))
    missions = []
    for v, path in enumerate(result.paths):
        stem = "mission" if len(result.paths) == 1 else f"vehicle-{v + 1}"
        who = "the mission" if len(result.paths) == 1 else f"vehicle {v + 1}'s mission"
        vertices = len(track_points(path, options.arc_tolerance_m))
        if vertices > limits.max_items and not options.single_mission:
            return None, f"{who} would have {vertices}+ items, over the {limits.max_items} limit"
        try:
            mission = whole_mission(path, result.area.to_lonlat, home, options)
        except TooManyItems as exc:
            if options.single_mission:
                raise
            return None, f"{who} would have {exc.count} items, over the {limits.max_items} limit"  # type: ignore[attr-defined]
        length = mission_length_m(mission.items)
        if length > limits.budget_m and not options.single_mission:
            hours = length / limits.speed_m_s / 3600
            return None, (
                f"{who} would take {hours:.1f} h, over the {limits.endurance_h:g} h endurance "
                f"less the {100 * limits.reserve:g} % reserve"
                if limits.max_length_m is None or limits.max_length_m >= limits.budget_m
                else f"{who} would be {length / 1000:.1f} km, over --max-length"
            )
        missions.append(PlannedMission(v, stem, mission))
    return missions, ""


def _for_plan(result: Any, options: MissionOptions) -> MissionOptions:
    """The options with the plan's vehicle, speed and turn radius where they say None; a
    mission for another vehicle than the plan's is refused (a plane's plan may cross land)."""
    planned = result.summary.vehicle
    if options.vehicle not in (None, planned):
        raise InvalidOption(
            f"a {planned} plan cannot become {options.vehicle} missions: plan it again with "
            f"vehicle={options.vehicle!r}"
        )
    tolerance = options.arc_tolerance_m
    if tolerance is None:
        boat = result.summary.boat
        tolerance = default_arc_tolerance_m(
            result.swath_width_m, None if boat is None else boat.shore_margin_m
        )
    return replace(
        options,
        arc_tolerance_m=tolerance,
        vehicle=planned,
        speed_m_s=result.summary.speed_m_s if options.speed_m_s is None else options.speed_m_s,
        turn_radius_m=(
            result.turn_radius_m if options.turn_radius_m is None else options.turn_radius_m
        ),
    )


#: The chord tolerance of a mission's arcs, as a share of the swath, and its bounds (metres).
#: bench/as_flown.py (sample lake, 60 m swath, boat): 1 m covers as flown what 0.3 m does
#: (99.109 % against 99.105 %) in 1,027 items instead of 1,513; 3 m still 99.107 % in 684; on
#: the 10 m thesis fields 1 m loses 0.3 % as flown, 0.3 m nothing.
ARC_TOLERANCE_SHARE = 1 / 60
ARC_TOLERANCE_MIN_M = 0.1
ARC_TOLERANCE_MAX_M = 1.0
#: A boat's chords may stray outwards on a turn round a headland: at most this share of its
#: shore margin, so that a chord keeps most of the margin.
ARC_TOLERANCE_MARGIN_SHARE = 0.2
#: Without a plan to size it from (a path alone): the mission builder's own default.
PATH_ARC_TOLERANCE_M = 0.3


def default_arc_tolerance_m(swath_width_m: float, shore_margin_m: float | None = None) -> float:
    """The default ``--arc-tolerance``: a 60th of the swath within 0.1..1 m, for a boat at most
    a fifth of its shore margin. Coverage is decided by the swath, so the tolerance scales
    with it; items fall by a third at 60 m against the old fixed 0.3 m."""
    tolerance = min(
        ARC_TOLERANCE_MAX_M, max(ARC_TOLERANCE_MIN_M, ARC_TOLERANCE_SHARE * swath_width_m)
    )
    if shore_margin_m is not None and shore_margin_m > 0:
        tolerance = min(tolerance, ARC_TOLERANCE_MARGIN_SHARE * shore_margin_m)
    return tolerance


def whole_mission(
    path: Path,
    to_lonlat: ToLonLat,
    home_lonlat: tuple[float, float],
    options: MissionOptions,
) -> Mission:
    """One vehicle's whole mission for ``path`` (metres), as ``options`` ask; raises
    TooManyItems over the item limit (the campaign is how a survey too big for one flies)."""
    tolerance = options.arc_tolerance_m
    common: dict[str, Any] = {
        "home_lonlat": home_lonlat,
        "arc_tolerance_m": PATH_ARC_TOLERANCE_M if tolerance is None else tolerance,
        "camera_trigger_m": options.camera_trigger_m,
        "max_items": options.max_items,
        "land_heading_deg": options.land_heading_deg,
        "pass_markers": options.pass_markers,
    }
    return build_mission(path, to_lonlat, _profile(options), **common)


def _builder(
    result: Any,
    pieces: PassPieces,
    options: MissionOptions,
    profile: VehicleProfile,
    limits: CampaignLimits,
) -> SortieBuilder:
    from mission_planner.campaign import SortieBuilder

    return SortieBuilder(
        passes=pieces.passes,
        plan_passes=pieces.origin,
        turn_radius_m=result.turn_radius_m,
        transits=result.transits,
        to_lonlat=result.area.to_lonlat,
        profile=profile,
        arc_tolerance_m=options.arc_tolerance_m,
        camera_trigger_m=options.camera_trigger_m,
        pass_markers=options.pass_markers,
        land_heading_deg=options.land_heading_deg,
        budget_m=limits.budget_m,
        max_items=limits.max_items,
    )


def _sortie_missions(campaign: Campaign, vehicles: int) -> list[PlannedMission]:
    """Every sortie's mission, named ``mission_<k>`` (``vehicle-<v>_<k>`` for a fleet)."""
    return [
        PlannedMission(
            s.vehicle,
            f"mission_{s.number}" if vehicles == 1 else f"vehicle-{s.vehicle + 1}_{s.number}",
            s.mission,
        )
        for s in campaign.sorties
    ]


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
    result: Any,
    missions: list[PlannedMission],
    options: MissionOptions,
    campaign: Campaign | None = None,
) -> tuple[float, ...]:
    """Each vehicle's mission checked against its share of the passes: the share covered.

    The check reads the mission items back to metres (``mission.check``) and raises when a
    vehicle's items miss its share.
    """
    if campaign is None:
        shares = [[result.passes[s.pass_index] for s in tour.steps] for tour in result.tours]
    else:  # a fleet's sorties were shared out again, on their lengths as written
        shares = [
            [
                campaign.passes[step.pass_index]
                for s in campaign.sorties
                if s.vehicle == v
                for step in s.tour.steps
            ]
            for v in range(len(result.tours))
        ]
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
