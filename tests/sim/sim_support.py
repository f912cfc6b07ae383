"""Shared by the as-flown tests: sample-lake missions planned once, a rectangle lake, timers."""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import numpy as np

from mission_planner.coverage.verify import path_lines
from mission_planner.link import ProtocolTiming
from mission_planner.mission import Mission, build_mission, get_profile, write_mission_file
from mission_planner.sim.mock_autopilot import MockTiming
from mission_planner.testing.survey import LocalProjection, lawnmower_path
from tests.conftest import GEODATA

SAMPLE = GEODATA / "sample_lake.geojson"
PROJ = LocalProjection()
FAST_MOCK = MockTiming(rerequest_s=0.02, upload_timeout_s=3.0, heartbeat_s=0.1)
FAST_GCS = ProtocolTiming(
    heartbeat_timeout_s=3.0, retry_s=0.3, item_retry_s=0.05, idle_timeout_s=2.0
)


@functools.cache
def sample_plan(turn_radius_m: float) -> Any:
    """The sample lake at a 60 m swath (planned once per test session)."""
    from mission_planner.planner import plan

    return plan(
        str(SAMPLE),
        swath_width=60,
        turn_radius=turn_radius_m,
        iterations=300,
        seed=0,
        vehicle="plane",
    )


def launch_lonlat(result: Any) -> tuple[float, float]:
    start = result.tours[0].start
    lon, lat = result.area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
    return float(lon[0]), float(lat[0])


@functools.cache
def sample_boat_mission() -> Mission:
    """The sample lake's boat mission, passes marked, a 4 m/s boat with a 25 m turn."""
    result = sample_plan(25.0)
    profile = get_profile("boat", turn_radius_m=25.0, speed_m_s=4.0)
    return build_mission(
        result.path,
        result.area.to_lonlat,
        profile,
        home_lonlat=launch_lonlat(result),
        arc_tolerance_m=1.0,
        pass_markers=True,
    )


def rectangle_lake(path: Path, margin_m: float = 60.0) -> Path:
    """A rectangular lake around :func:`lawnmower_path` (6 passes), ``margin_m`` beyond it."""
    x0, y0, x1, y1 = path_lines(lawnmower_path(6), None).bounds
    x0, y0, x1, y1 = x0 - margin_m, y0 - margin_m, x1 + margin_m, y1 + margin_m
    xs = np.array([x0, x1, x1, x0, x0])
    ys = np.array([y0, y0, y1, y1, y0])
    lon, lat = PROJ.to_lonlat(xs, ys)
    ring = np.column_stack([lon, lat]).round(8).tolist()
    doc = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }
        ],
    }
    path.write_text(json.dumps(doc))
    return path


def lawnmower_mission(vehicle: str = "boat", **kw: Any) -> Mission:
    """Six 400 m passes 16 m apart around the local origin, passes marked."""
    profile = get_profile(vehicle, **kw) if kw else get_profile(vehicle)
    return build_mission(
        lawnmower_path(6),
        PROJ.to_lonlat,
        profile,
        home_lonlat=PROJ.origin,
        pass_markers=True,
    )


def plane_survey_files(folder: Path) -> tuple[Path, Path, float]:
    """A plane survey of ten 1500 m passes 120 m apart (heading east and west) written as
    ``mission.plan`` with a rectangular ``lake.geojson`` around it; and the swath width."""
    path = lawnmower_path(10, length_m=1500.0, spacing_m=120.0, turn_radius_m=60.0)
    mission = build_mission(
        path,
        PROJ.to_lonlat,
        get_profile("plane", turn_radius_m=60.0),
        home_lonlat=PROJ.origin,
        pass_markers=True,
        max_items=1312,
    )
    x0, y0, x1, y1 = path_lines(path).bounds
    xs = np.array([x0, x1, x1, x0, x0])
    ys = np.array([y0 - 60, y0 - 60, y1 + 60, y1 + 60, y0 - 60])
    lon, lat = PROJ.to_lonlat(xs, ys)
    ring = np.column_stack([lon, lat]).round(8).tolist()
    lake = folder / "lake.geojson"
    lake.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    plan = write_mission_file(mission, folder / "mission.plan")
    return plan, lake, 120.0
