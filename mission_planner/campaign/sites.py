"""Launch sites: given ones checked and snapped into the water, or one chosen by the planner.

A site is given in lon/lat. One more than ``MAX_SITE_OFFSET_M`` from the lake is refused (a
typo, or latitude and longitude swapped, would otherwise move a boat ramp by thousands of km);
when the swapped reading would be near the lake, the error names both. A boat's site (and a
fenced plane's) is snapped into the water its transits keep to, and the move is reported; a
free plane launches from the field as given, which may be on land.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely.geometry import Point
from shapely.ops import nearest_points

from mission_planner.boat.water import inside_point
from mission_planner.campaign.types import LaunchSite
from mission_planner.errors import InvalidOption
from mission_planner.geo import Area

__all__ = ["MAX_SITE_OFFSET_M", "candidate_points", "site_from_xy", "sites_from_lonlat"]

#: The farthest a launch site may be from the lake's shore (a ramp up a creek, a field nearby).
MAX_SITE_OFFSET_M = 3000.0
#: How much farther than the lake a site may be from the water the campaign works (a boat's
#: routing water, a turning clearance inside the shore margin) before it is taken for a site
#: on other water: a narrows or a dam between them.
MAX_WATER_OFFSET_M = 1000.0
#: How many shore points the planner tries when no site is given.
CANDIDATES = 8


def sites_from_lonlat(
    area: Area,
    lonlats: Sequence[tuple[float, float]],
    water: object | None,
    depth_m: float = 0.0,
) -> tuple[LaunchSite, ...]:
    """The given sites, checked against the lake and snapped into ``water`` (a Polygon, the
    water the transits' mesh covers: ``WaterTransits.mesh_water``) when there is one."""
    sites = []
    for k, (lon, lat) in enumerate(lonlats):
        where = f"launch site {k + 1} ({lon:g},{lat:g})"
        if not (-180 <= lon <= 180 and -90 <= lat <= 90):
            raise InvalidOption(f"{where} is not a LON,LAT position in degrees")
        off = _offset_m(area, lon, lat)
        if off > MAX_SITE_OFFSET_M:
            raise InvalidOption(_far_message(area, where, lon, lat, off))
        x, y = area.from_lonlat_xy(np.array([lon]), np.array([lat]))
        xy = (float(x[0]), float(y[0]))
        site = site_from_xy(area, k, xy, water, given=True, depth_m=depth_m)
        if site.moved_m > off + MAX_WATER_OFFSET_M:
            raise InvalidOption(
                f"{where} is {site.moved_m / 1000:.1f} km from the water this campaign works "
                f"(the water of the plan's start), though {off / 1000:.1f} km from the lake: "
                "it is on water cut off from it. Plan that water on its own, with this site "
                "as --start (or first --launch)"
            )
        sites.append(site)
    return tuple(sites)


def site_from_xy(
    area: Area,
    index: int,
    xy: tuple[float, float],
    water: object | None,
    *,
    given: bool,
    depth_m: float = 0.0,
) -> LaunchSite:
    """A site at ``xy`` (metres), snapped into ``water`` if there is one, ``depth_m`` inside
    its edge where the water is that wide: a boat turns onto its first pass from there, and
    back onto the site at the end, in any direction."""
    snapped = xy if water is None else _into_water(water, xy, depth_m)
    lon, lat = area.to_lonlat(np.array([snapped[0]]), np.array([snapped[1]]))
    moved = math.hypot(snapped[0] - xy[0], snapped[1] - xy[1])
    return LaunchSite(index, snapped, (float(lon[0]), float(lat[0])), moved, given)


def _into_water(water: object, xy: tuple[float, float], depth_m: float) -> tuple[float, float]:
    edge = inside_point(water, Point(xy))
    if depth_m <= 0:
        return edge
    deep = water.buffer(-depth_m)  # type: ignore[attr-defined]
    if deep.is_empty:
        return edge
    inner = inside_point(deep, Point(edge)) if deep.geom_type == "Polygon" else None
    if inner is None:
        p = nearest_points(deep, Point(edge))[0]
        inner = (float(p.x), float(p.y))
    # Deeper only nearby: not across the lake to a wider part of it.
    return inner if math.dist(inner, edge) <= 4 * depth_m else edge


def candidate_points(area: Area, centres: np.ndarray) -> list[tuple[float, float]]:
    """Shore points nearest each of ``centres`` (n, 2): where the planner tries a launch."""
    shore = area.polygon.boundary
    out = []
    for cx, cy in centres:
        p = nearest_points(shore, Point(cx, cy))[0]
        out.append((float(p.x), float(p.y)))
    return out


def _offset_m(area: Area, lon: float, lat: float) -> float:
    x, y = area.from_lonlat_xy(np.array([lon]), np.array([lat]))
    value = float(area.polygon.distance(Point(float(x[0]), float(y[0]))))
    return value if math.isfinite(value) else math.inf


def _far_message(area: Area, where: str, lon: float, lat: float, off: float) -> str:
    far = "very far" if not math.isfinite(off) or off > 1e7 else f"{off / 1000:.1f} km"
    text = f"{where} is {far} from the lake (at most {MAX_SITE_OFFSET_M / 1000:g} km allowed)"
    if -90 <= lon <= 90 and -180 <= lat <= 180:
        swapped = _offset_m(area, lat, lon)
        if swapped <= MAX_SITE_OFFSET_M:
            return (
                f"{text}; read as LAT,LON instead ({lat:g},{lon:g}) it is "
                f"{swapped / 1000:.1f} km from it: give sites as LON,LAT"
            )
    return text + "; give sites as LON,LAT in degrees, near the shore"
