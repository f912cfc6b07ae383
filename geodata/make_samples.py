"""Regenerate the sample lakes shipped in geodata/ (seeded, so the outputs are reproducible).

    python geodata/make_samples.py

Shapes are built in metres around a real coordinate and written as lon/lat GeoJSON:
- sample_lake.geojson: a synthetic lake with a wavy shore and two islands (seed 7).
- thesis_wrap.geojson: a field wrapping around a region not to cover (a U around a bay).
- thesis_two_holes.geojson: a rectangular field with two holes.
The thesis fields are small (footprint-10 scale: about 200 m across) like the thesis's.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import shapely
from pyproj import Transformer
from shapely.geometry import Polygon, box, mapping
from shapely.geometry.polygon import orient

HERE = Path(__file__).resolve().parent


def _wavy_ring(
    rng: np.random.Generator, radius: float, n: int, harmonics: int, rough: float
) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    r = np.full(n, radius)
    for k in range(2, harmonics + 2):
        r += radius * rough / k * rng.normal() * np.cos(k * t + rng.uniform(0, 2 * math.pi))
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def sample_lake(seed: int = 7) -> Polygon:
    rng = np.random.default_rng(seed)
    outer = Polygon(_wavy_ring(rng, 900.0, 240, 12, 0.35)).buffer(0)
    islands = []
    for cx, cy, r in ((-250.0, 150.0, 110.0), (300.0, -200.0, 70.0)):
        ring = _wavy_ring(rng, r, 40, 4, 0.2) + (cx, cy)
        islands.append(Polygon(ring))
    lake = outer.difference(shapely.union_all(islands))
    return max(getattr(lake, "geoms", [lake]), key=lambda g: g.area)


def thesis_wrap() -> Polygon:
    """A U-shaped field around a bay that must not be covered (thesis-like test field 1)."""
    return box(0, 0, 200, 150).difference(box(60, 40, 140, 150))


def thesis_two_holes() -> Polygon:
    """A rectangle with two rectangular holes (thesis-like test field 2)."""
    return Polygon(
        [(0, 0), (220, 0), (220, 140), (0, 140)],
        [[(40, 40), (90, 40), (90, 100), (40, 100)], [(130, 30), (180, 30), (180, 80), (130, 80)]],
    )


def to_lonlat(poly: Polygon, lon0: float, lat0: float, epsg: int) -> Polygon:
    fwd = Transformer.from_crs(4326, epsg, always_xy=True)
    back = Transformer.from_crs(epsg, 4326, always_xy=True)
    x0, y0 = fwd.transform(lon0, lat0)
    moved = shapely.transform(
        poly, lambda xy: np.column_stack(back.transform(xy[:, 0] + x0, xy[:, 1] + y0))
    )
    return orient(moved, sign=1.0)


def write(name: str, poly: Polygon, title: str) -> None:
    geometry = mapping(shapely.set_precision(poly, 1e-7))
    doc = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"name": title, "generator": "geodata/make_samples.py"},
                "geometry": geometry,
            }
        ],
    }
    (HERE / name).write_text(json.dumps(doc) + "\n", encoding="utf-8")


def main() -> None:
    # Near Lake Murray, SC (UTM 17N); the thesis fields beside it.
    write(
        "sample_lake.geojson",
        to_lonlat(sample_lake(), -81.40, 34.25, 32617),
        "Sample Lake (synthetic, 2 islands)",
    )
    write(
        "thesis_wrap.geojson",
        to_lonlat(thesis_wrap(), -81.42, 34.27, 32617),
        "Thesis field: wraps around a bay",
    )
    write(
        "thesis_two_holes.geojson",
        to_lonlat(thesis_two_holes(), -81.42, 34.28, 32617),
        "Thesis field: two holes",
    )


if __name__ == "__main__":
    main()
