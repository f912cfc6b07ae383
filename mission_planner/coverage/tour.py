"""A solved tour turned into one continuous drivable path of straights and arcs."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mission_planner.coverage.dubins import dubins_lengths, dubins_path_batch
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.types import Pass, Path, Pose, Segment, Tour

__all__ = ["Transit", "tour_to_path", "tour_transit_m"]


Transit = Callable[[Pose, Pose], tuple[Segment, ...]]
"""How the vehicle gets from one pose to the next: the shortest Dubins path unless told."""


def tour_to_path(
    tour: Tour, passes: list[Pass], turn_radius_m: float, transit: Transit | None = None
) -> Path:
    """Start -> (transit, coverage) per pass -> transit back to start (if the tour is closed).

    ``transit`` replaces the Dubins path between two poses (a boat's path around land).
    """
    start_xy = (tour.start.x_m, tour.start.y_m)
    legs: list[tuple[Pose, Pose]] = []  # every transit's two poses, in order
    here = None
    for step in tour.steps:
        p = passes[step.pass_index]
        entry = p.entry(step.reverse)
        legs.append((departure_pose(start_xy, entry) if here is None else here, entry))
        here = p.exit(step.reverse)
    if here is not None and tour.closed:
        legs.append((here, arrival_pose(here, start_xy)))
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


def tour_transit_m(tour: Tour, passes: list[Pass], turn_radius_m: float) -> float:
    """The Dubins transit length of ``tour_to_path`` without building the path (vectorised):
    for comparing tours over the same or nearly the same passes."""
    if not tour.steps:
        return 0.0
    entries = np.array([passes[s.pass_index].entry(s.reverse).as_array() for s in tour.steps])
    exits = np.array([passes[s.pass_index].exit(s.reverse).as_array() for s in tour.steps])
    start_xy = (tour.start.x_m, tour.start.y_m)
    sources = np.vstack([departure_pose(start_xy, Pose(*entries[0])).as_array(), exits[:-1]])
    total = float(dubins_lengths(sources, entries, turn_radius_m).sum())
    if tour.closed:
        home = arrival_pose(Pose(*exits[-1]), start_xy).as_array()
        total += float(dubins_lengths(exits[-1:], home[None, :], turn_radius_m)[0])
    return total
