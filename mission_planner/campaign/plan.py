"""plan_campaign(): a plan's tours as sorties from launch sites, within endurance and items.

The stage after the solve (``../shared/design.md``: "a campaign: sorties within endurance and
item limits from launch sites, optimised as a whole"):

1. sites: the given ones, snapped; or, with none given, the shore point (of the plan's start
   and ``CANDIDATES`` spread along the tour) whose exact split is shortest;
2. the exact split of each vehicle's tour (``campaign.split``), a site chosen per sortie, the
   closed tour opened at the best of ``ROTATIONS`` places;
3. each sortie built and checked exactly, re-cut where an estimate was short;
4. ``optimise``: each sortie re-solved from its site (``campaign.improve``), then the tour
   made of the re-solved sorties split again; a round is kept only if the campaign is shorter;
   then small sorties absorbed by nearby ones with room (``improve.absorb_small``).

The objective is the campaign's length (its time at the survey speed), ways out and back
included; with several vehicles each vehicle's sorties are cut from its own tour.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mission_planner.campaign.build import FIXED_ITEMS, SortieBuilder, SortieTooLong
from mission_planner.campaign.improve import absorb_small, resolve_sortie
from mission_planner.campaign.sites import (
    CANDIDATES,
    candidate_points,
    site_from_xy,
    sites_from_lonlat,
)
from mission_planner.campaign.split import Cut, NoSortieFits, best_rotation, exact_split
from mission_planner.campaign.types import Campaign, LaunchSite, Sortie
from mission_planner.campaign.ways import StepFigures
from mission_planner.coverage.types import Tour, TourStep
from mission_planner.errors import InfeasiblePlan

__all__ = ["CampaignLimits", "plan_campaign"]

#: Rounds of re-solving sorties and splitting again (each kept only if shorter).
ROUNDS = 2


@dataclass(frozen=True)
class CampaignLimits:
    """What every sortie must fit: ``endurance_h`` x (1 - ``reserve``) at ``speed_m_s``, or
    ``max_length_m`` if shorter, and ``max_items``."""

    endurance_h: float
    reserve: float
    speed_m_s: float
    max_items: int
    max_length_m: float | None = None

    @property
    def budget_m(self) -> float:
        flown = self.endurance_h * 3600.0 * (1.0 - self.reserve) * self.speed_m_s
        return flown if self.max_length_m is None else min(flown, self.max_length_m)


def plan_campaign(
    result: Any,
    builders: Sequence[SortieBuilder],
    limits: CampaignLimits,
    launches: Sequence[tuple[float, float]] | None = None,
    *,
    tours: Sequence[Tour] | None = None,
    optimise: bool = True,
    seed: int = 0,
) -> Campaign:
    """The campaign of ``result`` (a Plan): one builder per vehicle (see module docstring),
    each vehicle's tour ``tours`` (default the plan's) over the builders' passes."""
    water = None if result.transits is None else result.transits.mesh_water
    depth = result.turn_radius_m
    tours = result.tours if tours is None else tours
    figures = [b.figures(tour.steps) for b, tour in zip(builders, tours, strict=True)]
    if launches:
        sites = sites_from_lonlat(result.area, launches, water, depth)
    else:
        sites = (_best_site(result, builders, figures, limits, water, depth),)
    sorties: list[Sortie] = []
    for v, (builder, fig) in enumerate(zip(builders, figures, strict=True)):
        mine = _split_and_build(builder, v, fig, sites, limits)
        if optimise:
            mine = _optimise(builder, v, sites, mine, limits, seed)
        sorties += mine
    if len(builders) > 1:
        sorties = balanced(sorties, len(builders))
    numbered = []
    for v in range(len(builders)):
        mine = [s for s in sorties if s.vehicle == v]
        numbered += [_numbered(s, k) for k, s in enumerate(mine, start=1)]
    method = (
        "campaign optimiser (sorties re-solved from their sites)" if optimise else "exact split"
    )
    passes = tuple(builders[0].passes)
    return Campaign(sites, tuple(numbered), limits.budget_m, method, limits.speed_m_s, passes)


def recut_campaign(
    campaign: Campaign,
    builders: Sequence[SortieBuilder],
    also_fits: Callable[[Sortie], bool],
    unfit: set[int],
) -> Campaign:
    """The campaign with its sorties numbered ``unfit`` (indices into ``campaign.sorties``)
    cut into the fewest pieces in order that each meet ``also_fits`` too (the safety net's:
    its fence fits the vehicle's storage) within the campaign's limits; a single pass that
    still does not is kept as it is (its caller reports it)."""
    sorties: list[Sortie] = []
    for k, sortie in enumerate(campaign.sorties):
        if k not in unfit:
            sorties.append(sortie)
            continue
        builder = builders[sortie.vehicle]
        site = campaign.sites[sortie.site]
        sorties += _fenced_pieces(builder, also_fits, sortie.vehicle, site, sortie.tour.steps)
    numbered = []
    for v in range(len(builders)):
        mine = [s for s in sorties if s.vehicle == v]
        numbered += [_numbered(s, n) for n, s in enumerate(mine, start=1)]
    return replace(campaign, sorties=tuple(numbered))


