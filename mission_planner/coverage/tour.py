"""A solved tour turned into one continuous drivable path of straights and arcs."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mission_planner.coverage.dubins import dubins_lengths, dubins_path_batch
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.types import Pass, Path, Pose, Segment, Tour

__all__ = ["Transit", "leg_lengths", "tour_to_path", "tour_transit_m", "transit_legs"]


Transit = Callable[[Pose, Pose], tuple[Segment, ...]]
"""How the vehicle gets from one pose to the next: the shortest Dubins path unless told."""


def tour_to_path(
    tour: Tour, passes: list[Pass], turn_radius_m: float, transit: Transit | None = None
) -> Path:
    """Start -> (transit, coverage) per pass -> transit back to start (if the tour is closed).

    ``transit`` replaces the Dubins path between two poses (a boat's path around land).
    """
    legs = transit_legs(tour, passes)
    if transit is None:
        ways = dubins_path_batch([a for a, _ in legs], [b for _, b in legs], turn_radius_m)
    else:
        ways = [transit(a, b) for a, b in legs]
    segments: list[Segment] = []
    for k, step in enumerate(tour.steps):
        segments.extend(ways[k])
        segments.extend(passes[step.pass_index].segments(step.reverse))
    if len(ways) > len(tour.steps):
        segments.extend(ways[-1])
    return Path(tuple(segments))


def transit_legs(tour: Tour, passes: list[Pass]) -> list[tuple[Pose, Pose]]:
    """The two poses of every transit of the tour, in order: from the start into the first
    pass, from each pass into the next, and back to the start if the tour is closed."""
    start_xy = (tour.start.x_m, tour.start.y_m)
    legs: list[tuple[Pose, Pose]] = []
    here = None
    for step in tour.steps:
        p = passes[step.pass_index]
        entry = p.entry(step.reverse)
        legs.append((departure_pose(start_xy, entry) if here is None else here, entry))
        here = p.exit(step.reverse)
    if here is not None and tour.closed:
        legs.append((here, arrival_pose(here, start_xy)))
    return legs


def leg_lengths(legs: list[tuple[Pose, Pose]], turn_radius_m: float) -> np.ndarray:
    """Dubins length of every leg (vectorised)."""
    if not legs:
        return np.zeros(0)
    a = np.array([p.as_array() for p, _ in legs])
    b = np.array([q.as_array() for _, q in legs])
    return dubins_lengths(a, b, turn_radius_m)


def tour_transit_m(tour: Tour, passes: list[Pass], turn_radius_m: float) -> float:
    """The Dubins transit length of ``tour_to_path`` without building the path (vectorised):
    for comparing tours over the same or nearly the same passes."""
    return float(leg_lengths(transit_legs(tour, passes), turn_radius_m).sum())
