"""UTM zone choice and projection round trips, north and south, across a zone border."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, box

from mission_planner.geo import Area, load_area, utm_epsg_for
from tests.conftest import GEODATA, shared_lake


@pytest.mark.parametrize(
    ("lon", "lat", "epsg"),
    [
        (-81.4, 34.1, 32617),
        (175.9, -38.8, 32760),
        (9.3, 47.6, 32632),
        (-119.9, 39.1, 32611),
        (0.1, -0.1, 32731),
    ],
)
def test_utm_zone_from_position(lon, lat, epsg):
    assert utm_epsg_for(lon, lat) == epsg


def test_utm_zone_matches_the_epsg_database():
    """The arithmetic zone is the lowest EPSG UTM code pyproj's database finds at the point,
    band edges, poles and the antimeridian included. The database is read once and each
    point matched to the zones' areas of use (edges inclusive): the same codes as a query per
    point, which took 9 s."""
    from pyproj.database import query_utm_crs_info

    zones = query_utm_crs_info(datum_name="WGS 84")
    for lon in (-180.0, -177.5, -78.0, -77.99, -0.01, 0.0, 3.0, 6.0, 9.3, 179.99, 180.0):
        for lat in (-79.9, -38.8, -0.01, 0.0, 47.6, 60.0, 78.0, 83.9):
            want = "327" if lat < 0 else "326"
            codes = sorted(
                int(z.code)
                for z in zones
                if z.code.startswith(want)
                and z.area_of_use.west <= lon <= z.area_of_use.east
                and z.area_of_use.south <= lat <= z.area_of_use.north
            )
            assert utm_epsg_for(lon, lat) == codes[0], (lon, lat)


def test_lake_straddling_a_zone_border_uses_one_zone():
    # 1 degree wide around the 18th zone border at -78: one frame, chosen by the centroid
    area = Area.from_lonlat(MultiPolygon([box(-78.6, 34.0, -77.8, 34.2)]))
    assert area.epsg == 32617
    assert area.polygon.is_valid
    # round trip stays at the centimetre level even past the zone edge
    x, y = shapely.get_coordinates(area.polygon).T
    lon, lat = area.to_lonlat(x, y)
    assert np.allclose(np.column_stack([lon, lat]), shapely.get_coordinates(area.lonlat), atol=1e-9)


def test_southern_hemisphere_round_trip():
    area = Area.from_lonlat(MultiPolygon([box(175.8, -38.9, 175.95, -38.75)]))
    assert area.epsg == 32760
    assert area.area_m2 == pytest.approx(13.0 * 16.7 * 1e6, rel=0.05)
    x, y = area.from_lonlat_xy(np.array([175.9]), np.array([-38.8]))
    lon, lat = area.to_lonlat(x, y)
    assert lon[0] == pytest.approx(175.9, abs=1e-10) and lat[0] == pytest.approx(-38.8, abs=1e-10)


def test_simplified_outline_contains_the_original():
    area = load_area(GEODATA / "sample_lake.geojson")
    coarse = area.simplified(6.0)
    assert shapely.get_num_coordinates(coarse) < shapely.get_num_coordinates(area.polygon)
    assert area.polygon.difference(coarse).area < 1e-6 * area.area_m2


def test_shared_lake_area_matches_readme():
    area = load_area(shared_lake("lake_hartwell_sc_ga"))
    assert area.epsg == 32617
    assert area.area_m2 / 1e6 == pytest.approx(221.25, abs=0.01)
    assert sum(len(p.interiors) for p in area.polygon.geoms) == 29
    coarse = area.simplified(6.0)
    assert area.polygon.difference(coarse).area < 1e-6 * area.area_m2
    assert shapely.get_num_coordinates(coarse) < 0.7 * shapely.get_num_coordinates(area.polygon)
