"""Trim, solve, trim again knowing the tour, solve again: the shortest tour at a coverage target.

Trimming before the solve cannot tell which pass ends the tour will join by U-turns, and
half of those cuts lengthen a turn by what they save in coverage (see :mod:`.trim`). So the
tour over the first trim's passes says which ends meet; the exact passes are trimmed again
with those U-turns in the score (same budget, same verification), the tour is carried over
to them, and the solver gets another try on them, starting from that tour (the native
solver's warm start: a short try, as the carried tour is nearly a local optimum already).
This repeats while the path gets shorter (at most ``MAX_TRIMS`` trims); every candidate
covers at least the target, verified.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from mission_planner.coverage.graph import WeightCache
from mission_planner.coverage.solve_tour import SolvedTour, solve_tour
from mission_planner.coverage.solvers import WARM_STARTS, ProgressCallback
from mission_planner.coverage.tour import tour_to_path, tour_transit_m
from mission_planner.coverage.trim import Trimmer, tour_turns
from mission_planner.coverage.types import Pass, Path, Tour, TourStep

__all__ = ["COLD_SOLVE_SHARE", "MAX_TRIMS", "WARM_SOLVE_SHARE", "TrimmedTour", "solve_trimmed"]

#: Share of the time limit each later solve gets when it starts from the carried tour: such a
#: solve converged within 0.1 s on the benchmark lakes, gaining 0-0.2 km, and gained nothing
#: more in 2 s (Monticello, Jocassee, Lake Murray ne10m at 50/15, Bodensee at 100/30). The first
#: solve gets the rest.
WARM_SOLVE_SHARE = 0.05
#: The same for a solver that cannot start from a given tour: each later solve starts afresh.
COLD_SOLVE_SHARE = 0.25
#: Shortest later solve (s), warm or not.
MIN_LATER_S = 0.05
#: Trims at most: the first, then tour-aware ones while each finds a shorter path. A third
#: trim saved 0 to 0.13 km (at most 0.02 %) on the five benchmark lakes, for 0.1-0.5 s of
#: trimming, verifying and re-solving: measured, not worth it.
MAX_TRIMS = 2


@dataclass(frozen=True)
class TrimmedTour:
    """The passes the winning tour drives, the solved tour over them and its path."""

    passes: list[Pass]
    solved: SolvedTour
    path: Path
    rounds: int  # the trim whose passes the tour drives: 1 the first, 2.. tour-aware ones


@dataclass(frozen=True)
class _Candidate:
    """A tour over one trim's passes (``kept``: their exact indices) and its total length."""

    passes: list[Pass]
    kept: list[int]
    solved: SolvedTour
    length_m: float
    rounds: int


def solve_trimmed(
    trimmer: Trimmer,
    start_xy: tuple[float, float],
    turn_radius_m: float,
    *,
    solver: str,
    graph: str,
    time_limit_s: float,
    seed: int,
    progress: ProgressCallback | None,
    dense_max_passes: int,
    closed: bool,
    iterations: int | None = None,
) -> TrimmedTour:
    """The shortest path found: a tour over the first trim, then, while one gets shorter, the
    best tour over each tour-aware trim (the last tour carried over, or a fresh solve)."""
    weights = WeightCache()  # a re-trim moves few pass ends: their weights are kept

    def solved_over(
        passes: list[Pass], kept: list[int], seconds: float, rounds: int, initial: _Candidate | None
    ) -> _Candidate:
        solved = solve_tour(
            passes,
            start_xy,
            turn_radius_m,
            solver=solver,
            graph=graph,
            time_limit_s=seconds,
            seed=seed,
            progress=progress,
            dense_max_passes=dense_max_passes,
            closed=closed,
            initial=None if initial is None else initial.solved.tour.steps,
            weights=weights,
            iterations=iterations,
        )
        return _Candidate(passes, kept, solved, _length(solved.tour, passes), rounds)

    def _length(tour: Tour, passes: list[Pass]) -> float:
        return sum(p.length_m for p in passes) + tour_transit_m(tour, passes, turn_radius_m)

    later_share = WARM_SOLVE_SHARE if solver in WARM_STARTS else COLD_SOLVE_SHARE
    first_s = max(time_limit_s * (1.0 - (MAX_TRIMS - 1) * later_share), 0.1)
    later_s = max(time_limit_s * later_share, MIN_LATER_S)
    best = solved_over(*trimmer.trim(), first_s, 1, None)
    seconds = best.solved.solve_time_s
    for rounds in range(2, MAX_TRIMS + 1):
        tour = best.solved.tour
        turns = tour_turns(tour, best.passes, best.kept, trimmer, turn_radius_m)
        if turns is None:
            break
        driven = {best.kept[s.pass_index] for s in tour.steps}
        dropped = [i for i in range(len(trimmer.passes)) if i not in driven]
        again, kept_again = trimmer.trim(turns, dropped)
        carried = _carried(best, again, kept_again)  # where a warm-starting solver begins
        candidate = solved_over(again, kept_again, later_s, rounds, carried)
        seconds += candidate.solved.solve_time_s
        if carried is not None:
            carried = dataclasses.replace(carried, length_m=_length(carried.solved.tour, again))
            if carried.length_m < candidate.length_m:
                candidate = dataclasses.replace(carried, rounds=rounds)
        if candidate.length_m >= best.length_m:
            break
        best = candidate
    path = tour_to_path(best.solved.tour, best.passes, turn_radius_m)
    tour = dataclasses.replace(best.solved.tour, transit_length_m=path.transit_length_m)
    solved = dataclasses.replace(best.solved, tour=tour, solve_time_s=seconds)
    return TrimmedTour(best.passes, solved, path, best.rounds)


def _carried(best: _Candidate, again: list[Pass], kept_again: list[int]) -> _Candidate | None:
    """The best tour driven over the passes trimmed again (None if it misses one of them: the
    back-off can keep a pass the tour dropped). Its length is left to the caller."""
    where = {k: n for n, k in enumerate(kept_again)}
    steps = tuple(
        TourStep(where[best.kept[s.pass_index]], s.reverse)
        for s in best.solved.tour.steps
        if best.kept[s.pass_index] in where
    )
    if len(steps) != len(again):
        return None
    tour = dataclasses.replace(best.solved.tour, steps=steps, status="feasible")
    return _Candidate(again, kept_again, dataclasses.replace(best.solved, tour=tour), 0.0, 0)
