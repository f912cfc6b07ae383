"""The four committed environments: made by the generator, valid, and as described."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import shapely
from shapely.geometry import shape

from mission_planner.blind.environments import ENVIRONMENTS, environment, to_geojson

GEODATA = Path(__file__).resolve().parents[2] / "geodata" / "blind"


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_committed_file_is_what_the_generator_makes(name):
    committed = json.loads((GEODATA / f"{name}.geojson").read_text())
    assert committed == json.loads(json.dumps(to_geojson(environment(name))))


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_environment_is_valid_and_its_start_touches_a_wall(name):
    env = environment(name)
    poly = env.polygon
    assert poly.is_valid and poly.geom_type == "Polygon"
    gap = poly.boundary.distance(shapely.Point(env.start_xy_m))
    assert gap == pytest.approx(0.3, abs=2e-3)
    assert poly.contains(shapely.Point(env.start_xy_m))
    feat = json.loads((GEODATA / f"{name}.geojson").read_text())["features"][0]
    assert shape(feat["geometry"]).equals(poly) and feat["properties"]["units"] == "m"


def test_the_four_are_as_described():
    office, room, brick, cave = (
        environment(n).polygon for n in ("office", "open_room", "brick", "cave")
    )
    assert len(office.interiors) >= 4  # blocks between the corridors
    assert len(brick.interiors) == 2 and brick.area == pytest.approx(14 * 7 - 2 * 12)
    assert room.area > 0.94 * 400 and len(room.interiors) == 2  # two pillars, two notches
    assert len(cave.interiors) == 1 and len(cave.exterior.coords) > 30


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_no_precision_grid_is_left_on_the_polygon(name):
    # A fixed precision model would make GEOS snap the C-space arcs to millimetres, so the
    # generator's polygon and the committed file would plan differently.
    poly = environment(name).polygon
    assert shapely.get_precision(poly) == 0
    loaded = shape(json.loads((GEODATA / f"{name}.geojson").read_text())["features"][0]["geometry"])
    a = poly.buffer(-0.3, quad_segs=32)
    b = loaded.buffer(-0.3, quad_segs=32)
    assert shapely.get_num_coordinates(a) == shapely.get_num_coordinates(b)
