"""A mission's items, read back to metres, cover its vehicle's share of the passes (or it fails)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from shapely.geometry import box

from mission_planner.coverage.types import COVERAGE, TRANSIT, Arc, Pass, Path, Pose, Straight
from mission_planner.mission import MavCmd, Mission, build_mission, get_profile, split_mission
from mission_planner.mission.check import (
    MissionMissesShare,
    coverage_legs,
    fleet_share_coverage,
    mission_track_xy,
    share_coverage,
)
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()
SWATH = 16.0
PATH = lawnmower_path(10)
PASSES = [
    Pass(i, 0, (s.start.x_m, s.start.y_m), (s.end.x_m, s.end.y_m), SWATH)
    for i, s in enumerate(seg for seg in PATH.segments if seg.kind == COVERAGE)
]
LAKE = box(-20.0, 0.0, 440.0, 220.0)


def _mission(**kw) -> Mission:
    return build_mission(PATH, PROJ.to_lonlat, get_profile("boat"), home_lonlat=PROJ.origin, **kw)


def _without(mission: Mission, drop) -> Mission:
    """The mission with the items ``drop(index, item)`` picks removed, renumbered."""
    kept = [it for i, it in enumerate(mission.items) if i == 0 or not drop(i, it)]
    return dataclasses.replace(mission, items=tuple(it.with_seq(k) for k, it in enumerate(kept)))


def test_an_exact_mission_covers_its_share():
    m = _mission()
    track = mission_track_xy(m, PROJ.to_xy)
    assert np.hypot(*(track[0] - [0.0, 0.0])) < 0.02  # home first
    assert len(coverage_legs(track, PASSES)) == len(PASSES)
    cov = share_coverage([m], PASSES, LAKE, SWATH, PROJ.to_xy)
    assert cov.fraction >= 0.9999 and cov.coverage_legs == len(PASSES)
    assert cov.share_area_m2 > 0.9 * len(PASSES) * 400.0 * SWATH


def test_sorties_together_cover_the_share():
    sorties = split_mission(
        PATH, PROJ.to_lonlat, get_profile("boat"), home_lonlat=PROJ.origin, max_items=20
    )
    assert len(sorties) > 1
    cov = share_coverage(sorties, PASSES, LAKE, SWATH, PROJ.to_xy)
    assert cov.fraction >= 0.9999
    # one sortie alone does not
    assert share_coverage(sorties[:1], PASSES, LAKE, SWATH, PROJ.to_xy).fraction < 0.9


def test_a_mission_that_skips_a_pass_fails_naming_the_vehicle():
    m = _mission()
    waypoints = [i for i, it in enumerate(m.items) if it.command == MavCmd.NAV_WAYPOINT]
    # the 4th pass's two ends are waypoints; take its end away: that leg is gone
    end_of_fourth = _nearest(m, PASSES[3].b, waypoints)
    broken = _without(m, lambda i, _: i == end_of_fourth)
    cov = share_coverage([broken], PASSES, LAKE, SWATH, PROJ.to_xy)
    assert cov.coverage_legs == len(PASSES) - 1
    assert cov.fraction < 0.95
    with pytest.raises(MissionMissesShare, match="vehicle 2"):
        fleet_share_coverage([PASSES, PASSES], [[m], [broken]], LAKE, SWATH, PROJ.to_xy)


def test_a_moved_waypoint_is_not_a_coverage_leg():
    m = _mission()
    target = _nearest(m, PASSES[5].a, range(len(m.items)))
    item = m.items[target]
    moved = dataclasses.replace(item, x=item.x + 1e-5)  # about 1.1 m north
    items = m.items[:target] + (moved,) + m.items[target + 1 :]
    cov = share_coverage([dataclasses.replace(m, items=items)], PASSES, LAKE, SWATH, PROJ.to_xy)
    assert cov.coverage_legs == len(PASSES) - 1 and cov.fraction < 0.95


def _nearest(mission: Mission, xy, candidates) -> int:
    best, where = np.inf, -1
    for i in candidates:
        it = mission.items[i]
        (x,), (y,) = PROJ.to_xy([it.y], [it.x])
        d = float(np.hypot(x - xy[0], y - xy[1]))
        if d < best:
            best, where = d, i
    assert best < 0.05
    return where


def test_a_curved_pass_is_covered_to_within_the_arc_tolerance():
    # A shoreline pass: a quarter circle of radius 60 m driven as chords 0.3 m off the arc.
    arc = Arc(Pose(0.0, 0.0, 0.0), 60.0, 1, math.pi / 2, COVERAGE)
    curved = Pass(0, 0, (0.0, 0.0), (arc.end.x_m, arc.end.y_m), SWATH, route=(arc,))
    m = build_mission(Path((arc,)), PROJ.to_lonlat, get_profile("boat"), home_lonlat=PROJ.origin)
    lake = box(-50.0, -50.0, 120.0, 120.0)
    cov = share_coverage([m], [curved], lake, SWATH, PROJ.to_xy, slack_m=0.3)
    assert cov.coverage_legs > 3 and cov.fraction >= 0.999
    # without the slack the chords' shortfall on the outside of the curve shows
    assert share_coverage([m], [curved], lake, SWATH, PROJ.to_xy).fraction < cov.fraction


def test_passes_in_line_merged_into_one_leg_still_count_but_a_gap_between_does_not():
    start = Pose(0.0, 0.0, 0.0)
    first = Straight(start, 100.0, COVERAGE)
    second = Straight(first.end, 100.0, COVERAGE)
    a = Pass(0, 0, (0.0, 0.0), (100.0, 0.0), SWATH)
    b = Pass(1, 1, (100.0, 0.0), (200.0, 0.0), SWATH)
    lake = box(-50.0, -50.0, 400.0, 50.0)
    joined = build_mission(
        Path((first, second)), PROJ.to_lonlat, get_profile("boat"), home_lonlat=PROJ.origin
    )
    legs = coverage_legs(mission_track_xy(joined, PROJ.to_xy), [a, b])
    spans = [np.round(leg, 1).tolist() for leg in legs]
    assert [[0.0, 0.0], [200.0, 0.0]] in spans  # one leg: the builder merged the two passes
    assert share_coverage([joined], [a, b], lake, SWATH, PROJ.to_xy).fraction >= 0.9999
    gap = Straight(first.end, 50.0, TRANSIT)
    later = Straight(gap.end, 100.0, COVERAGE)
    c = Pass(1, 1, (150.0, 0.0), (250.0, 0.0), SWATH)
    apart = build_mission(
        Path((first, gap, later)), PROJ.to_lonlat, get_profile("boat"), home_lonlat=PROJ.origin
    )
    legs = coverage_legs(mission_track_xy(apart, PROJ.to_xy), [a, c])
    assert len(legs) == 2  # not the transit between them
