"""GIS files in (through GDAL, pyogrio): every format a survey office hands over, any CRS, one
water body picked from many; each bad file a one-line error, exit 2, nothing written."""

from __future__ import annotations

import json
import shutil
import zipfile

import numpy as np
import pytest
import shapely
from pyproj import Transformer
from shapely.geometry import shape

from mission_planner.cli import main
from mission_planner.errors import InvalidGeometry
from mission_planner.geo import load_area, load_lonlat, parse_lonlat_points
from mission_planner.geo.gis_in import POINTS
from tests.conftest import GEODATA

pyogrio = pytest.importorskip("pyogrio")

SAMPLE = GEODATA / "sample_lake.geojson"
# the sample lake's own UTM zone (17 N), as a county's GIS office would hand it over
UTM17 = "EPSG:32617"


def _lake():
    return shape(json.loads(SAMPLE.read_text())["features"][0]["geometry"])


def _write(path, geometries, names, *, crs="EPSG:4326", driver=None, kind="Polygon"):
    wkb = np.array([shapely.to_wkb(g) for g in geometries], dtype=object)
    pyogrio.raw.write(
        str(path),
        wkb,
        [np.array(names, dtype=object)],
        ["GNIS_NAME"],
        crs=crs,
        geometry_type=kind,
        driver=driver,
    )
    return path


def _in_utm(geometry):
    to_utm = Transformer.from_crs("EPSG:4326", UTM17, always_xy=True)
    return shapely.transform(geometry, lambda xy: np.column_stack(to_utm.transform(*xy.T)))


@pytest.fixture
def reference_m2():
    return load_area(SAMPLE).area_m2


@pytest.mark.parametrize(
    ("name", "driver"),
    [
        ("lake.shp", "ESRI Shapefile"),
        ("lake.gpkg", "GPKG"),
        ("lake.kml", "KML"),
        ("lake.kmz", "LIBKML"),
        ("lake.fgb", "FlatGeobuf"),
    ],
)
def test_every_format_reads_as_the_same_lake(tmp_path, reference_m2, name, driver):
    path = _write(tmp_path / name, [_lake()], ["Sample Lake"], driver=driver)
    area = load_area(path)
    assert area.area_m2 == pytest.approx(reference_m2, rel=1e-9)
    assert sum(len(p.interiors) for p in area.polygon.geoms) == 2  # the islands came too


def test_a_zipped_shapefile_in_utm_is_reprojected(tmp_path, reference_m2):
    folder = tmp_path / "shp"
    folder.mkdir()
    _write(folder / "lake.shp", [_in_utm(_lake())], ["Sample Lake"], crs=UTM17)
    archive = tmp_path / "lake.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for part in folder.iterdir():
            z.write(part, part.name)
    area = load_area(archive)
    assert area.area_m2 == pytest.approx(reference_m2, rel=1e-7)


def test_a_geojson_crs_member_is_reprojected_without_gdal(tmp_path, reference_m2, monkeypatch):
    data = {
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32617"}},
        "features": [
            {
                "type": "Feature",
                "properties": {},
                "geometry": json.loads(shapely.to_geojson(_in_utm(_lake()))),
            }
        ],
    }
    path = tmp_path / "utm.geojson"
    path.write_text(json.dumps(data))
    monkeypatch.setitem(__import__("sys").modules, "pyogrio", None)  # GeoJSON needs no GDAL
    assert load_area(path).area_m2 == pytest.approx(reference_m2, rel=1e-7)


def test_a_feature_is_picked_by_name_or_index_and_a_layer_by_name(tmp_path):
    lake = _lake()
    other = shapely.affinity.translate(shapely.box(*lake.bounds), 0.1, 0.0)
    path = _write(tmp_path / "lakes.gpkg", [lake, other, other], ["Sample", "Twin", "Twin"])
    whole = load_area(path)
    one = load_area(path, feature="Sample")
    assert one.area_m2 < whole.area_m2 and one.area_m2 == pytest.approx(
        load_area(SAMPLE).area_m2, rel=1e-9
    )
    assert load_area(path, feature="1").area_m2 == pytest.approx(
        load_area(path, feature="2").area_m2
    )
    assert load_area(path, layer="lakes", feature="0").area_m2 == one.area_m2
    with pytest.raises(InvalidGeometry, match=r"'Twin' matches 2 features \(1, 2\)"):
        load_area(path, feature="Twin")
    with pytest.raises(InvalidGeometry, match=r"no feature has a property.*'Sample', 'Twin'"):
        load_area(path, feature="Murray")
    with pytest.raises(InvalidGeometry, match="the file has 3 features"):
        load_area(path, feature="3")
    with pytest.raises(InvalidGeometry, match="no layer 'rivers'; its layers are 'lakes'"):
        load_area(path, layer="rivers")


def test_launch_sites_come_from_a_kml_of_points(tmp_path):
    ramps = [shapely.Point(-81.40, 34.10), shapely.Point(-81.39, 34.11)]
    path = _write(tmp_path / "ramps.kml", ramps, ["North", "South"], driver="KML", kind="Point")
    sites = np.array(parse_lonlat_points(load_lonlat(path, kinds=POINTS)))
    assert np.allclose(sites, [(-81.40, 34.10), (-81.39, 34.11)], atol=1e-12)


def test_bad_gis_files_are_one_line_errors(tmp_path):
    shp = _write(tmp_path / "lake.shp", [_lake()], ["Sample"])
    no_prj = tmp_path / "noprj"
    no_prj.mkdir()
    for part in tmp_path.glob("lake.*"):
        if part.suffix != ".prj":
            shutil.copy(part, no_prj / part.name)
    with pytest.raises(InvalidGeometry, match=r"no coordinate reference system.*prj"):
        load_area(no_prj / "lake.shp")
    shp.with_suffix(".shx").unlink()
    with pytest.raises(InvalidGeometry, match="GDAL cannot read it"):
        load_area(shp)
    pins = _write(
        tmp_path / "pins.kmz", [shapely.Point(-81.4, 34.1)], ["pin"], driver="LIBKML", kind="Point"
    )
    with pytest.raises(InvalidGeometry, match=r"holds no polygon .a lake outline must be an area"):
        load_area(pins)
    with pytest.raises(InvalidGeometry, match="no such file"):
        load_area(tmp_path / "missing.gpkg")


def test_without_gdal_a_gis_file_names_the_extra(tmp_path, monkeypatch):
    path = _write(tmp_path / "lake.gpkg", [_lake()], ["Sample"])
    monkeypatch.setitem(__import__("sys").modules, "pyogrio", None)
    with pytest.raises(InvalidGeometry, match=r"needs GDAL: pip install 'mission-planner\[gis\]'"):
        load_area(path)


def test_the_cli_plans_a_kml_and_refuses_a_missing_layer(tmp_path, capsys):
    kml = _write(tmp_path / "lake.kml", [_lake()], ["Sample Lake"], driver="KML")
    bad = tmp_path / "bad"
    args = ["plan", str(kml), "--swath-width", "60", "--turn-radius", "25", "--quiet"]
    assert main([*args, "--layer", "rivers", "--out", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no layer 'rivers'" in err and len(err.splitlines()) == 1
    assert not bad.exists()
    out = tmp_path / "out"
    assert main([*args, "--feature", "Sample Lake", "--iterations", "200", "--out", str(out)]) == 0
    assert (out / "plan.json").is_file() and (out / "path.geojson").is_file()
