"""Synthetic survey paths and a local projection, for mission and link tests and benchmarks.

``lawnmower_path`` is a closed boustrophedon tour in metres (straight passes joined by Dubins
half-turns, transits out and back to the start); ``LocalProjection`` maps metres around a
lon/lat origin to degrees and back, so a test can measure item positions in metres without the
planner's UTM machinery.
"""

from __future__ import annotations

import math

from mission_planner.coverage.types import COVERAGE, TRANSIT, Arc, Path, Pose, Segment, Straight
from mission_planner.sim.local_frame import LocalProjection  # re-exported for the tests

__all__ = ["LocalProjection", "lawnmower_path"]

_R = 6_371_008.8


def lawnmower_path(
    passes: int,
    length_m: float = 400.0,
    spacing_m: float = 16.0,
    turn_radius_m: float = 8.0,
    *,
    lead_in_m: float = 30.0,
    closed: bool = True,
) -> Path:
    """A boustrophedon tour starting at (0, 0): transit north, passes east/west, and home.

    Passes are ``spacing_m`` apart (twice the turn radius makes each turn a half circle); the
    tour returns to (0, 0) along straights and quarter turns when ``closed``.
    """
    if spacing_m != 2 * turn_radius_m:
        raise ValueError("this generator joins passes with half circles: spacing = 2 * radius")
    r = turn_radius_m
    segs: list[Segment] = []
    p = Pose(0.0, 0.0, math.pi / 2)

    def add(seg: Segment) -> None:
        nonlocal p
        segs.append(seg)
        p = seg.end

    add(Straight(p, lead_in_m, TRANSIT))
    add(Arc(p, r, -1, math.pi / 2, TRANSIT))  # now heading east at (r, lead_in + r)
    for i in range(passes):
        add(Straight(p, length_m, COVERAGE))
        if i < passes - 1:
            add(Arc(p, r, 1 if i % 2 == 0 else -1, math.pi, TRANSIT))
    if closed:
        # Back to (0, 0) heading south: turn to face south, drive, quarter turn west, drive.
        heading_east = math.cos(p.heading_rad) > 0
        add(Arc(p, r, -1 if heading_east else 1, math.pi / 2, TRANSIT))  # facing south
        if heading_east:
            # Facing south at the east end; go down, then west along y = r, then south home.
            add(Straight(p, max(0.0, p.y_m - 2 * r), TRANSIT))
            add(Arc(p, r, -1, math.pi / 2, TRANSIT))  # facing west
            add(Straight(p, max(0.0, p.x_m - r), TRANSIT))
            add(Arc(p, r, 1, math.pi / 2, TRANSIT))  # facing south
        else:
            add(Straight(p, max(0.0, p.y_m), TRANSIT))
        if abs(p.y_m) > 1e-6:
            add(Straight(p, abs(p.y_m), TRANSIT))
    return Path(tuple(segs))
