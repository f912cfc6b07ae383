"""A plane's keep-in fence: the whole path, turns and transits included, stays inside it.

The plane keeps the thesis model (it may fly over land), but an operator may be allowed to fly
only inside a given area. The fence is treated as a boat treats its water, with no margin:
transits the tour uses are priced lazily as paths inside the fence (:mod:`.boat.transits`),
and the finished path is checked sample by sample. Passes themselves are not moved: one that
leaves the fence means the fence cuts the lake, which is the user's to fix.
"""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.boat.transits import CHECK_SPACING_M
from mission_planner.boat.water import Water, make_water
from mission_planner.coverage.types import Pass, Path
from mission_planner.errors import InfeasiblePlan
from mission_planner.geo import Area, load_lonlat, parse_lonlat_polygons

__all__ = ["fenced_water", "load_fence"]


def load_fence(source: str | FilePath | dict[str, Any], area: Area) -> MultiPolygon:
    """The fence (GeoJSON or a GIS file, validated like a lake) in the lake's metres."""
    lonlat = parse_lonlat_polygons(load_lonlat(source))

    def project(xy: np.ndarray) -> np.ndarray:
        return np.column_stack(area.from_lonlat_xy(xy[:, 0], xy[:, 1]))

    metric = shapely.transform(lonlat, project)
    parts = [g for g in shapely.get_parts(metric) if isinstance(g, Polygon) and g.area > 0]
    return MultiPolygon(parts)


def fenced_water(
    fence: MultiPolygon,
    area: Area,
    passes: list[Pass],
    turn_radius_m: float,
    swath_width_m: float,
    start_xy: tuple[float, float],
) -> Water:
    """The fence as water to route in; refuses passes that leave it, naming the first."""
    inside = fence.buffer(1e-6)
    for p in passes:
        line = Path(p.segments(False)).sample(CHECK_SPACING_M)[0][:, :2]
        outside = ~shapely.contains_xy(inside, line[:, 0], line[:, 1])
        if outside.any():
            x, y = line[np.argmax(outside)]
            lon, lat = area.to_lonlat(np.array([x]), np.array([y]))
            raise InfeasiblePlan(
                f"--fence cuts the lake: pass {p.index} leaves it at {lon[0]:.6f},{lat[0]:.6f}; "
                "draw the fence around the whole lake"
            )
    return make_water(fence, 0.0, turn_radius_m, swath_width_m, start_xy)
