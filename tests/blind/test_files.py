"""Environment loading (metres vs lon/lat), projection round trips, all-or-nothing writes."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from pyproj import CRS, Transformer
from shapely.geometry import box, mapping

from mission_planner.blind.files import (
    ccr_feature_collection,
    detect_frame,
    load_environment,
    write_files,
)
from mission_planner.errors import InvalidGeometry, InvalidOption


def _lonlat(poly, lon0=9.37, lat0=47.6):
    """The local polygon placed on the globe around (lon0, lat0)."""
    aeqd = CRS.from_proj4(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +datum=WGS84 +units=m")
    tr = Transformer.from_crs(aeqd, CRS.from_epsg(4326), always_xy=True)
    return shapely.transform(poly, lambda c: np.column_stack(tr.transform(c[:, 0], c[:, 1])))


def _write(tmp_path, name, geom, **extra):
    doc = {
        "type": "FeatureCollection",
        **extra,
        "features": [{"type": "Feature", "properties": {}, "geometry": mapping(geom)}],
    }
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def test_detect_frame_rules():
    metres = np.array([[0, 0], [14, 7]], float)
    degrees = np.array([[9.37, 47.6], [9.3702, 47.6001]])
    assert detect_frame(metres, None, "auto", 0.3) == "local"
    assert detect_frame(degrees, None, "auto", 0.3) == "lonlat"
    assert detect_frame(degrees, None, "local", 0.3) == "local"
    assert detect_frame(metres, "urn:ogc:def:crs:OGC:1.3:CRS84", "auto", 0.3) == "lonlat"
    assert detect_frame(degrees, "local", "auto", 0.3) == "local"
    assert detect_frame(metres, "EPSG:32632", "auto", 0.3) == "local"
    with pytest.raises(InvalidOption, match="--crs"):
        detect_frame(np.array([[0, 0], [0.5, 0.5]]), None, "auto", 0.05)
    with pytest.raises(InvalidOption, match="choose one of"):
        detect_frame(metres, None, "utm", 0.3)


def test_local_file_loads_unchanged(tmp_path, brick):
    path = _write(tmp_path, "b.geojson", brick.polygon)
    env = load_environment(path)
    assert env.frame.kind == "local" and env.polygon.equals(brick.polygon)


def test_lonlat_file_is_projected_to_metres_and_back(tmp_path, brick):
    ll = _lonlat(brick.polygon)
    env = load_environment(_write(tmp_path, "ll.geojson", ll))
    assert env.frame.kind == "lonlat"
    assert env.polygon.area == pytest.approx(brick.polygon.area, rel=1e-6)
    assert env.polygon.length == pytest.approx(brick.polygon.length, rel=1e-6)
    back = env.frame.to_input(env.polygon)
    assert np.allclose(shapely.get_coordinates(back), shapely.get_coordinates(ll), atol=1e-10)
    doc = ccr_feature_collection(env.polygon, env.frame, {"k": 1})
    assert "crs" not in doc
    got = np.array(doc["features"][0]["geometry"]["coordinates"][0])
    assert np.allclose(got, np.asarray(ll.exterior.coords), atol=1e-10)


def test_bad_inputs_say_what_is_wrong(tmp_path):
    with pytest.raises(InvalidGeometry, match="no such file"):
        load_environment(tmp_path / "missing.geojson")
    (tmp_path / "junk.geojson").write_text("{not json")
    with pytest.raises(InvalidGeometry, match="cannot read"):
        load_environment(tmp_path / "junk.geojson")
    pt = tmp_path / "pt.geojson"
    pt.write_text(json.dumps({"type": "Point", "coordinates": [0, 0]}))
    with pytest.raises(InvalidGeometry, match="Polygon"):
        load_environment(pt)
    two = shapely.MultiPolygon([box(0, 0, 3, 3), box(5, 0, 8, 3)])
    with pytest.raises(InvalidGeometry, match="--start"):
        load_environment(_write(tmp_path, "two.geojson", two))
    env = load_environment(_write(tmp_path, "two.geojson", two), start_xy=(6, 0.3))
    assert env.polygon.equals(box(5, 0, 8, 3))


def test_write_files_is_all_or_nothing(tmp_path):
    out = tmp_path / "out"
    write_files(out, {"a.txt": b"1", "b.txt": b"2"}, overwrite=False)
    with pytest.raises(InvalidOption, match="--overwrite"):
        write_files(out, {"a.txt": b"new", "c.txt": b"3"}, overwrite=False)
    assert (out / "a.txt").read_bytes() == b"1" and not (out / "c.txt").exists()
    with pytest.raises(TypeError):
        write_files(out, {"d.txt": b"4", "e.txt": "not bytes"}, overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "b.txt"]  # no temp files left
    write_files(out, {"a.txt": b"new"}, overwrite=True)
    assert (out / "a.txt").read_bytes() == b"new"
