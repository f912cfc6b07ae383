"""The four sample environments of the blind-coverage system, generated (not drawn) in local metres.

Like the thesis's: an office-like maze of corridors with T-junctions, a large mostly empty room
with obstacles at its corners, a simple "brick" with two large holes and a cave-like outline
with irregular walls. Each is sized for the thesis's robot radius of 0.3 m and carries a
suggested start point (a point of the C-space boundary for r = 0.3 m, i.e. the robot's centre
touching a straight wall). ``python -m mission_planner.blind.environments geodata/blind``
rewrites the committed GeoJSON files; a test checks that they still match this generator.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon, box, mapping
from shapely.geometry.polygon import orient

from mission_planner.fileio import write_all_atomic

__all__ = ["ENVIRONMENTS", "SampleEnvironment", "environment", "to_geojson", "write_all"]

_COORD_DECIMALS = 3  # millimetres: the committed files are stable and exact to the generator


@dataclass(frozen=True)
class SampleEnvironment:
    """A generated environment: its polygon (metres, holes = obstacles) and a start point."""

    name: str
    description: str
    polygon: Polygon
    start_xy_m: tuple[float, float]


def _office() -> SampleEnvironment:
    """Corridors 2 m wide: an outer loop, a middle spine and cross corridors meeting in Ts."""
    w = 2.0
    parts = [
        box(0, 0, 20, w),  # south corridor
        box(0, 14 - w, 20, 14),  # north corridor
        box(0, 0, w, 14),  # west corridor
        box(20 - w, 0, 20, 14),  # east corridor
        box(0, 6, 20, 6 + w),  # middle spine: T-junctions with the west and east corridors
        box(6, 6, 6 + w, 14),  # north branches: Ts on the spine and on the north corridor
        box(13, 6, 13 + w, 14),
        box(9.5, 0, 9.5 + w, 8),  # south branch, staggered against the north ones
        box(6 + w, 9.5, 11, 9.5 + w),  # a dead-end stub off a north branch (a T)
        box(15, 3, 20, 3 + w),  # an east stub (a T with the east corridor)
    ]
    poly = shapely.union_all(parts)
    return SampleEnvironment(
        "office",
        "office-like maze: 2 m corridors, an outer loop, a spine and branches meeting in Ts",
        poly,
        (5.0, 0.3),
    )


def _open_room() -> SampleEnvironment:
    """A 20 m x 20 m hall, empty but for four obstacles at its corners (two touch the walls)."""
    room = box(0, 0, 20, 20)
    obstacles = [
        box(0, 0, 2.5, 2.0),  # notch in the south-west corner (touches both walls)
        box(17.0, 17.5, 20, 20),  # notch in the north-east corner
        box(16.8, 1.2, 18.6, 3.0),  # free-standing pillar near the south-east corner
        Polygon([(1.5, 16.5), (3.5, 16.0), (3.8, 18.2), (2.0, 18.6)]),  # a crate, north-west
    ]
    poly = room.difference(shapely.union_all(obstacles))
    return SampleEnvironment(
        "open_room",
        "large mostly empty 20 m x 20 m room with obstacles at its four corners",
        poly,
        (10.0, 0.3),
    )


def _brick() -> SampleEnvironment:
    """A 14 m x 7 m block with two large rectangular holes, like a brick (2 m webs)."""
    outer = box(0, 0, 14, 7)
    holes = [box(2, 2, 6, 5), box(8, 2, 12, 5)]
    poly = outer.difference(shapely.union_all(holes))
    return SampleEnvironment(
        "brick", "simple brick: a 14 m x 7 m block with two large holes", poly, (4.0, 0.3)
    )


def _blob(
    rng: np.random.Generator, centre: tuple[float, float], radius: float, n: int, rough: float
) -> Polygon:
    """A star-shaped irregular outline: a radius wobbling with a few random harmonics."""
    phi = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    rho = np.ones(n)
    for k in range(2, 9):
        rho += rough / k * rng.uniform(0.4, 1.0) * np.cos(k * phi + rng.uniform(0, 2 * math.pi))
    rho *= 1.0 + 0.06 * rng.uniform(-1.0, 1.0, n)  # the jagged vertices of a natural wall
    x = centre[0] + radius * rho * np.cos(phi)
    y = centre[1] + 0.7 * radius * rho * np.sin(phi)
    return Polygon(np.column_stack([x, y]))


def _cave() -> SampleEnvironment:
    """A natural cave: an irregular outline with one irregular rock pillar, from a fixed seed."""
    rng = np.random.default_rng(20130505)
    outer = _blob(rng, (8.0, 6.0), 7.0, 36, 0.35)
    pillar = _blob(rng, (9.5, 6.3), 1.2, 9, 0.25)
    poly = outer.difference(pillar)
    # A start on a wall: next to the middle of the longest wall.
    ring = np.asarray(poly.exterior.coords)
    k = int(np.argmax(np.hypot(*np.diff(ring, axis=0).T)))
    mid = 0.5 * (ring[k] + ring[k + 1])
    return SampleEnvironment(
        "cave",
        "natural cave-like outline with irregular walls and one rock pillar",
        poly,
        (float(mid[0]), float(mid[1])),
    )


ENVIRONMENTS: dict[str, Callable[[], SampleEnvironment]] = {
    "office": _office,
    "open_room": _open_room,
    "brick": _brick,
    "cave": _cave,
}


def _rounded(poly: Polygon) -> Polygon:
    """Round to millimetres and orient (exterior CCW) so the files are stable and valid."""
    snapped = shapely.set_precision(poly, 10.0**-_COORD_DECIMALS)
    # Rebuild from the coordinates: set_precision leaves a fixed precision model on the
    # geometry, and GEOS would then snap every later buffer (the C-space arcs!) to that grid.
    snapped = orient(shapely.normalize(snapped), sign=1.0)
    out = Polygon(snapped.exterior.coords, [ring.coords for ring in snapped.interiors])
    if not out.is_valid or out.geom_type != "Polygon":
        raise RuntimeError(f"generated environment is not one valid polygon: {out.geom_type}")
    return out


def environment(name: str) -> SampleEnvironment:
    """The generated environment ``name`` (one of ``ENVIRONMENTS``), rounded as committed."""
    try:
        make = ENVIRONMENTS[name]
    except KeyError:
        from mission_planner.errors import InvalidOption

        raise InvalidOption(
            f"unknown environment {name!r}; choose one of {', '.join(sorted(ENVIRONMENTS))}"
        ) from None
    env = make()
    start = _start_on_wall(_rounded(env.polygon), env.start_xy_m)
    return SampleEnvironment(env.name, env.description, _rounded(env.polygon), start)


def _start_on_wall(poly: Polygon, near: tuple[float, float]) -> tuple[float, float]:
    """The suggested start: the point at 0.3 m from the walls nearest to ``near``, rounded."""
    ring = poly.buffer(-0.3, quad_segs=32).boundary
    pt = ring.interpolate(ring.project(shapely.Point(near)))
    return (round(pt.x, _COORD_DECIMALS), round(pt.y, _COORD_DECIMALS))


def to_geojson(env: SampleEnvironment) -> dict:
    """A FeatureCollection in local metres, marked so loaders do not take it for lon/lat."""
    return {
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": "local"}},
        "features": [
            {
                "type": "Feature",
                "properties": {
                    "name": env.name,
                    "description": env.description,
                    "units": "m",
                    "crs": "local",
                    "start_xy_m": list(env.start_xy_m),
                    "suggested_radius_m": 0.3,
                    "generator": "mission_planner.blind.environments",
                },
                "geometry": mapping(env.polygon),
            }
        ],
    }


def _dumps(doc: dict) -> str:
    return json.dumps(doc, indent=1) + "\n"


def write_all(folder: str | os.PathLike[str]) -> list[Path]:
    """Write every environment to ``folder/<name>.geojson`` atomically; returns the paths."""
    out = Path(folder)
    return write_all_atomic(
        (out / f"{name}.geojson", _dumps(to_geojson(environment(name))).encode("utf-8"))
        for name in ENVIRONMENTS
    )


if __name__ == "__main__":  # pragma: no cover - the committed files are made this way
    for p in write_all(sys.argv[1] if len(sys.argv) > 1 else "geodata/blind"):
        print(p)
