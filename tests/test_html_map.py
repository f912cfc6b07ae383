"""plan.html: one self-contained page (Leaflet and the data inlined, nothing fetched but map
tiles), drawing every mission as written, the sites, the fences and rally points."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from mission_planner.cli import main
from mission_planner.mission.build import flown_positions
from mission_planner.mission.files import read_mission
from tests.conftest import GEODATA

SAMPLE = str(GEODATA / "sample_lake.geojson")


def _page_data(page: str) -> dict:
    found = re.search(r'<script type="application/json" id="plan-data">(.*?)</script>', page, re.S)
    assert found, "the plan's data is embedded"
    return json.loads(found.group(1))


@pytest.fixture(scope="module")
def boat_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("html") / "o"
    args = ["plan", SAMPLE, "--swath-width", "60", "--turn-radius", "25", "--vehicle", "boat"]
    assert main([*args, "--iterations", "300", "--quiet", "--out", str(out)]) == 0
    return out


def test_the_page_is_self_contained(boat_run):
    page = (boat_run / "plan.html").read_text()
    assert "Leaflet 1.9.4" in page  # inlined, not fetched
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=", page)
    assert not re.search(r"url\(\s*['\"]?https?:|@import", page)  # no style fetched either
    own_script = page.rsplit("<script>", 1)[1]
    remote = set(re.findall(r"https?://[^\s\"')]+", own_script))
    assert remote == {"https://tile.openstreetmap.org/{z}/{x}/{y}.png"}  # tiles only


def test_it_draws_every_mission_as_written_and_the_safety_net(boat_run):
    data = _page_data((boat_run / "plan.html").read_text())
    plan = json.loads((boat_run / "plan.json").read_text())
    sorties = plan["summary"]["campaign"]["sorties"]
    assert len(data["tracks"]) == len(sorties) > 1
    for track, sortie in zip(data["tracks"], sorties, strict=True):
        assert f"{track['name']}.waypoints" in sortie["files"]  # in the campaign's order
        written = read_mission(boat_run / f"{track['name']}.waypoints")
        expected = flown_positions(written.items)
        assert np.allclose(track["latlon"], expected, rtol=0, atol=1e-7)
        assert 0 < len(track["arrows"]) <= 6
        assert all(0 <= bearing < 360 for _lat, _lon, bearing in track["arrows"])
    assert len({t["colour"] for t in data["tracks"]}) == min(len(sorties), 10)
    assert len(data["sites"]) == len(plan["summary"]["campaign"]["sites"])
    assert data["fences"] and any(f["properties"]["inclusion"] for f in data["fences"])
    assert data["rally"] and data["lake"]["geometry"]["type"] == "MultiPolygon"
    assert len(data["passes"]["geometry"]["coordinates"]) == len(plan["passes"])


def test_the_summary_is_shown_escaped(boat_run):
    page = (boat_run / "plan.html").read_text()
    assert "verified coverage" in page and "reachable coverage" in page
    assert "<pre>" in page and "&lt;" not in page.split("<pre>")[0][-200:]
