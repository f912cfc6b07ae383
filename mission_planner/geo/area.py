"""The Area: a lake in metres of its own UTM zone, remembering how to map back to lon/lat."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely
from pyproj import CRS, Transformer
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.geo.geojson_in import parse_lonlat_polygons
from mission_planner.geo.sources import load_lonlat

__all__ = ["Area", "load_area", "utm_epsg_for"]


def utm_epsg_for(lon: float, lat: float) -> int:
    """EPSG code of the WGS84 UTM zone holding (lon, lat): 326zz north, 327zz south.

    The zones are EPSG's plain 6-degree bands (as pyproj's database gives them, without the
    Norway and Svalbard exceptions of the military grid); a point on a band edge gets the
    western zone. Arithmetic: pyproj's database query took 60 ms. The zone is chosen once
    from the lake's centroid, so a lake straddling a zone border is still planned in one
    frame (UTM stays accurate a few degrees past its zone edge).
    """
    zone = min(max(math.ceil((lon + 180.0) / 6.0), 1), 60)
    return (32700 if lat < 0 else 32600) + zone


@dataclass(frozen=True)
class Area:
    """A lake (or several) as a MultiPolygon in metres, with its CRS and the lon/lat original."""

    polygon: MultiPolygon
    epsg: int
    lonlat: MultiPolygon = field(repr=False)
    _to_lonlat: Transformer = field(repr=False, compare=False)
    _from_lonlat: Transformer = field(repr=False, compare=False)

    @classmethod
    def from_lonlat(cls, lonlat: MultiPolygon, epsg: int | None = None) -> Area:
        """Project a lon/lat MultiPolygon to the UTM zone of its centroid (or ``epsg``)."""
        if epsg is None:
            c = lonlat.centroid
            epsg = utm_epsg_for(c.x, c.y)
        crs = CRS.from_epsg(epsg)
        forward = Transformer.from_crs(CRS.from_epsg(4326), crs, always_xy=True)
        back = Transformer.from_crs(crs, CRS.from_epsg(4326), always_xy=True)
        metric = shapely.transform(lonlat, lambda xy: np.column_stack(forward.transform(*xy.T)))
        return cls(MultiPolygon(list(metric.geoms)), epsg, lonlat, back, forward)

    @property
    def crs(self) -> CRS:
        return CRS.from_epsg(self.epsg)

    @property
    def area_m2(self) -> float:
        return float(self.polygon.area)

    def to_lonlat(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Metres of this area's CRS to lon/lat degrees (arrays in, arrays out)."""
        lon, lat = self._to_lonlat.transform(np.asarray(x, float), np.asarray(y, float))
        return np.asarray(lon), np.asarray(lat)

    def from_lonlat_xy(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lon/lat degrees to metres of this area's CRS."""
        x, y = self._from_lonlat.transform(np.asarray(lon, float), np.asarray(lat, float))
        return np.asarray(x), np.asarray(y)

    def geometry_to_lonlat(self, geometry: BaseGeometry) -> BaseGeometry:
        """Any shapely geometry in metres mapped to lon/lat."""
        return shapely.transform(
            geometry, lambda xy: np.column_stack(self.to_lonlat(xy[:, 0], xy[:, 1]))
        )

    def simplified(self, tolerance_m: float) -> MultiPolygon:
        """A coarser outline that still contains the original (for decomposing, not for checks).

        Shoreline detail finer than the swath footprint cannot change coverage, but the planner's
        cost grows with vertices. Simplifying moves the boundary by at most ``tolerance_m``, so
        growing the result by that much (mitred, to add no vertices) keeps every original point
        inside; coverage is then always verified against the original outline.
        """
        if tolerance_m <= 0:
            return self.polygon
        coarse = shapely.simplify(self.polygon, tolerance_m, preserve_topology=True)
        grown = shapely.buffer(coarse, tolerance_m, join_style="mitre", mitre_limit=2.0)
        return _as_multipolygon(grown)


def load_area(
    source: str | FilePath | dict[str, Any],
    *,
    layer: str | None = None,
    feature: str | None = None,
) -> Area:
    """Read, validate and project a lake outline: a GeoJSON file, text or dict, or any GIS file
    GDAL reads (``layer`` and ``feature`` pick one water body, see ``geo.sources``)."""
    return Area.from_lonlat(
        parse_lonlat_polygons(load_lonlat(source, layer=layer, feature=feature))
    )


def _as_multipolygon(geometry: BaseGeometry) -> MultiPolygon:
    if isinstance(geometry, Polygon):
        return MultiPolygon([geometry])
    return MultiPolygon([g for g in geometry.geoms if isinstance(g, Polygon) and g.area > 0])
