"""A campaign's figures for the summary: totals, sites, and each sortie as written."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mission_planner.campaign.plan import CampaignLimits
from mission_planner.campaign.types import Campaign
from mission_planner.mission import MISSION_SUFFIXES
from mission_planner.mission.check import share_coverage
from mission_planner.summary import CampaignFigures, SiteFigures, SortieFigures

__all__ = ["campaign_figures"]


def campaign_figures(
    result: Any,
    campaign: Campaign,
    missions: Sequence[Any],
    limits: CampaignLimits,
    reason: str,
    options: Any,
) -> CampaignFigures:
    """The figures of ``campaign`` whose sorties were written as ``missions`` (same order).

    Each sortie's share coverage is measured on its own items against its own passes, so a
    sortie that lost a pass shows here even when its vehicle's whole set covers it.
    """
    speed = limits.speed_m_s
    sorties = []
    for sortie, planned in zip(campaign.sorties, missions, strict=True):
        site = campaign.sites[sortie.site]
        passes = [campaign.passes[s.pass_index] for s in sortie.tour.steps]
        share = share_coverage(
            [sortie.mission],
            passes,
            result.area.polygon,
            result.swath_width_m,
            result.area.from_lonlat_xy,
            options.arc_tolerance_m,
        )
        sorties.append(
            SortieFigures(
                vehicle=sortie.vehicle + 1,
                sortie=sortie.number,
                site=sortie.site + 1,
                lon=site.lonlat[0],
                lat=site.lonlat[1],
                items=sortie.items,
                length_m=sortie.length_m,
                way_length_m=sortie.way_m,
                duration_s=sortie.length_m / speed,
                passes=sortie.passes,
                share_coverage=share.fraction,
                files=tuple(planned.stem + suffix for suffix in MISSION_SUFFIXES),
            )
        )
    vehicles = len(result.tours)
    return CampaignFigures(
        length_m=campaign.length_m,
        duration_s=campaign.length_m / speed,
        way_length_m=campaign.way_m,
        makespan_s=max(campaign.vehicle_lengths_m(vehicles)) / speed,
        budget_m=limits.budget_m,
        endurance_h=limits.endurance_h,
        reserve=limits.reserve,
        max_items=limits.max_items,
        arc_tolerance_m=options.arc_tolerance_m,
        method=campaign.method,
        reason=reason,
        sites=tuple(
            SiteFigures(s.index + 1, s.lonlat[0], s.lonlat[1], s.moved_m, s.given)
            for s in campaign.sites
        ),
        sorties=tuple(sorties),
    )
