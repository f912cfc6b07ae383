"""Environment files in and result files out: GeoJSON in local metres or lon/lat, atomic writes.

Lon/lat input is projected to an azimuthal equidistant frame centred on the environment's
centroid (metres, +x = east there) and every output geometry is mapped back, so the caller
gets coordinates in the frame they gave. Outputs are built in memory, written to temporary
files in the output folder and only then renamed into place: a failed run leaves nothing.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import shapely
from pyproj import CRS, Transformer
from shapely.geometry import MultiPolygon, Polygon, mapping, shape

from mission_planner.errors import InvalidGeometry, InvalidOption
from mission_planner.fileio import write_all_atomic

__all__ = [
    "CRS_CHOICES",
    "Frame",
    "LoadedEnvironment",
    "ccr_feature_collection",
    "detect_frame",
    "load_environment",
    "write_files",
]

CrsChoice = Literal["auto", "local", "lonlat"]
CRS_CHOICES: tuple[str, ...] = ("auto", "local", "lonlat")


@dataclass(frozen=True)
class Frame:
    """How input coordinates map to the metric planning frame (identity for local metres)."""

    kind: Literal["local", "lonlat"]
    forward: Transformer | None = None  # lon/lat -> metres
    inverse: Transformer | None = None  # metres -> lon/lat
    origin_lonlat: tuple[float, float] | None = None

    def to_metric_xy(self, xy: tuple[float, float]) -> tuple[float, float]:
        """A point from input coordinates to metres."""
        if self.forward is None:
            return (float(xy[0]), float(xy[1]))
        x, y = self.forward.transform(xy[0], xy[1])
        return (float(x), float(y))

    def to_input_xy(self, xy: tuple[float, float]) -> tuple[float, float]:
        """A point from metres back to input coordinates."""
        if self.inverse is None:
            return (float(xy[0]), float(xy[1]))
        x, y = self.inverse.transform(xy[0], xy[1])
        return (float(x), float(y))

    def to_metric(self, geom):
        """A geometry from input coordinates to metres."""
        return _apply(self.forward, geom)

    def to_input(self, geom):
        """A geometry from metres back to input coordinates."""
        return _apply(self.inverse, geom)


def _apply(tr: Transformer | None, geom):
    if tr is None:
        return geom

    def fn(coords: np.ndarray) -> np.ndarray:
        x, y = tr.transform(coords[:, 0], coords[:, 1])
        return np.column_stack([x, y])

    return shapely.transform(geom, fn)


@dataclass(frozen=True)
class LoadedEnvironment:
    """The environment in metres, its frame, and the feature's properties."""

    polygon: Polygon
    frame: Frame
    properties: dict
    source: str


def _geometry_of(doc: Mapping, source: str) -> tuple[dict, dict]:
    """(geometry, properties) of the one feature of a GeoJSON document."""
    kind = doc.get("type") if isinstance(doc, Mapping) else None
    if kind == "FeatureCollection":
        feats = doc.get("features") or []
        polys = [
            (i, f)
            for i, f in enumerate(feats)
            if isinstance(f, Mapping)
            and isinstance(f.get("geometry"), Mapping)
            and f["geometry"].get("type") in ("Polygon", "MultiPolygon")
        ]
        if len(polys) != 1:
            raise InvalidGeometry(
                f"{source}: expected exactly one Polygon/MultiPolygon feature, found {len(polys)}"
                f" among {len(feats)} features; keep only the environment"
            )
        _, f = polys[0]
        return f["geometry"], dict(f.get("properties") or {})
    if kind == "Feature":
        geom = doc.get("geometry")
        if not isinstance(geom, Mapping):
            raise InvalidGeometry(f"{source}: the feature has no geometry")
        return dict(geom), dict(doc.get("properties") or {})
    if kind in ("Polygon", "MultiPolygon"):
        return dict(doc), {}
    raise InvalidGeometry(
        f"{source}: not a GeoJSON Polygon, MultiPolygon, Feature or FeatureCollection "
        f"(type={kind!r})"
    )


def _declared(doc: Mapping, props: Mapping) -> str | None:
    """The CRS the document declares, if any: a legacy ``crs`` member or a ``crs`` property."""
    crs = doc.get("crs") if isinstance(doc, Mapping) else None
    if isinstance(crs, Mapping):
        name = (crs.get("properties") or {}).get("name")
        if isinstance(name, str):
            return name
    if isinstance(props.get("crs"), str):
        return props["crs"]
    return None


