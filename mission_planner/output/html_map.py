"""plan.html: the plan on a map a person can pan and zoom, in one file that works offline.

Leaflet 1.9.4 (BSD-2-Clause, ``vendor/leaflet``) and the plan's data are inlined, so the page
needs nothing from the network: OpenStreetMap tiles appear under the plan when online, and the
plan alone draws on a plain background when not. Drawn: the lake, the passes, each mission's
track as flown (its items, coloured by sortie, or by vehicle for a fleet) with direction
arrows, the launch sites, the fences and rally points, a scale bar and the printed summary.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Sequence
from importlib import resources
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiLineString, mapping

from mission_planner.coverage.verify import pass_lines
from mission_planner.mission.build import flown_positions

__all__ = ["plan_html"]

#: Matplotlib's tab10, as plan.png colours its sorties.
_COLOURS = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
)  # fmt: skip
#: Direction arrows per track, spread along it.
_ARROWS_PER_TRACK = 6
#: Decimal places of the degrees written (1e-7 degrees is about 1 cm).
_DIGITS = 7


def plan_html(
    plan: Any,
    missions: Sequence[Any],
    *,
    campaign: Any = None,
    net: Any = None,
    summary_text: str = "",
) -> str:
    """The page for ``plan`` (a Plan) and its written ``missions`` (PlannedMission values)."""
    fleet = len({m.vehicle_index for m in missions}) > 1
    data = {
        "lake": _geojson(plan.area.lonlat),
        "passes": _geojson(plan.area.geometry_to_lonlat(MultiLineString(pass_lines(plan.passes)))),
        "tracks": [_track(m, k, fleet) for k, m in enumerate(missions)],
        "sites": [] if campaign is None else [_site(s) for s in campaign.sites],
        "fences": [] if net is None else _fences(plan, net),
        "rally": [] if net is None else [[p.lat_deg, p.lon_deg] for s in net.sets for p in s.rally],
    }
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return _PAGE.format(
        title=html.escape(f"Coverage plan: {len(missions)} mission(s)"),
        css=_vendor("leaflet.css"),
        leaflet=_vendor("leaflet.js"),
        data=text,
        summary=html.escape(summary_text),
        script=_SCRIPT,
    )


def _vendor(name: str) -> str:
    return (resources.files("mission_planner.output") / "vendor" / "leaflet" / name).read_text(
        encoding="utf-8"
    )


def _geojson(geometry: Any) -> dict[str, Any]:
    rounded = shapely.set_precision(geometry, 10.0**-_DIGITS) if not geometry.is_empty else geometry
    return {"type": "Feature", "properties": {}, "geometry": mapping(rounded)}


def _track(planned: Any, k: int, fleet: bool) -> dict[str, Any]:
    latlon = [
        [round(a, _DIGITS), round(b, _DIGITS)] for a, b in flown_positions(planned.mission.items)
    ]
    colour = _COLOURS[(planned.vehicle_index if fleet else k) % len(_COLOURS)]
    return {
        "name": planned.stem,
        "colour": colour,
        "latlon": latlon,
        "arrows": _arrows(np.asarray(latlon, dtype=float)),
    }


def _arrows(latlon: np.ndarray) -> list[list[float]]:
    """[lat, lon, bearing (degrees clockwise from north)] at the middle of legs spread along
    the track, the longest legs of each stretch (where an arrow reads best)."""
    if len(latlon) < 2:
        return []
    a, b = latlon[:-1], latlon[1:]
    dy = b[:, 0] - a[:, 0]
    dx = (b[:, 1] - a[:, 1]) * np.cos(np.radians(a[:, 0]))
    length = np.hypot(dx, dy)
    out = []
    for stretch in np.array_split(np.arange(len(a)), min(_ARROWS_PER_TRACK, len(a))):
        k = int(stretch[np.argmax(length[stretch])])
        if length[k] <= 0:
            continue
        mid = (a[k] + b[k]) / 2
        bearing = math.degrees(math.atan2(dx[k], dy[k])) % 360.0
        out.append([round(mid[0], _DIGITS), round(mid[1], _DIGITS), round(bearing, 1)])
    return out


def _site(site: Any) -> dict[str, Any]:
    lon, lat = site.lonlat
    return {"name": f"site {site.index + 1}", "latlon": [lat, lon]}


def _fences(plan: Any, net: Any) -> list[dict[str, Any]]:
    out = []
    for fenced in net.sets:
        for zone in fenced.zones_xy:
            feature = _geojson(plan.area.geometry_to_lonlat(zone.shape))
            feature["properties"] = {"inclusion": bool(zone.inclusion)}
            out.append(feature)
    return out


_SCRIPT = """
const data = JSON.parse(document.getElementById("plan-data").textContent);
const map = L.map("map", {zoomSnap: 0.25});
L.tileLayer("https://tile.openstreetmap.org/{z}/{x}/{y}.png", {
  maxZoom: 19,
  attribution: "&copy; OpenStreetMap contributors (tiles online only)",
}).addTo(map);
const lake = L.geoJSON(data.lake, {
  style: {color: "#1d3557", weight: 1, fillColor: "#a8dadc", fillOpacity: 0.35},
}).addTo(map);
const passes = L.geoJSON(data.passes, {style: {color: "#457b9d", weight: 1, opacity: 0.5}});
const tracks = L.layerGroup();
for (const t of data.tracks) {
  L.polyline(t.latlon, {color: t.colour, weight: 2, className: "plan-track"})
    .bindTooltip(t.name).addTo(tracks);
  for (const [lat, lon, bearing] of t.arrows) {
    L.marker([lat, lon], {
      interactive: false,
      icon: L.divIcon({
        className: "plan-arrow",
        html: `<div style="transform: rotate(${bearing}deg); color: ${t.colour}">&#9650;</div>`,
        iconSize: [14, 14],
      }),
    }).addTo(tracks);
  }
}
tracks.addTo(map);
const fences = L.layerGroup();
for (const f of data.fences) {
  L.geoJSON(f, {style: {color: "#000", weight: 1, fill: false,
    dashArray: f.properties.inclusion ? null : "3 3"}}).addTo(fences);
}
if (data.fences.length <= 3) fences.addTo(map);  // one fence per sortie: off until asked for
const rally = L.layerGroup();
for (const p of data.rally) {
  L.circleMarker(p, {radius: 4, color: "#6a4c93", weight: 1, fillOpacity: 0.8})
    .bindTooltip("rally point").addTo(rally);
}
rally.addTo(map);
const sites = L.layerGroup();
for (const s of data.sites) {
  L.circleMarker(s.latlon, {radius: 7, color: "#e63946", weight: 2, fillOpacity: 0.9})
    .bindTooltip(s.name, {permanent: true, direction: "right"}).addTo(sites);
}
sites.addTo(map);
L.control.layers(null, {
  "lake": lake, "passes": passes, "missions": tracks, "fences": fences, "rally points": rally,
  "launch sites": sites,
}, {collapsed: false}).addTo(map);
L.control.scale({metric: true, imperial: false}).addTo(map);
map.fitBounds(lake.getBounds(), {padding: [20, 20]});
"""

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>{css}</style>
<style>
html, body {{ height: 100%; margin: 0; font-family: sans-serif; }}
#map {{ position: absolute; inset: 0 0 0 0; background: #eef2f3; }}
#summary {{ position: absolute; z-index: 1000; left: 10px; bottom: 30px; max-height: 30%;
  max-width: 46em; overflow: auto; background: rgba(255, 255, 255, 0.92); padding: 4px 8px;
  font-size: 11px; border-radius: 4px; }}
#summary pre {{ margin: 0; }}
.plan-arrow div {{ font-size: 12px; line-height: 14px; text-align: center; }}
</style>
</head>
<body>
<div id="map"></div>
<details id="summary" open><summary>summary</summary><pre>{summary}</pre></details>
<script type="application/json" id="plan-data">{data}</script>
<script>{leaflet}</script>
<script>{script}</script>
</body>
</html>
"""
