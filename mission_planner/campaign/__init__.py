"""The campaign stage: a plan's tours as sorties from launch sites, within endurance and items.

``plan_campaign`` (see :mod:`.plan`) is the entry point; ``missions.plan_missions`` calls it
whenever one mission per vehicle would not fit, or launch sites are given.
"""

from mission_planner.campaign.build import SortieBuilder
from mission_planner.campaign.plan import CampaignLimits, plan_campaign, recut_campaign
from mission_planner.campaign.sites import MAX_SITE_OFFSET_M
from mission_planner.campaign.types import Campaign, LaunchSite, Sortie

__all__ = [
    "MAX_SITE_OFFSET_M",
    "Campaign",
    "CampaignLimits",
    "LaunchSite",
    "Sortie",
    "SortieBuilder",
    "plan_campaign",
    "recut_campaign",
]
