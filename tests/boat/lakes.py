"""Synthetic lakes drawn in metres and placed near Columbia SC, for boat tests."""

from __future__ import annotations

import json
import math

import shapely
import shapely.geometry
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.geo import Area

LON0, LAT0 = -81.2, 34.05


def lonlat_from_metres(polygon: Polygon | MultiPolygon) -> MultiPolygon:
    """The polygon (metres east/north of a point near Columbia SC) in lon/lat degrees."""
    k_lon = 111_320.0 * math.cos(math.radians(LAT0))

    def to_lonlat(xy):
        return [(LON0 + x / k_lon, LAT0 + y / 110_574.0) for x, y in xy]

    return MultiPolygon(
        [
            Polygon(to_lonlat(p.exterior.coords), [to_lonlat(r.coords) for r in p.interiors])
            for p in shapely.get_parts(polygon)
        ]
    )


def area_from_metres(polygon: Polygon | MultiPolygon) -> Area:
    """The polygon (metres east/north of a point near Columbia SC) as a projected Area."""
    return Area.from_lonlat(lonlat_from_metres(polygon))


def geojson_from_metres(polygon: Polygon | MultiPolygon) -> dict:
    """The polygon (metres, as above) as a lon/lat GeoJSON geometry."""
    return json.loads(json.dumps(shapely.geometry.mapping(lonlat_from_metres(polygon))))
