"""A plan's figures, typed: what plan() measured and checked, and plan.json's ``summary``.

One frozen value per group of figures. The groups a plan does not have (no coverage target,
one vehicle, no fence, a plane) are None and write no keys. ``PlanSummary.to_dict()`` is
plan.json's ``summary``, flat, with the keys it has always had, so files written before the
summary was typed read the same. A check reads an attribute, not a key: a renamed figure is
an error where it is read, not a silent pass.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from mission_planner.mission.params import ParamRequirement

__all__ = [
    "BoatFigures",
    "CampaignFigures",
    "FenceFigures",
    "FenceSetFigures",
    "FleetFigures",
    "GeofenceFigures",
    "ParamAdvice",
    "PlanSummary",
    "SiteFigures",
    "SolveFigures",
    "SortieFigures",
    "TrimFigures",
    "UnfencedFigures",
    "UnreachableFigures",
    "VehicleFigures",
]


@dataclass(frozen=True)
class SolveFigures:
    """How the tour was found: solver, mode, status, the bound on the optimum, time."""

    solver: str
    solve_mode: str
    solver_status: str
    lower_bound_m: float | None
    bound_method: str | None
    solve_time_s: float
    #: lazy rounds (a boat's or a fence's transits priced on the tour), when there were any
    #: (in parts mode, every part's solves together)
    solve_rounds: int | None = None
    #: the last tour uses only priced transits (every part's, in parts mode); False: the
    #: rounds ran out first, and some transit in the tour was priced only after its solve
    transits_converged: bool | None = None
    #: the rounds ran out and a closing solve over priced transits only made the last tour
    #: (in some part, in parts mode): converged, but "feasible", never proved optimal
    transits_closing_round: bool | None = None
    #: tour-aware trims of a free plane at a coverage target
    trim_rounds: int | None = None
    #: what a boat's (or fenced plane's) transit pricing took, beside the solver's own time
    pricing_time_s: float | None = None


@dataclass(frozen=True)
class TrimFigures:
    """What trimming to a coverage target changed, or why it changed nothing."""

    passes_untrimmed: int
    untrimmed_coverage_length_m: float
    trim_status: str


@dataclass(frozen=True)
class VehicleFigures:
    """One vehicle of a fleet: its passes and the path it drives."""

    vehicle: int
    passes: int
    coverage_length_m: float
    transit_length_m: float
    total_length_m: float
    estimated_time_s: float
    mission_share_coverage: float | None = None


@dataclass(frozen=True)
class FleetFigures:
    """Several vehicles: each one's figures and how close two come."""

    stagger_s: float
    fleet_finish_s: float
    clustering: str
    per_vehicle: tuple[VehicleFigures, ...]
    min_separation_m: float | None
    min_separation_at_s: float | None
    min_separation_vehicles: tuple[int, int] | None
    separation_warning: bool


@dataclass(frozen=True)
class FenceFigures:
    """A fenced plane's path against its fence (1 m samples)."""

    inside_fence_fraction: float
    first_outside_fence_xy: tuple[float, float] | None


@dataclass(frozen=True)
class UnreachableFigures:
    """A piece of the lake a boat cannot reach, where it is and why."""

    area_m2: float
    lon: float
    lat: float
    reason: str


@dataclass(frozen=True)
class BoatFigures:
    """A boat plan's independent safety checks, its pass counts and the water it leaves out."""

    shore_margin_m: float
    straight_passes: int
    shoreline_passes: int
    shoreline_rings: int
    transits_routed: int
    transits_failed: int
    unreachable: tuple[UnreachableFigures, ...]
    inside_safe_water_fraction: float
    first_outside_safe_water_xy: tuple[float, float] | None
    min_shore_distance_m: float
    reachable_coverage_fraction: float
    unreachable_area_m2: float
    launch_moved_m: float


@dataclass(frozen=True)
class SiteFigures:
    """A launch site: where sorties start and end (lon/lat), and how far it was snapped."""

    site: int
    lon: float
    lat: float
    moved_m: float
    given: bool


@dataclass(frozen=True)
class SortieFigures:
    """One sortie as written: its vehicle and number (from 1), site, items and lengths (the
    ways out and back included), the share of its passes' area its items cover, its files."""

    vehicle: int
    sortie: int
    site: int
    lon: float
    lat: float
    items: int
    length_m: float
    way_length_m: float
    duration_s: float
    passes: int
    share_coverage: float
    files: tuple[str, ...]


@dataclass(frozen=True)
class CampaignFigures:
    """The survey as flown, sortie by sortie: totals with every way out and back.

    ``makespan_s``: the longest vehicle's sorties end to end (the campaign's time with one).
    """

    length_m: float
    duration_s: float
    way_length_m: float
    makespan_s: float
    budget_m: float
    endurance_h: float
    reserve: float
    max_items: int
    arc_tolerance_m: float
    method: str
    reason: str
    sites: tuple[SiteFigures, ...]
    sorties: tuple[SortieFigures, ...]


