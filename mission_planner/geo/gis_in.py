"""Lake outlines and launch sites from GIS files: Shapefile (a folder or a .zip), GeoPackage,
KML/KMZ and FlatGeobuf, read through GDAL (pyogrio), reprojected to lon/lat.

The result is a GeoJSON FeatureCollection in lon/lat, so the outline goes through the same
validation as a GeoJSON file (``geojson_in``), with errors naming the feature, ring and vertex.
GDAL is an optional extra (``pip install 'mission-planner[gis]'``, about 100 MB): plain GeoJSON
never imports it. pyogrio over fiona: it reads a layer in one call into WKB arrays that shapely
takes as they are, and needs no geopandas.
"""

from __future__ import annotations

import json
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely
from pyproj import CRS, Transformer

from mission_planner.errors import InvalidGeometry

__all__ = ["AREAS", "GEOJSON_SUFFIXES", "POINTS", "read_gis"]

#: Suffixes read as GeoJSON text without GDAL; any other file goes through GDAL.
GEOJSON_SUFFIXES = (".geojson", ".json")
#: The geometry kinds of a lake outline, and of launch sites.
AREAS = ("Polygon", "MultiPolygon")
POINTS = ("Point", "MultiPoint")


def read_gis(
    path: str | FilePath, *, layer: str | None = None, kinds: tuple[str, ...] = AREAS
) -> dict[str, Any]:
    """Every feature of ``path`` whose geometry is one of ``kinds`` (of ``layer`` only, if
    given; else of every layer) as a lon/lat GeoJSON FeatureCollection, properties kept
    (``--feature`` matches them).

    Other features (the pins and tracks beside a lake drawn in Google Earth) are left out; a
    file with none left says so.
    """
    pyogrio = _pyogrio(path)
    source = FilePath(path)
    if not source.exists():
        raise InvalidGeometry(f"{source}: no such file")
    try:
        layers = [str(name) for name, _kind in pyogrio.list_layers(str(source))]
    except Exception as exc:  # GDAL's DataSourceError, with its own reason
        raise InvalidGeometry(f"{source}: GDAL cannot read it: {_first_line(exc)}") from None
    if layer is not None:
        if layer not in layers:
            raise InvalidGeometry(
                f"{source}: no layer {layer!r}; its layers are {', '.join(map(repr, layers))}"
            )
        layers = [layer]
    features: list[dict[str, Any]] = []
    for name in layers:
        features += _layer_features(pyogrio, source, name, kinds)
    if not features:
        wanted = "polygon (a lake outline must be an area)" if kinds == AREAS else "point"
        raise InvalidGeometry(f"{source}: holds no {wanted}")
    return {"type": "FeatureCollection", "features": features}


def _layer_features(
    pyogrio: Any, source: FilePath, layer: str, kinds: tuple[str, ...]
) -> list[dict[str, Any]]:
    where = f"{source} layer {layer!r}"
    try:
        meta, _fids, geometries, values = pyogrio.raw.read(str(source), layer=layer, force_2d=True)
    except Exception as exc:
        raise InvalidGeometry(f"{where}: GDAL cannot read it: {_first_line(exc)}") from None
    if len(geometries) == 0:
        return []
    if meta.get("crs") is None:
        raise InvalidGeometry(
            f"{where}: no coordinate reference system (a Shapefile keeps it in its .prj file)"
        )
    to_lonlat = _to_lonlat(CRS.from_user_input(meta["crs"]))
    fields = [str(f) for f in meta["fields"]]
    out = []
    for i, wkb in enumerate(geometries):
        if wkb is None:
            continue
        geometry = shapely.from_wkb(wkb)
        if geometry.geom_type not in kinds:
            continue
        if to_lonlat is not None:
            geometry = shapely.transform(
                geometry, lambda xy: np.column_stack(to_lonlat.transform(xy[:, 0], xy[:, 1]))
            )
        properties = {f: _plain(column[i]) for f, column in zip(fields, values, strict=True)}
        properties["layer"] = layer
        out.append(
            {
                "type": "Feature",
                "properties": properties,
                "geometry": json.loads(shapely.to_geojson(geometry)),
            }
        )
    return out


def _to_lonlat(crs: CRS) -> Transformer | None:
    """The transform to lon/lat, or None where the data is lon/lat on WGS84 already."""
    if crs.to_epsg() == 4326:
        return None
    return Transformer.from_crs(crs, CRS.from_epsg(4326), always_xy=True)


def _plain(value: Any) -> Any:
    """A field's value as JSON takes it (numpy scalars to Python, dates to text)."""
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return str(value)


def _pyogrio(path: str | FilePath) -> Any:
    try:
        import pyogrio
    except ImportError:
        suffix = FilePath(path).suffix or "this kind of"
        raise InvalidGeometry(
            f"{path}: reading {suffix} files needs GDAL: pip install 'mission-planner[gis]' "
            "(or give the outline as GeoJSON)"
        ) from None
    return pyogrio


def _first_line(exc: Exception) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
