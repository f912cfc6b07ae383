"""The mission options the ``plan`` command gets from ``cli_link``, and what they produce."""

from __future__ import annotations

import argparse

import pytest

from mission_planner.cli_link import add_mission_options, mission_options
from mission_planner.errors import InvalidOption, TooManyItems
from mission_planner.mission import MavCmd
from mission_planner.missions import vehicle_missions
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    p.add_argument("--turn-radius", type=float)  # owned by plan; must not clash
    p.add_argument("--speed", type=float, default=None)
    add_mission_options(p)
    return p


def test_options_build_one_mission_or_sorties():
    path = lawnmower_path(30)
    args = _parser().parse_args(
        ["--vehicle", "boat", "--camera-trigger", "10", "--max-items", "150"]
    )
    with pytest.raises(TooManyItems, match="--split"):
        vehicle_missions(path, PROJ.to_lonlat, PROJ.origin, mission_options(args))
    args = _parser().parse_args(["--camera-trigger", "10", "--max-items", "150", "--split"])
    sorties = vehicle_missions(path, PROJ.to_lonlat, PROJ.origin, mission_options(args))
    assert len(sorties) > 1 and all(len(m.items) <= 150 for m in sorties)
    assert sum(it.command == MavCmd.DO_SET_CAM_TRIGG_DIST for m in sorties for it in m.items) >= 60


def test_plane_options_reach_the_items():
    args = _parser().parse_args(
        [
            "--vehicle",
            "plane",
            "--altitude",
            "80",
            "--speed",
            "22",
            "--end",
            "rtl",
            "--turn-radius",
            "60",
        ]
    )
    (m,) = vehicle_missions(lawnmower_path(2), PROJ.to_lonlat, PROJ.origin, mission_options(args))
    assert m.items[1].command == MavCmd.NAV_TAKEOFF and m.items[1].z == 80.0
    assert m.items[2].param2 == 22.0 and m.items[-1].command == MavCmd.NAV_RETURN_TO_LAUNCH
    bad = _parser().parse_args(["--vehicle", "boat", "--end", "land"])
    with pytest.raises(InvalidOption, match="end action 'land'"):
        vehicle_missions(lawnmower_path(1), PROJ.to_lonlat, PROJ.origin, mission_options(bad))
