"""Where an outline or launch sites come from: GeoJSON (text, a dict or a file) or any file GDAL
reads (``gis_in``), reprojected to lon/lat, one feature picked if asked."""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Any

from mission_planner.errors import InvalidGeometry
from mission_planner.geo.geojson_in import load_geojson, reprojected_to_lonlat, select_feature
from mission_planner.geo.gis_in import AREAS, GEOJSON_SUFFIXES, read_gis

__all__ = ["load_lonlat"]


def load_lonlat(
    source: str | FilePath | dict[str, Any],
    *,
    layer: str | None = None,
    feature: str | None = None,
    kinds: tuple[str, ...] = AREAS,
) -> dict[str, Any]:
    """``source`` as a lon/lat GeoJSON object: GeoJSON as it is (a ``crs`` member honoured),
    any other file through GDAL, keeping its features of ``kinds`` (``gis_in.AREAS`` or
    ``POINTS``); ``layer`` picks a GDAL layer, ``feature`` one feature by index or property
    value (:func:`~mission_planner.geo.geojson_in.select_feature`)."""
    if _is_gis_file(source):
        data = read_gis(source, layer=layer, kinds=kinds)  # type: ignore[arg-type]
    else:
        if layer is not None:
            raise InvalidGeometry(f"--layer {layer!r}: a GeoJSON file has no layers to pick")
        data = reprojected_to_lonlat(load_geojson(source))
    return data if feature is None else select_feature(data, feature)


def _is_gis_file(source: str | FilePath | dict[str, Any]) -> bool:
    """Whether GDAL reads ``source``: not GeoJSON by its suffix or, whatever its name, by its
    first character (a JSON object)."""
    if isinstance(source, dict):
        return False
    text = str(source)
    if text.lstrip().startswith("{"):
        return False
    path = FilePath(text)
    if path.suffix.lower() in GEOJSON_SUFFIXES:
        return False
    if path.is_file():
        with path.open("rb") as f:
            return not f.read(64).lstrip().startswith(b"{")
    return True
