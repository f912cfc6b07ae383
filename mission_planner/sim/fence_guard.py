"""The fence as the simulated vehicle enforces it: breach tests and the action on a breach.

``AC_PolyFence_loader::breached`` (libraries/AC_Fence): a position is a breach when it lies
outside any inclusion zone or inside any exclusion zone, polygons and circles alike. Rover
checks at 10 Hz (``Rover.cpp``, ``SCHED_TASK(fence_check, 10, ...)``) and on a new breach
does FENCE_ACTION (``Rover/fence.cpp``, ``Rover::fence_check``): 0 report only, 1 RTL else
Hold, 2 Hold, 3 SmartRTL else RTL else Hold, 4 SmartRTL else Hold, 5 disarm, 6 Loiter else
Hold. The simulator has no SmartRTL (it would retrace the path) nor Loiter: those fall back
as ArduPilot falls back when they are unavailable. RTL drives straight to the nearest rally
point, or home (``AP_Rally::calc_best_rally_or_home_location`` with RALLY_INCL_HOME 0).
The STATUSTEXT wording is the mock's own.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.mission.geofence import FenceZone, RallyPoint

__all__ = ["CHECK_PERIOD_S", "FenceGuard", "fence_action_name"]

ToXY = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

#: Rover's fence check runs at 10 Hz.
CHECK_PERIOD_S = 0.1
#: What each FENCE_ACTION becomes in the simulator (SmartRTL and Loiter are not simulated).
_ACTIONS = {0: "report", 1: "rtl", 2: "hold", 3: "rtl", 4: "hold", 5: "disarm", 6: "hold"}


def fence_action_name(action: int) -> str:
    """ "report", "rtl", "hold" or "disarm": what the simulator does for ``FENCE_ACTION``."""
    return _ACTIONS.get(int(action), "report")


@dataclass(frozen=True)
class FenceGuard:
    """The zones in the simulator's metres, and where RTL may go."""

    inclusions: tuple[BaseGeometry, ...]
    exclusions: tuple[BaseGeometry, ...]
    rally_xy: np.ndarray

    @classmethod
    def from_zones(
        cls, zones: Sequence[FenceZone], rally: Sequence[RallyPoint], to_xy: ToXY
    ) -> FenceGuard:
        shapes: dict[bool, list[BaseGeometry]] = {True: [], False: []}
        for zone in zones:
            if zone.center is not None:
                x, y = to_xy(np.array([zone.center[1]]), np.array([zone.center[0]]))
                shape: BaseGeometry = Point(float(x[0]), float(y[0])).buffer(zone.radius_m, 32)
            else:
                lat, lon = np.array(zone.vertices).T
                x, y = to_xy(lon, lat)
                shape = Polygon(np.column_stack([x, y]))
            shapely.prepare(shape)
            shapes[zone.inclusion].append(shape)
        if rally:
            lat, lon = np.array([(p.lat_deg, p.lon_deg) for p in rally]).T
            rx, ry = to_xy(lon, lat)
            rally_xy = np.column_stack([rx, ry])
        else:
            rally_xy = np.zeros((0, 2))
        return cls(tuple(shapes[True]), tuple(shapes[False]), rally_xy)

    def breach(self, x: float, y: float) -> str | None:
        """Which zone the position breaches ("inclusion k" / "exclusion k"), or None."""
        for k, shape in enumerate(self.inclusions):
            if not shapely.contains_xy(shape, x, y):
                return f"outside inclusion {k + 1}"
        for k, shape in enumerate(self.exclusions):
            if shapely.contains_xy(shape, x, y):
                return f"inside exclusion {k + 1}"
        return None

    def return_point(self, x: float, y: float, home: tuple[float, float]) -> tuple[float, float]:
        """Where RTL goes from here: the nearest rally point in a straight line, else home."""
        if not len(self.rally_xy):
            return home
        k = int(np.argmin(np.hypot(self.rally_xy[:, 0] - x, self.rally_xy[:, 1] - y)))
        return float(self.rally_xy[k, 0]), float(self.rally_xy[k, 1])

    def closest_approach_m(self, xy: np.ndarray) -> float:
        """The least distance from the track ``xy`` (n, 2) to any fence edge (metres)."""
        edges = shapely.union_all([s.boundary for s in (*self.inclusions, *self.exclusions)])
        if edges.is_empty or len(xy) == 0:
            return float("inf")
        return float(shapely.distance(shapely.multipoints(xy), edges))
