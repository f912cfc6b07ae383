"""A solved tour turned into one continuous drivable path of straights and arcs."""

from __future__ import annotations

from collections.abc import Callable

from mission_planner.coverage.dubins import dubins_path
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.types import Pass, Path, Pose, Segment, Tour

__all__ = ["Transit", "tour_to_path"]


Transit = Callable[[Pose, Pose], tuple[Segment, ...]]
"""How the vehicle gets from one pose to the next: the shortest Dubins path unless told."""


def tour_to_path(
    tour: Tour, passes: list[Pass], turn_radius_m: float, transit: Transit | None = None
) -> Path:
    """Start -> (transit, coverage) per pass -> transit back to start.

    ``transit`` replaces the Dubins path between two poses (a boat's path around land).
    """
    if transit is None:

        def transit(a: Pose, b: Pose) -> tuple[Segment, ...]:
            return dubins_path(a, b, turn_radius_m)

    start_xy = (tour.start.x_m, tour.start.y_m)
    segments: list[Segment] = []
    here = None
    for step in tour.steps:
        p = passes[step.pass_index]
        entry = p.entry(step.reverse)
        source = departure_pose(start_xy, entry) if here is None else here
        segments.extend(transit(source, entry))
        segments.extend(p.segments(step.reverse))
        here = p.exit(step.reverse)
    if here is not None:
        segments.extend(transit(here, arrival_pose(here, start_xy)))
    return Path(tuple(segments))
