"""A solved tour turned into one continuous drivable path of straights and arcs."""

from __future__ import annotations

from mission_planner.coverage.dubins import dubins_path
from mission_planner.coverage.graph import arrival_pose, departure_pose
from mission_planner.coverage.types import COVERAGE, Pass, Path, Segment, Straight, Tour

__all__ = ["tour_to_path"]


def tour_to_path(tour: Tour, passes: list[Pass], turn_radius_m: float) -> Path:
    """Start -> (Dubins transit, coverage straight) per pass -> Dubins transit back to start."""
    start_xy = (tour.start.x_m, tour.start.y_m)
    segments: list[Segment] = []
    here = None
    for step in tour.steps:
        p = passes[step.pass_index]
        entry = p.entry(step.reverse)
        source = departure_pose(start_xy, entry) if here is None else here
        segments.extend(dubins_path(source, entry, turn_radius_m))
        segments.append(Straight(entry, p.length_m, COVERAGE))
        here = p.exit(step.reverse)
    if here is not None:
        segments.extend(dubins_path(here, arrival_pose(here, start_xy), turn_radius_m))
    return Path(tuple(segments))
