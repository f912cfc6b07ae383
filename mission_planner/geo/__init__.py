"""geo: outlines in (GeoJSON, or GIS files through GDAL), validation, and the UTM frame every
later stage works in."""

from mission_planner.geo.area import Area, load_area, utm_epsg_for
from mission_planner.geo.geojson_in import load_geojson, parse_lonlat_points, parse_lonlat_polygons
from mission_planner.geo.sources import load_lonlat

__all__ = [
    "Area",
    "load_area",
    "load_geojson",
    "load_lonlat",
    "parse_lonlat_points",
    "parse_lonlat_polygons",
    "utm_epsg_for",
]
