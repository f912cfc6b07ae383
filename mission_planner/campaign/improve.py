"""Better sorties than cuts of one tour: each sortie's passes re-solved from its own site, and
small sorties absorbed by others.

The tour was solved as one closed loop, so a cut of it enters its passes where the loop came
from, not where the site is. Re-solving the sortie's GTSP with the site as the depot lets it
start and end near the site (a loop out along one side, back along the other). The solver
starts from the cut's order, and a re-solve is kept only if it is shorter as written.

A cut of the tour in order can leave a sortie of a pass or two between two full ones (a
4-minute flight on Jocassee: a take-off and a landing, and a way out and back, for 2 km of
passes). ``absorb_small`` moves all of a small sortie's passes into a nearby sortie with room,
re-solved from that sortie's site, when the pair as one is shorter as written and fits.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mission_planner.campaign.build import SORTIE_ITERATIONS, SortieBuilder
from mission_planner.campaign.types import LaunchSite, Sortie
from mission_planner.errors import UnsafePlan

__all__ = ["absorb_small", "resolve_sortie"]

#: Sorties nearest a small one that are tried as its host (each try is a re-solve and a build).
HOSTS_TRIED = 3


def resolve_sortie(
    builder: SortieBuilder, site: LaunchSite, sortie: Sortie, *, seed: int
) -> Sortie:
    """The sortie with its passes re-ordered from its site, if that is shorter and fits."""
    steps = sortie.tour.steps
    if len(steps) < 2:
        return sortie
    order = builder.order_from_site(site, steps, iterations=SORTIE_ITERATIONS, seed=seed)
    if order is None or order == steps:
        return sortie
    try:
        candidate = builder.build(sortie.vehicle, site, order)
    except UnsafePlan:
        return sortie
    if builder.fits(candidate) and candidate.length_m < sortie.length_m:
        return candidate
    return sortie


def absorb_small(
    builder: SortieBuilder, sites: Sequence[LaunchSite], sorties: list[Sortie], *, seed: int
) -> list[Sortie]:
    """The sorties with each small one, smallest first, merged into one of the
    ``HOSTS_TRIED`` nearest (by their passes' centres) whose room could take it, where the
    merged sortie fits and is shorter than the two."""
    out = list(sorties)
    for small in sorted(sorties, key=lambda s: s.length_m):
        if not any(s is small for s in out) or len(out) < 2:
            continue  # merged into a host already
        if small.length_m - small.way_m > 0.5 * builder.budget_m:
            break  # the rest are too long to fit beside another sortie
        merged = _absorbed(builder, sites, out, small, seed)
        if merged is not None:
            host, sortie = merged
            out = [sortie if s is host else s for s in out if s is not small]
    return out


def _absorbed(
    builder: SortieBuilder,
    sites: Sequence[LaunchSite],
    sorties: list[Sortie],
    small: Sortie,
    seed: int,
) -> tuple[Sortie, Sortie] | None:
    """(host, merged sortie) for the first host that takes ``small``, or None."""
    centre = _centre(builder, small)
    room = [
        s
        for s in sorties
        if s is not small
        and s.vehicle == small.vehicle
        and s.length_m + small.length_m - small.way_m <= builder.budget_m
    ]
    room.sort(key=lambda s: float(np.hypot(*(_centre(builder, s) - centre))))
    for host in room[:HOSTS_TRIED]:
        site = sites[host.site]
        steps = host.tour.steps + small.tour.steps
        order = builder.order_from_site(site, steps, iterations=SORTIE_ITERATIONS, seed=seed)
        if order is None:
            continue
        try:
            candidate = builder.build(host.vehicle, site, order)
        except UnsafePlan:
            continue
        if builder.fits(candidate) and candidate.length_m < host.length_m + small.length_m:
            return host, candidate
    return None


def _centre(builder: SortieBuilder, sortie: Sortie) -> np.ndarray:
    """Mean of the sortie's pass midpoints (metres)."""
    mids = [
        np.add(builder.passes[s.pass_index].a, builder.passes[s.pass_index].b) / 2.0
        for s in sortie.tour.steps
    ]
    return np.mean(mids, axis=0)