def _fenced_pieces(
    builder: SortieBuilder,
    also_fits: Callable[[Sortie], bool],
    vehicle: int,
    site: LaunchSite,
    steps: Sequence[TourStep],
) -> list[Sortie]:
    """``steps`` as the fewest sorties in order that each meet the limits and ``also_fits``:
    the longest prefix that does (a binary search, as a shorter prefix fits where a longer
    one does), then the rest the same way."""

    def good(piece: Sortie) -> bool:
        return builder.fits(piece) and also_fits(piece)

    out: list[Sortie] = []
    rest = tuple(steps)
    while rest:
        whole = builder.build_drivable(vehicle, site, rest)
        if len(rest) == 1 or good(whole):
            out.append(whole)
            break
        taken, best = 1, builder.build_drivable(vehicle, site, rest[:1])
        lo, hi = 2, len(rest) - 1
        while lo <= hi:
            mid = (lo + hi) // 2
            piece = builder.build_drivable(vehicle, site, rest[:mid])
            if good(piece):
                taken, best, lo = mid, piece, mid + 1
            else:
                hi = mid - 1
        out.append(best)
        rest = rest[taken:]
    return out


def balanced(sorties: Sequence[Sortie], vehicles: int) -> list[Sortie]:
    """The sorties shared out between the vehicles on their lengths as written, longest first
    to the least loaded (LPT scheduling, within 4/3 of the least makespan): a sortie leaves
    from a site and comes back to it, so any vehicle may fly it, and each vehicle flies its
    sorties one after another. The fleet's tours were balanced on planned lengths, without
    the ways out and back."""
    load = [0.0] * vehicles
    owner = [0] * len(sorties)
    for k in sorted(range(len(sorties)), key=lambda k: -sorties[k].length_m):
        v = min(range(vehicles), key=lambda u: (load[u], u))
        load[v] += sorties[k].length_m
        owner[k] = v
    # each vehicle flies its sorties in the campaign's order (neighbouring parts in turn)
    return [replace(s, vehicle=v) for s, v in zip(sorties, owner, strict=True)]


def _cuts(
    builder: SortieBuilder,
    fig: StepFigures,
    sites: Sequence[LaunchSite],
    limits: CampaignLimits,
    *,
    rotate: bool = True,
) -> tuple[StepFigures, list[Cut]]:
    """The exact split (of the best rotation of the closed tour, if ``rotate``), with the
    figures in the order it was split."""
    ways = builder.ways([s.xy_m for s in sites], fig)
    try:
        if rotate:
            return best_rotation(fig, ways, limits.budget_m, limits.max_items, FIXED_ITEMS)
        return fig, exact_split(fig, ways, limits.budget_m, limits.max_items, FIXED_ITEMS)
    except NoSortieFits as exc:
        raise InfeasiblePlan(_no_fit_text(builder, fig, ways, exc.step, limits)) from None


def _split_and_build(
    builder: SortieBuilder,
    vehicle: int,
    fig: StepFigures,
    sites: Sequence[LaunchSite],
    limits: CampaignLimits,
) -> list[Sortie]:
    out: list[Sortie] = []
    fig, cuts = _cuts(builder, fig, sites, limits)
    for cut in cuts:
        steps = fig.steps[cut.first : cut.stop]
        try:
            out += builder.build_fitting(vehicle, sites[cut.site], steps)
        except SortieTooLong as exc:
            raise InfeasiblePlan(_too_long_text(builder, exc.sortie, limits)) from None
    return out


def _optimise(
    builder: SortieBuilder,
    vehicle: int,
    sites: Sequence[LaunchSite],
    sorties: list[Sortie],
    limits: CampaignLimits,
    seed: int,
) -> list[Sortie]:
    """Re-solve every sortie from its site, then split the re-solved order again; per round
    kept only while the campaign gets shorter. Then small sorties are absorbed by others."""
    best = sorties
    for _ in range(ROUNDS):
        resolved = [resolve_sortie(builder, sites[s.site], s, seed=seed) for s in best]
        order = tuple(step for s in resolved for step in s.tour.steps)
        again = _split_and_build(builder, vehicle, builder.figures(order), sites, limits)
        candidate = min((resolved, again), key=_total)
        if _total(candidate) >= _total(best) - 1e-6:
            break
        best = candidate
    return absorb_small(builder, sites, best, seed=seed)


def _total(sorties: Sequence[Sortie]) -> float:
    return float(sum(s.length_m for s in sorties))


