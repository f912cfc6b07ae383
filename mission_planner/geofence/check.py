"""An independent check of a written fence against the missions it guards.

It reads only what goes to the autopilot: the fence zones in degrees and the mission items,
both brought back to the lake's metres; nothing of how the fence was drawn. A circle's radius
is taken in those metres (a UTM zone's scale is within 0.1 % of the ground's).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon

from mission_planner.mission.check import mission_track_xy
from mission_planner.mission.geofence import Geofence
from mission_planner.mission.types import Mission

__all__ = ["FenceCheck", "check_fence"]

FromLonLat = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class FenceCheck:
    """Whether every track keeps inside the inclusions and out of the exclusions, and the
    least distance from a track to any fence edge (metres)."""

    inside: bool
    clearance_m: float


def check_fence(
    fence: Geofence, missions: Sequence[Mission], from_lonlat: FromLonLat
) -> FenceCheck:
    shapes = []
    for zone in fence.zones:
        if zone.center is not None:
            x, y = from_lonlat(np.array([zone.center[1]]), np.array([zone.center[0]]))
            shape = Point(float(x[0]), float(y[0])).buffer(zone.radius_m, 64)
        else:
            lat, lon = np.array(zone.vertices).T
            x, y = from_lonlat(lon, lat)
            shape = Polygon(np.column_stack([x, y]))
        shapes.append((zone.inclusion, shape))
    lines = [LineString(t) for m in missions if len(t := mission_track_xy(m, from_lonlat)) >= 2]
    track = shapely.multilinestrings(lines)
    inside = all(
        shape.contains(track) if inclusion else not shape.intersects(track)
        for inclusion, shape in shapes
    )
    edges = shapely.union_all([shape.exterior for _, shape in shapes])
    return FenceCheck(inside, float(shapely.distance(track, edges)))