def detect_frame(
    coords: np.ndarray, declared: str | None, choice: CrsChoice, radius_m: float
) -> Literal["local", "lonlat"]:
    """Decide whether coordinates are local metres or lon/lat degrees.

    An explicit ``choice`` wins; then a declared CRS (``local``, or any name pyproj knows:
    geographic -> lon/lat, projected in metres -> local). Otherwise: coordinates outside
    [-180, 180] x [-90, 90] or spread over more than 1 degree are metres; coordinates whose
    extent is smaller than 4 robot radii cannot be metres (the robot would not fit) and are
    lon/lat; anything in between is ambiguous and must be told.
    """
    if choice == "local" or choice == "lonlat":
        return choice
    if choice != "auto":
        raise InvalidOption(f"unknown --crs {choice!r}; choose one of {', '.join(CRS_CHOICES)}")
    if declared:
        if "local" in declared.lower():
            return "local"
        try:
            crs = CRS.from_user_input(declared)
        except Exception as exc:  # pyproj raises CRSError; any failure means "unknown"
            raise InvalidOption(
                f"the file declares CRS {declared!r}, which pyproj does not know ({exc}); "
                "pass --crs local or --crs lonlat"
            ) from None
        if crs.is_geographic:
            return "lonlat"
        unit = crs.axis_info[0].unit_name if crs.axis_info else ""
        if crs.is_projected and unit in ("metre", "meter"):
            return "local"
        raise InvalidOption(
            f"the file declares CRS {declared!r} in {unit or 'unknown units'}; "
            "give the environment in metres or lon/lat"
        )
    lo = coords.min(axis=0)
    hi = coords.max(axis=0)
    in_range = bool(np.all(np.abs(coords[:, 0]) <= 180) and np.all(np.abs(coords[:, 1]) <= 90))
    diag = float(math.hypot(*(hi - lo)))
    if not in_range or diag > 1.0:
        return "local"
    if diag < 4 * radius_m:
        return "lonlat"
    raise InvalidOption(
        f"cannot tell whether the coordinates are metres or degrees (extent {diag:.3g}); "
        "pass --crs local or --crs lonlat"
    )


def _lonlat_frame(poly: Polygon) -> Frame:
    c = poly.centroid
    aeqd = CRS.from_proj4(
        f"+proj=aeqd +lat_0={c.y:.10f} +lon_0={c.x:.10f} +datum=WGS84 +units=m +no_defs"
    )
    wgs84 = CRS.from_epsg(4326)
    return Frame(
        "lonlat",
        Transformer.from_crs(wgs84, aeqd, always_xy=True),
        Transformer.from_crs(aeqd, wgs84, always_xy=True),
        (float(c.x), float(c.y)),
    )


def load_environment(
    path: str | os.PathLike[str],
    *,
    crs: CrsChoice = "auto",
    radius_m: float = 0.3,
    start_xy: tuple[float, float] | None = None,
) -> LoadedEnvironment:
    """Read a GeoJSON environment and return it in metres with the frame to map results back.

    A MultiPolygon is accepted when ``start_xy`` (input coordinates) picks one of its parts.
    """
    source = str(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except FileNotFoundError:
        raise InvalidGeometry(f"{source}: no such file") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidGeometry(f"{source}: cannot read GeoJSON ({exc})") from None
    geom_doc, props = _geometry_of(doc, source)
    try:
        geom = shape(geom_doc)
    except Exception as exc:  # shapely raises several kinds for malformed coordinates
        raise InvalidGeometry(f"{source}: malformed geometry ({exc})") from None
    if geom.is_empty:
        raise InvalidGeometry(f"{source}: the geometry is empty")
    coords = shapely.get_coordinates(geom)
    if not np.all(np.isfinite(coords)):
        raise InvalidGeometry(f"{source}: the geometry has non-finite coordinates")
    if not geom.is_valid:
        raise InvalidGeometry(
            f"{source}: invalid polygon ({shapely.is_valid_reason(geom)}); repair it first"
        )
    if isinstance(geom, MultiPolygon):
        parts = list(geom.geoms)
        if len(parts) == 1:
            geom = parts[0]
        elif start_xy is not None:
            pt = shapely.Point(start_xy)
            geom = min(parts, key=lambda g: g.distance(pt))
        else:
            raise InvalidGeometry(
                f"{source}: MultiPolygon with {len(parts)} parts; give --start to pick one"
            )
    kind = detect_frame(coords, _declared(doc, props), crs, radius_m)
    if kind == "lonlat":
        if not (np.all(np.abs(coords[:, 0]) <= 180) and np.all(np.abs(coords[:, 1]) <= 90)):
            raise InvalidGeometry(f"{source}: coordinates are outside the lon/lat range")
        frame = _lonlat_frame(geom)
        poly = frame.to_metric(geom)
        if not poly.is_valid:
            poly = shapely.make_valid(poly)
            if not isinstance(poly, Polygon):
                raise InvalidGeometry(f"{source}: the projected polygon is not valid")
    else:
        frame = Frame("local")
        poly = geom
    return LoadedEnvironment(poly, frame, props, source)


def ccr_feature_collection(ccr, frame: Frame, properties: Mapping) -> dict:
    """The CCR as a GeoJSON FeatureCollection in the input's coordinates."""
    doc: dict = {"type": "FeatureCollection"}
    if frame.kind == "local":
        doc["crs"] = {"type": "name", "properties": {"name": "local"}}
    geom = frame.to_input(ccr)
    doc["features"] = [
        {"type": "Feature", "properties": dict(properties), "geometry": mapping(geom)}
    ]
    return doc


def write_files(
    folder: str | os.PathLike[str], files: Mapping[str, bytes], *, overwrite: bool
) -> list[Path]:
    """Write ``files`` (name -> bytes) into ``folder`` all-or-nothing.

    Refuses (before writing anything) when a file exists and ``overwrite`` is false. Every
    file goes to a temporary name first; only when all are written are they renamed into place.
    """
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise InvalidOption(f"--out {out} exists and is not a folder")
    existing = [n for n in files if (out / n).exists()]
    if existing and not overwrite:
        raise InvalidOption(
            f"{out} already holds {', '.join(sorted(existing)[:3])}"
            f"{' ...' if len(existing) > 3 else ''}; pass --overwrite or choose another --out"
        )
    return write_all_atomic((out / name, data) for name, data in files.items())
