"""A local equirectangular frame: metres about a lon/lat origin, exact enough over a few km.

The mock autopilot flies in it (it has no lake, so no UTM zone), and tests measure item
positions in it without the planner's projection machinery.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LocalProjection"]

_R = 6_371_008.8


@dataclass(frozen=True)
class LocalProjection:
    """Equirectangular metres <-> degrees about (lon0, lat0): exact enough over a few km."""

    lon0: float = 10.0
    lat0: float = 45.0

    def to_lonlat(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Metres east/north of the origin to lon/lat degrees (arrays in, arrays out)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        lat = self.lat0 + np.degrees(y / _R)
        lon = self.lon0 + np.degrees(x / (_R * math.cos(math.radians(self.lat0))))
        return lon, lat

    def to_xy(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inverse of :meth:`to_lonlat`."""
        lon = np.asarray(lon, dtype=float)
        lat = np.asarray(lat, dtype=float)
        y = np.radians(lat - self.lat0) * _R
        x = np.radians(lon - self.lon0) * _R * math.cos(math.radians(self.lat0))
        return x, y

    @property
    def origin(self) -> tuple[float, float]:
        """(lon, lat) of the origin: the launch point of :func:`lawnmower_path`."""
        return (self.lon0, self.lat0)