@dataclass(frozen=True)
class FenceSetFigures:
    """One fence and its rally points (plan.json ``summary.geofence.fences``)."""

    missions: tuple[str, ...]
    points: int
    storage_bytes: int
    clearance_m: float
    islands_fenced: int
    islands_unfenced: int
    #: (lon, lat, area m²) of each island the fence reaches but leaves unfenced (storage)
    islands_left_out: tuple[tuple[float, float, float], ...]
    rally_points: int
    rally_reach_fraction: float
    rally_farthest_m: float


@dataclass(frozen=True)
class UnfencedFigures:
    """A mission whose fence does not fit the vehicle's fence storage: what it needs."""

    mission: str
    points: int
    storage_bytes: int


@dataclass(frozen=True)
class ParamAdvice:
    """A parameter the fence and rally points need, recommended and never set."""

    name: str
    value: float
    why: str


@dataclass(frozen=True)
class GeofenceFigures:
    """The safety net: fences (one, or one per mission), rally points, recommendations."""

    fence_margin_m: float
    budget_points: int
    outline_vertices: int
    per_mission: bool
    fences: tuple[FenceSetFigures, ...]
    unfenced: tuple[UnfencedFigures, ...]
    parameters: tuple[ParamAdvice, ...]
    #: (sorties whose fence did not fit, the sorties they were re-cut into), if any were
    recut: tuple[int, int] | None = None


#: The groups, written into the flat dictionary by their own fields.
_GROUPS = ("solve", "trim", "fleet", "fence", "boat")
#: Figures that appear in the dictionary only once they exist.
_OPTIONAL = (
    "solve_rounds",
    "transits_converged",
    "transits_closing_round",
    "trim_rounds",
    "pricing_time_s",
    "mission_share_coverage",
)


@dataclass(frozen=True)
class PlanSummary:
    """Every figure of a plan (metres, seconds, fractions of 1; angle as in plan.json)."""

    vehicle: str
    area_km2: float
    cells: int
    passes: int
    sweep_angle_deg: float
    coverage_length_m: float
    transit_length_m: float
    total_length_m: float
    estimated_time_s: float
    speed_m_s: float
    coverage_fraction: float
    coverage_target: float
    graph: str
    finish: str
    iterations: int | None
    vehicles: int
    makespan_m: float
    outline_vertices: int
    planning_vertices: int
    solve: SolveFigures
    trim: TrimFigures | None = None
    fleet: FleetFigures | None = None
    fence: FenceFigures | None = None
    boat: BoatFigures | None = None
    #: the missions' stage: the least share of its passes a vehicle's items cover
    mission_share_coverage: float | None = None
    #: the missions' stage: the vehicle parameters the missions rely on
    vehicle_parameters: tuple[ParamRequirement, ...] | None = None
    #: the missions' stage: the sorties, when the survey is flown as more than one mission
    #: per vehicle or from given launch sites (plan.json ``summary.campaign``)
    campaign: CampaignFigures | None = None
    #: the safety net's stage: fences and rally points (plan.json ``summary.geofence``)
    geofence: GeofenceFigures | None = None

    def with_missions(
        self,
        shares: tuple[float, ...],
        needs: tuple[ParamRequirement, ...],
        campaign: CampaignFigures | None = None,
    ) -> PlanSummary:
        """The summary with the missions' figures: each vehicle's share coverage and needs,
        and the campaign's sorties if there are several."""
        fleet = self.fleet
        if fleet is not None:
            per = tuple(
                replace(v, mission_share_coverage=c)
                for v, c in zip(fleet.per_vehicle, shares, strict=True)
            )
            fleet = replace(fleet, per_vehicle=per)
        return replace(
            self,
            mission_share_coverage=min(shares),
            fleet=fleet,
            vehicle_parameters=needs,
            campaign=campaign,
        )

    def to_dict(self) -> dict[str, Any]:
        """plan.json's ``summary``: one flat dictionary, JSON types only."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _GROUPS:
                if value is not None:
                    out |= _flat(value)
            elif f.name == "vehicle_parameters":
                if value is not None:
                    out[f.name] = [need.to_dict() for need in value]
            elif f.name in ("campaign", "geofence"):
                if value is not None:
                    out[f.name] = _flat(value)
            elif not (f.name in _OPTIONAL and value is None):
                out[f.name] = _json(value)
        return out


def _flat(group: Any) -> dict[str, Any]:
    return {
        f.name: _json(getattr(group, f.name))
        for f in fields(group)
        if not (f.name in _OPTIONAL and getattr(group, f.name) is None)
    }


def _json(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_json(v) for v in value]
    if hasattr(value, "__dataclass_fields__"):
        return _flat(value)
    return value
