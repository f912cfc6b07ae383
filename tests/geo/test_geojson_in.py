"""Reading and validating lake outlines: every bad input names what and where."""

from __future__ import annotations

import json

import pytest
from shapely.geometry import MultiPolygon

from mission_planner.errors import InvalidGeometry
from mission_planner.geo import parse_lonlat_polygons
from tests.conftest import GEODATA

SQUARE = [[-81.40, 34.10], [-81.39, 34.10], [-81.39, 34.11], [-81.40, 34.11], [-81.40, 34.10]]
HOLE = [
    [-81.397, 34.103],
    [-81.397, 34.106],
    [-81.394, 34.106],
    [-81.394, 34.103],
    [-81.397, 34.103],
]


def polygon(*rings):
    return {"type": "Polygon", "coordinates": [list(r) for r in rings]}


def feature(geometry):
    return {"type": "Feature", "properties": {}, "geometry": geometry}


def test_polygon_feature_and_collection_agree():
    g = polygon(SQUARE, HOLE)
    a = parse_lonlat_polygons(g)
    b = parse_lonlat_polygons(feature(g))
    c = parse_lonlat_polygons({"type": "FeatureCollection", "features": [feature(g)]})
    assert a.equals(b) and b.equals(c)
    assert len(a.geoms[0].interiors) == 1  # the hole is an island


def test_several_features_are_several_water_bodies():
    other = [[x + 0.05, y] for x, y in SQUARE]
    fc = {
        "type": "FeatureCollection",
        "features": [feature(polygon(SQUARE)), feature(polygon(other))],
    }
    mp = parse_lonlat_polygons(fc)
    assert isinstance(mp, MultiPolygon) and len(mp.geoms) == 2


def test_multipolygon_is_read():
    mp = {"type": "MultiPolygon", "coordinates": [[SQUARE], [[[x + 0.05, y] for x, y in SQUARE]]]}
    assert len(parse_lonlat_polygons(mp).geoms) == 2


def test_sample_files_parse():
    for name in ("sample_lake", "thesis_wrap", "thesis_two_holes"):
        data = json.loads((GEODATA / f"{name}.geojson").read_text())
        assert parse_lonlat_polygons(data).area > 0


@pytest.mark.parametrize(
    ("geometry", "message"),
    [
        (
            polygon(
                [
                    [-81.40, 34.10],
                    [-81.39, 34.11],
                    [-81.39, 34.10],
                    [-81.40, 34.11],
                    [-81.40, 34.10],
                ]
            ),
            r"self-intersection at lon/lat \[-81.39",
        ),
        (
            polygon([[39.10, -120.0], [39.10, -119.9], [39.2, -119.9], [39.10, -120.0]]),
            "look swapped",
        ),
        (
            polygon([[-181.0, 34.0], [-81.39, 34.10], [-81.39, 34.11], [-181.0, 34.0]]),
            "out of range",
        ),
        (
            polygon(
                [
                    [500000.0, 3780000.0],
                    [500100.0, 3780000.0],
                    [500100.0, 3780100.0],
                    [500000.0, 3780000.0],
                ]
            ),
            "projected metres",
        ),
        (polygon(SQUARE[:-1]), "not closed"),
        (polygon([[-81.4, 34.1], [-81.39, 34.1], [-81.38, 34.1], [-81.4, 34.1]]), "zero area"),
        (polygon([[-81.4, 34.1], [-81.39, 34.1], [-81.4, 34.1]]), "at least 4 positions"),
        ({"type": "Polygon", "coordinates": []}, "empty polygon"),
        ({"type": "LineString", "coordinates": SQUARE}, "unsupported GeoJSON type 'LineString'"),
        ({"type": "FeatureCollection", "features": []}, "has no features"),
        (polygon([[-81.4, 34.1], "x", [-81.39, 34.11], [-81.4, 34.1]]), "vertex 1: position 'x'"),
    ],
)
def test_bad_geometry_is_named(geometry, message):
    with pytest.raises(InvalidGeometry, match=message):
        parse_lonlat_polygons(geometry)


def test_non_polygon_feature_names_its_index():
    fc = {
        "type": "FeatureCollection",
        "features": [
            feature(polygon(SQUARE)),
            feature({"type": "Point", "coordinates": [-81.4, 34.1]}),
        ],
    }
    with pytest.raises(InvalidGeometry, match="feature 1: geometry is 'Point'"):
        parse_lonlat_polygons(fc)


def test_ring_location_is_named():
    bad_hole = HOLE[:-1]
    with pytest.raises(InvalidGeometry, match="geometry ring 1: ring is not closed"):
        parse_lonlat_polygons(polygon(SQUARE, bad_hole))
