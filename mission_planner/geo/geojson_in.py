"""Read a lake outline from GeoJSON and validate it, with errors that say what and where."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path as FilePath
from typing import Any

import shapely
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.errors import InvalidGeometry

__all__ = [
    "load_geojson",
    "parse_lonlat_points",
    "parse_lonlat_polygons",
    "reprojected_to_lonlat",
    "select_feature",
]

_POLYGON_TYPES = ("Polygon", "MultiPolygon")


def load_geojson(source: str | FilePath | dict[str, Any]) -> dict[str, Any]:
    """The GeoJSON object from a file path, a JSON string or an already parsed dict."""
    if isinstance(source, dict):
        return source
    text_source = str(source)
    if text_source.lstrip().startswith("{"):
        text, where = text_source, "GeoJSON text"
    else:
        path = FilePath(source)
        if not path.is_file():
            raise InvalidGeometry(f"{path}: no such file")
        text, where = path.read_text(encoding="utf-8"), str(path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InvalidGeometry(
            f"{where}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
        ) from None
    if not isinstance(data, dict):
        raise InvalidGeometry(f"{where}: expected a GeoJSON object, got {type(data).__name__}")
    return data


def reprojected_to_lonlat(data: dict[str, Any]) -> dict[str, Any]:
    """``data`` in lon/lat: as it is without a ``crs`` member (RFC 7946) or with one naming
    WGS84 lon/lat; else a copy with every well-formed position reprojected from that CRS
    (GeoJSON 2008's ``{"type": "name", "properties": {"name": "EPSG:32617"}}``). Malformed
    positions are left for the validation to name."""
    member = data.get("crs")
    if member is None:
        return data
    name = member.get("properties", {}).get("name") if isinstance(member, dict) else None
    if not isinstance(name, str):
        raise InvalidGeometry(f"crs member {member!r} has no properties.name naming the CRS")
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError

    try:
        crs = CRS.from_user_input(name)
    except CRSError:
        raise InvalidGeometry(f"crs member names {name!r}, which is not a known CRS") from None
    if crs.to_epsg() == 4326 or name.upper().endswith("CRS84"):
        return {k: v for k, v in data.items() if k != "crs"}
    to_lonlat = Transformer.from_crs(crs, CRS.from_epsg(4326), always_xy=True)

    def convert(node: Any) -> Any:
        if _is_xy(node):
            lon, lat = to_lonlat.transform(float(node[0]), float(node[1]))
            return [lon, lat]
        if isinstance(node, list):
            return [convert(n) for n in node]
        if isinstance(node, dict):
            return {
                k: (convert(v) if k in ("coordinates", "geometry", "features") else v)
                for k, v in node.items()
            }
        return node

    return {k: convert(v) for k, v in data.items() if k != "crs"}


def select_feature(data: dict[str, Any], feature: str) -> dict[str, Any]:
    """The one feature of a FeatureCollection that ``feature`` names: its index (0 first) or
    the value of any of its properties (a lakes layer's ``GNIS_NAME``, a KML ``Name``)."""
    features = data.get("features") if data.get("type") == "FeatureCollection" else None
    if not isinstance(features, list) or not features:
        raise InvalidGeometry(f"--feature {feature!r}: the file holds no FeatureCollection")
    if feature.strip().isdigit():
        index = int(feature)
        if index >= len(features):
            raise InvalidGeometry(
                f"--feature {index}: the file has {len(features)} features (0..{len(features) - 1})"
            )
        return {"type": "FeatureCollection", "features": [features[index]]}
    matches = [
        i
        for i, f in enumerate(features)
        if isinstance(f, dict)
        and any(str(v) == feature for v in (f.get("properties") or {}).values() if v is not None)
    ]
    if len(matches) > 1:
        raise InvalidGeometry(
            f"--feature {feature!r} matches {len(matches)} features ({_listed(matches)}): "
            "give its index instead"
        )
    if not matches:
        raise InvalidGeometry(
            f"--feature {feature!r}: no feature has a property of that value{_named_hint(features)}"
        )
    return {"type": "FeatureCollection", "features": [features[matches[0]]]}


def parse_lonlat_polygons(data: dict[str, Any]) -> MultiPolygon:
    """All polygons of a GeoJSON object as one valid lon/lat MultiPolygon (holes = islands).

    Accepts Polygon, MultiPolygon, Feature and FeatureCollection; several features are several
    water bodies. Raises InvalidGeometry naming the feature, the ring and the coordinate.
    """
    polygons: list[Polygon] = []
    for where, geometry in _geometries(data):
        polygons.extend(_polygons_of(where, geometry))
    if not polygons:
        raise InvalidGeometry("the outline holds no polygon: nothing to cover")
    merged = shapely.union_all(polygons)
    parts = [merged] if isinstance(merged, Polygon) else list(getattr(merged, "geoms", []))
    parts = [p for p in parts if isinstance(p, Polygon) and p.area > 0]
    if not parts:
        raise InvalidGeometry("the polygons have zero area: nothing to cover")
    return MultiPolygon(parts)


def parse_lonlat_points(data: dict[str, Any]) -> list[tuple[float, float]]:
    """Every Point (and MultiPoint member) of a GeoJSON object as (lon, lat): launch sites.

    Other geometries are refused, naming the feature, so a lake outline given by mistake is
    not read as no sites.
    """
    kind = data.get("type")
    if kind == "FeatureCollection":
        features = data.get("features")
        if not isinstance(features, list) or not features:
            raise InvalidGeometry("FeatureCollection has no features")
        items = [(f"feature {i}", f) for i, f in enumerate(features)]
    elif kind == "Feature":
        items = [("feature 0", data)]
    else:
        items = [("geometry", {"type": "Feature", "geometry": data})]
    points: list[tuple[float, float]] = []
    for where, feature in items:
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        kind = geometry.get("type") if isinstance(geometry, dict) else None
        if kind == "Point":
            points.append(_position(where, geometry.get("coordinates")))
        elif kind == "MultiPoint" and isinstance(geometry.get("coordinates"), list):
            points += [_position(where, p) for p in geometry["coordinates"]]
        else:
            raise InvalidGeometry(f"{where}: geometry is {kind!r}, not a Point (a launch site)")
    if not points:
        raise InvalidGeometry("the GeoJSON holds no Point: no launch site")
    return points


def _geometries(data: dict[str, Any]) -> Iterator[tuple[str, dict[str, Any]]]:
    kind = data.get("type")
    if kind == "FeatureCollection":
        features = data.get("features")
        if not isinstance(features, list) or not features:
            raise InvalidGeometry("FeatureCollection has no features")
        for i, feature in enumerate(features):
            yield from _feature_geometry(f"feature {i}", feature)
    elif kind == "Feature":
        yield from _feature_geometry("feature 0", data)
    elif kind in _POLYGON_TYPES:
        yield "geometry", data
    else:
        raise InvalidGeometry(
            f"unsupported GeoJSON type {kind!r}: expected Polygon, MultiPolygon, Feature "
            "or FeatureCollection"
        )


def _feature_geometry(where: str, feature: Any) -> Iterator[tuple[str, dict[str, Any]]]:
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise InvalidGeometry(f"{where}: not a GeoJSON Feature")
    geometry = feature.get("geometry")
    if not isinstance(geometry, dict):
        raise InvalidGeometry(f"{where}: has no geometry")
    if geometry.get("type") not in _POLYGON_TYPES:
        raise InvalidGeometry(
            f"{where}: geometry is {geometry.get('type')!r}, not a Polygon or MultiPolygon "
            "(a lake outline must be an area)"
        )
    yield where, geometry


def _polygons_of(where: str, geometry: dict[str, Any]) -> list[Polygon]:
    coords = geometry.get("coordinates")
    if geometry["type"] == "Polygon":
        return [_polygon(where, coords)]
    if not isinstance(coords, list) or not coords:
        raise InvalidGeometry(f"{where}: MultiPolygon has no polygons (empty geometry)")
    return [_polygon(f"{where} polygon {i}", c) for i, c in enumerate(coords)]


def _polygon(where: str, rings: Any) -> Polygon:
    if not isinstance(rings, list) or not rings:
        raise InvalidGeometry(f"{where}: empty polygon (no rings)")
    checked = [_ring(f"{where} ring {i}", ring) for i, ring in enumerate(rings)]
    polygon = Polygon(checked[0], checked[1:])
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        if polygon.convex_hull.area <= 0:  # collinear: GEOS calls it a self-intersection
            raise InvalidGeometry(f"{where}: zero area (all vertices on one line)")
        raise InvalidGeometry(f"{where}: invalid polygon: {_describe_invalid(reason)}")
    if polygon.area <= 0:
        raise InvalidGeometry(f"{where}: zero area")
    return polygon


def _ring(where: str, ring: Any) -> list[tuple[float, float]]:
    if not isinstance(ring, list) or len(ring) == 0:
        raise InvalidGeometry(f"{where}: empty ring")
    points = [_position(f"{where} vertex {j}", p) for j, p in enumerate(ring)]
    if len(points) < 4:
        raise InvalidGeometry(f"{where}: a ring needs at least 4 positions, got {len(points)}")
    if points[0] != points[-1]:
        raise InvalidGeometry(
            f"{where}: ring is not closed: first position {list(points[0])} differs from "
            f"last {list(points[-1])} (GeoJSON rings repeat the first position at the end)"
        )
    return points


def _position(where: str, p: Any) -> tuple[float, float]:
    if not _is_xy(p):
        raise InvalidGeometry(f"{where}: position {p!r} is not [lon, lat]")
    lon, lat = float(p[0]), float(p[1])
    if not (math.isfinite(lon) and math.isfinite(lat)):
        raise InvalidGeometry(f"{where}: position {[lon, lat]} is not finite")
    if abs(lat) > 90 or abs(lon) > 180:
        if abs(lon) <= 90 and abs(lat) <= 180:
            hint = "lon and lat look swapped (GeoJSON order is [lon, lat])"
        elif abs(lon) > 1000 or abs(lat) > 1000:
            hint = "these look like projected metres; GeoJSON needs WGS84 lon/lat degrees"
        else:
            hint = "longitude must be within [-180, 180] and latitude within [-90, 90]"
        raise InvalidGeometry(f"{where}: position [{lon}, {lat}] is out of range: {hint}")
    return lon, lat


def _is_xy(node: Any) -> bool:
    """Whether ``node`` is a position: two numbers (not booleans) first."""
    return (
        isinstance(node, list | tuple)
        and len(node) >= 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in node[:2])
    )


def _listed(indices: list[int]) -> str:
    shown = ", ".join(str(i) for i in indices[:10])
    return shown + (", ..." if len(indices) > 10 else "")


def _named_hint(features: list[Any]) -> str:
    """' (names: ...)' from the features' name-like properties, for an error."""
    names = []
    for f in features:
        props = f.get("properties") if isinstance(f, dict) else None
        for key, value in (props or {}).items():
            if "name" in str(key).lower() and isinstance(value, str) and value:
                names.append(value)
                break
    if not names:
        return ""
    shown = ", ".join(repr(n) for n in names[:10])
    return f" (names there: {shown}{', ...' if len(names) > 10 else ''})"


def _describe_invalid(reason: str) -> str:
    """Turn GEOS's 'Self-intersection[x y]' into words with the lon/lat of the problem."""
    if "[" in reason and reason.endswith("]"):
        what, _, at = reason[:-1].partition("[")
        xy = at.split()
        if len(xy) >= 2:
            return f"{what.strip().lower()} at lon/lat [{xy[0]}, {xy[1]}]"
    return reason
