"""Sorties: each from and back to the launch point, within the item limit and the length limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.mission import PROFILES, MavCmd, build_mission, get_profile, split_mission
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()


def _xy(items):
    x, y = PROJ.to_xy([it.y for it in items], [it.x for it in items])
    return np.column_stack([x, y])


def _waypoints(mission, *, approach: bool = True):
    """NAV_WAYPOINTs after home; without a plane's landing approach if ``approach`` is False."""
    items = list(mission.items[1:])
    if not approach:
        starts = [i for i, it in enumerate(items) if it.command == MavCmd.DO_LAND_START]
        items = items[: starts[0]] if starts else items
    return [it for it in items if it.command == MavCmd.NAV_WAYPOINT]


def _flown_length(mission) -> float:
    """Home -> every waypoint -> home, in metres (the end action flies straight home)."""
    pts = np.vstack([[0.0, 0.0], _xy(_waypoints(mission)), [0.0, 0.0]])
    return float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))


@pytest.mark.parametrize("vehicle", ["boat", "plane"])
def test_split_by_items_keeps_every_sortie_within_the_limit_and_covers_everything(vehicle):
    prof = get_profile(vehicle)
    path = lawnmower_path(24)
    whole = build_mission(
        path, PROJ.to_lonlat, prof, home_lonlat=PROJ.origin, camera_trigger_m=10.0, max_items=5000
    )
    sorties = split_mission(
        path, PROJ.to_lonlat, prof, home_lonlat=PROJ.origin, camera_trigger_m=10.0, max_items=120
    )
    assert len(sorties) > 1
    for s in sorties:
        assert len(s.items) <= 120
        assert (s.items[0].x, s.items[0].y) == (PROJ.lat0, PROJ.lon0)  # item 0: launch point
        last = s.items[-1].command
        assert last == (MavCmd.NAV_RETURN_TO_LAUNCH if vehicle == "boat" else MavCmd.NAV_LAND)
        if vehicle == "plane":
            assert s.items[1].command == MavCmd.NAV_TAKEOFF
        triggers = [it.param1 for it in s.items if it.command == MavCmd.DO_SET_CAM_TRIGG_DIST]
        assert triggers[::2] == [10.0] * (len(triggers) // 2) and triggers[1::2] == [0.0] * (
            len(triggers) // 2
        )
        assert len(triggers) % 2 == 0  # every sortie switches the camera off before going home
    # Every waypoint of the unsplit mission is flown by some sortie.
    flown = np.vstack([_xy(_waypoints(s, approach=False)) for s in sorties])
    for p in _xy(_waypoints(whole, approach=False)):
        assert np.min(np.hypot(*(flown - p).T)) < 1e-6


def test_split_by_length_respects_max_length():
    path = lawnmower_path(8)
    sorties = split_mission(
        path, PROJ.to_lonlat, PROFILES["plane"], home_lonlat=PROJ.origin, max_length_m=2500.0
    )
    assert len(sorties) > 1
    for s in sorties:
        assert _flown_length(s) <= 2500.0 + 1.0  # metres; 1 m for the 1e-7 degree grid


def test_a_routed_transit_is_flown_out_and_back():
    """A caller that knows the water passes a router; its detour becomes transit waypoints."""
    detour = np.array([-40.0, 60.0])
    calls = []

    def via_detour(a, b):
        calls.append((a.copy(), b.copy()))
        return np.array([a, detour, b])

    path = lawnmower_path(20)
    sorties = split_mission(
        path,
        PROJ.to_lonlat,
        PROFILES["boat"],
        home_lonlat=PROJ.origin,
        max_items=100,
        transit=via_detour,
    )
    assert len(sorties) > 1 and calls
    for k, s in enumerate(sorties):
        xy = _xy(_waypoints(s))
        near_detour = np.hypot(*(xy - detour).T) < 0.05
        expected = (k > 0) + (k < len(sorties) - 1)  # out (not the first), back (not the last)
        assert int(np.sum(near_detour)) == expected
        assert len(s.items) <= 100
    with pytest.raises(InvalidOption, match="polyline"):
        split_mission(
            path,
            PROJ.to_lonlat,
            PROFILES["boat"],
            home_lonlat=PROJ.origin,
            max_items=100,
            transit=lambda a, b: np.zeros(3),
        )


@pytest.mark.parametrize("vehicle", ["boat", "plane"])
def test_a_path_that_fits_comes_back_whole(vehicle):
    path = lawnmower_path(2)
    prof = get_profile(vehicle)
    (only,) = split_mission(path, PROJ.to_lonlat, prof, home_lonlat=PROJ.origin)
    assert only.items == build_mission(path, PROJ.to_lonlat, prof, home_lonlat=PROJ.origin).items


def test_impossible_limits_are_refused_with_the_reason():
    path = lawnmower_path(3)
    with pytest.raises(InfeasiblePlan, match="--max-length"):
        split_mission(
            path, PROJ.to_lonlat, PROFILES["plane"], home_lonlat=PROJ.origin, max_length_m=50.0
        )
    with pytest.raises(InfeasiblePlan, match="--max-items"):
        split_mission(path, PROJ.to_lonlat, PROFILES["plane"], home_lonlat=PROJ.origin, max_items=5)
    assert math.isfinite(
        _flown_length(
            build_mission(path, PROJ.to_lonlat, PROFILES["boat"], home_lonlat=PROJ.origin)
        )
    )


def test_a_path_of_more_waypoints_than_mavlink_numbers_still_splits():
    """A whole reservoir's path can have more than 65,536 waypoints: the split must not build
    it as one mission first (a MissionItem's seq is 0..65535; it raised ValueError)."""
    prof = get_profile("boat")
    path = lawnmower_path(9500, length_m=20.0)
    sorties = split_mission(path, PROJ.to_lonlat, prof, home_lonlat=PROJ.origin, max_items=655)
    assert sum(len(_waypoints(s)) for s in sorties) > 65536
    assert all(len(s.items) <= 655 for s in sorties)