def _numbered(sortie: Sortie, number: int) -> Sortie:
    return replace(sortie, number=number)


def _best_site(
    result: Any,
    builders: Sequence[SortieBuilder],
    figures: Sequence[StepFigures],
    limits: CampaignLimits,
    water: object | None,
    depth_m: float,
) -> LaunchSite:
    """The shore point whose exact split (all vehicles') is shortest, among the plan's start
    and the shore nearest ``CANDIDATES`` stretches of the first tour."""
    start = result.tours[0].start
    entries = figures[0].entries[:, :2]
    groups = np.array_split(np.arange(len(entries)), min(CANDIDATES, len(entries)))
    centres = np.array([entries[g].mean(axis=0) for g in groups if len(g)])
    points = [(start.x_m, start.y_m), *candidate_points(result.area, centres)]
    best: tuple[float, LaunchSite] | None = None
    why: InfeasiblePlan | None = None  # the plan's start's, if no candidate works
    for xy in points:
        site = site_from_xy(result.area, 0, xy, water, given=False, depth_m=depth_m)
        total = 0.0
        for builder, fig in zip(builders, figures, strict=True):
            try:
                _, cuts = _cuts(builder, fig, [site], limits, rotate=False)
            except InfeasiblePlan as exc:
                why = why or exc
                total = math.inf
                break
            total += sum(c.length_m for c in cuts)
        if best is None or total < best[0]:
            best = (total, site)
    assert best is not None
    if not math.isfinite(best[0]):
        assert why is not None
        raise why
    return best[1]


def _no_fit_text(
    builder: SortieBuilder, fig: StepFigures, ways: Any, step: int, limits: CampaignLimits
) -> str:
    """Why the pass at ``step`` fits no sortie: its distance and the endurance it needs."""
    x, y = fig.entries[step, :2]
    where = _pass_where(builder, fig.steps[step].pass_index, float(x), float(y))
    out = ways.out_m[:, step]
    if not np.isfinite(out).any():
        return f"{where}: no launch site reaches it by water; give a --launch on its water"
    need = float(np.min(out + fig.coverage_m[step] + ways.back_m[:, step]))
    if need <= limits.budget_m:  # short enough: it is the items that do not fit
        items = FIXED_ITEMS + ways.out_items[:, step] + fig.pass_items[step]
        least = int(np.min(items + ways.back_items[:, step]))
        return (
            f"{where}: a sortie out to it and back needs about {least} mission items, more "
            f"than the {limits.max_items} the vehicle stores; use a coarser --arc-tolerance "
            f"(now {builder.arc_tolerance_m:g} m), a larger --max-items, or a launch nearer to it"
        )
    return _endurance_text(where, float(np.min(out)), need, limits)


def _too_long_text(builder: SortieBuilder, sortie: Sortie, limits: CampaignLimits) -> str:
    step = sortie.tour.steps[0]
    entry = builder.passes[step.pass_index].entry(step.reverse)
    where = _pass_where(builder, step.pass_index, entry.x_m, entry.y_m)
    if sortie.items > limits.max_items:
        return (
            f"{where}: a sortie out to it and back alone needs {sortie.items} mission items, "
            f"more than the {limits.max_items} the vehicle stores; use a coarser "
            f"--arc-tolerance (now {builder.arc_tolerance_m:g} m), a larger --max-items, or a "
            "launch site nearer to it"
        )
    return _endurance_text(where, sortie.way_m / 2, sortie.length_m, limits)


def _pass_where(builder: SortieBuilder, k: int, x_m: float, y_m: float) -> str:
    """How errors name pass ``k`` of the builder's passes, entered at (x, y): by the plan's
    number and the entry's lon/lat."""
    lon, lat = builder.to_lonlat(np.array([x_m]), np.array([y_m]))
    return f"pass {builder.plan_pass(k)} (at {float(lon[0]):.5f},{float(lat[0]):.5f})"


def _endurance_text(where: str, distance_m: float, need_m: float, limits: CampaignLimits) -> str:
    speed = limits.speed_m_s
    hours = need_m / speed / 3600.0
    wanted = hours / (1.0 - limits.reserve)
    cap = (
        f"--max-length {limits.max_length_m:.0f} m"
        if limits.max_length_m is not None and limits.max_length_m <= limits.budget_m
        else f"{limits.endurance_h:g} h endurance less the {100 * limits.reserve:g} % reserve"
    )
    return (
        f"{where} is {distance_m / 1000:.2f} km from the nearest launch site; one sortie out to "
        f"it and back is {need_m / 1000:.2f} km, {hours:.2f} h at {speed:g} m/s, over the "
        f"{limits.budget_m / 1000:.2f} km a sortie may be ({cap}). Give an --endurance of at "
        f"least {wanted:.2f} h, or a --launch nearer to it"
    )
