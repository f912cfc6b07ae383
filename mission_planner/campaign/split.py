"""The exact split of one tour into sorties: dynamic programming over the cut points.

Sortie [i, j) flies steps i..j-1 of the tour from one site: out to step i's entry, the passes
and the plan's transits between them, back from step j-1's exit. Its length is
``out[s, i] + inner(i, j) + back[s, j-1]``, minimised over the sites s. ``best[j]`` is the
shortest campaign covering steps 0..j-1; each j looks back over the i whose sortie still fits
the length budget and the item cap, so the work is n x (steps per sortie) x sites, vectorised
over i. Given the tour's order, no split is shorter (the floor the campaign optimiser beats).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mission_planner.campaign.split_kernels import split_programme
from mission_planner.campaign.ways import SiteWays, StepFigures

__all__ = ["ROTATIONS", "Cut", "NoSortieFits", "best_rotation", "exact_split", "sortie_cost"]

#: Where the closed tour is opened for the split: this many starts spread along it, the tour's
#: own first. The ways cost the same whatever the order, so each try is one DP.
ROTATIONS = 12


@dataclass(frozen=True)
class Cut:
    """Steps ``first`` .. ``stop - 1`` flown from ``site``, estimated ``length_m`` and items."""

    site: int
    first: int
    stop: int
    length_m: float
    items: int


class NoSortieFits(Exception):
    """Step ``step`` cannot be flown in any sortie within the limits (internal signal)."""

    def __init__(self, step: int) -> None:
        super().__init__(step)
        self.step = step


def exact_split(
    fig: StepFigures, ways: SiteWays, budget_m: float, item_cap: int, fixed_items: int
) -> list[Cut]:
    """The cuts of the shortest campaign over ``fig``'s steps in order (see module docstring).

    Raises NoSortieFits with the first step that no sortie can reach within the limits.
    """
    n = len(fig)
    # A transit with no safe way (inf) may not lie inside a sortie: priced above any budget,
    # finite so that the running sums stay exact.
    link_m = np.where(np.isfinite(fig.link_m), fig.link_m, 2.0 * budget_m + 1.0)
    run = np.r_[0.0, np.cumsum(fig.coverage_m + link_m)]  # run[k]: steps 0..k-1, links in
    run_items = np.r_[0, np.cumsum(fig.pass_items + fig.link_items)]
    # best[j]: the shortest campaign over steps 0..j-1; each j looks back over the i whose
    # sortie [i, j) still fits, inner(i, j) = run[j] - run[i] - link[i] (compiled)
    _, choice, unreached = split_programme(
        run,
        run_items,
        link_m,
        np.asarray(fig.link_items, dtype=np.int64),
        ways.out_m,
        ways.back_m,
        ways.out_items,
        ways.back_items,
        float(budget_m),
        int(item_cap),
        int(fixed_items),
    )
    if unreached >= 0:
        raise NoSortieFits(int(unreached))
    cuts = []
    j = n
    while j > 0:
        first, site, items = (int(v) for v in choice[j])
        cuts.append(Cut(site, first, j, sortie_cost(fig, ways, site, first, j), items))
        j = first
    return cuts[::-1]


def sortie_cost(fig: StepFigures, ways: SiteWays, site: int, first: int, stop: int) -> float:
    """The estimated length of one sortie (as the split prices it)."""
    inner = float(fig.coverage_m[first:stop].sum() + fig.link_m[first + 1 : stop].sum())
    return float(ways.out_m[site, first] + inner + ways.back_m[site, stop - 1])


def best_rotation(
    fig: StepFigures, ways: SiteWays, budget_m: float, item_cap: int, fixed_items: int
) -> tuple[StepFigures, list[Cut]]:
    """The exact split of the closed tour opened where it is shortest (of ``ROTATIONS``
    starts): the figures in that order and its cuts. Raises NoSortieFits (the tour's own
    start's) when no start splits."""
    n = len(fig)
    offsets = [0]
    if np.isfinite(fig.wrap_m) and n > 1:
        offsets += sorted({round(k * n / ROTATIONS) % n for k in range(1, ROTATIONS)} - {0})
    best: tuple[float, StepFigures, list[Cut]] | None = None
    first_error: NoSortieFits | None = None
    for offset in offsets:
        turned = fig.rotated(offset) if offset else fig
        try:
            cuts = exact_split(
                turned, ways.rotated(offset) if offset else ways, budget_m, item_cap, fixed_items
            )
        except NoSortieFits as exc:
            if offset == 0:
                first_error = exc
            continue
        total = sum(c.length_m for c in cuts)
        if best is None or total < best[0]:
            best = (total, turned, cuts)
    if best is None:
        assert first_error is not None
        raise first_error
    return best[1], best[2]
