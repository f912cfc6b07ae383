"""The as-flown files: ``track.geojson`` (lon/lat) and ``flown.png`` (planned against flown).

Both are built in memory; callers write them with ``fileio.OutputSet`` (all or nothing, no
silent overwrite), as ``plan`` does.
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.flown.legs import MissionGeometry
from mission_planner.flown.report import FlownReport
from mission_planner.flown.track import FlownTrack

__all__ = ["FLOWN_FILES", "flown_files", "plot_flown", "track_feature_collection"]

FLOWN_FILES = ("track.geojson", "flown.png")
ToLonLat = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def _runs(geometry: MissionGeometry, track: FlownTrack) -> list[tuple[int, int, int]]:
    """(pass index or 0, first sample, end sample) for each stretch; neighbours share a sample."""
    k = geometry.pass_index(track.seq)
    if not len(k):
        return []
    change = np.flatnonzero(np.diff(k)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(k)]])
    out = []
    for a, b in zip(starts, ends, strict=True):
        lo = a - 1 if a > 0 and k[a] == 0 else a  # transit joins the previous sample
        hi = b + 1 if b < len(k) and k[a] == 0 else b  # and the next
        out.append((int(k[a]), int(lo), int(hi)))
    return out


def track_feature_collection(
    geometry: MissionGeometry, track: FlownTrack, to_lonlat: ToLonLat
) -> dict[str, Any]:
    """LineStrings in lon/lat: ``kind`` "coverage" (with ``pass``) while on a pass, else
    "transit"; each with its time span and length."""
    features = []
    for k, a, b in _runs(geometry, track):
        xy = track.xy_m[a:b]
        if xy.shape[0] == 1:
            xy = np.vstack([xy, xy])
        lon, lat = to_lonlat(xy[:, 0], xy[:, 1])
        coords = np.round(np.column_stack([lon, lat]), 8).tolist()
        props: dict[str, Any] = {
            "kind": "coverage" if k else "transit",
            "t_start_s": round(float(track.t_s[a]), 3),
            "t_end_s": round(float(track.t_s[b - 1]), 3),
            "length_m": round(float(np.hypot(*np.diff(xy, axis=0).T).sum()), 3),
        }
        if k:
            props["pass"] = k
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": coords},
                "properties": props,
            }
        )
    return {"type": "FeatureCollection", "features": features}


def plot_flown(
    lake: Polygon | MultiPolygon,
    geometry: MissionGeometry,
    track: FlownTrack,
    report: FlownReport,
    *,
    epsg: int | None = None,
    dpi: int = 150,
) -> bytes:
    """PNG: the lake, the planned passes, the flown track, and the passes that lost coverage."""
    fig, ax = plt.subplots(figsize=(10, 8))
    polys = lake.geoms if isinstance(lake, MultiPolygon) else [lake]
    for poly in polys:
        ax.fill(*poly.exterior.xy, color="#cfe8fb", zorder=0)
        ax.plot(*poly.exterior.xy, color="#2a6f97", lw=0.5, zorder=1)
        for hole in poly.interiors:
            ax.fill(*hole.xy, color="#d9c9a3", zorder=1)
            ax.plot(*hole.xy, color="#7f6a3c", lw=0.5, zorder=1)
    lost = {p.index for p in report.lost_passes}
    planned = [p.xy_m for p in geometry.passes if p.index not in lost]
    lost_lines = [p.xy_m for p in geometry.passes if p.index in lost]
    ax.add_collection(LineCollection(planned, colors="#8d99ae", linewidths=2.5, zorder=2))
    ax.add_collection(LineCollection(lost_lines, colors="#e63946", linewidths=3.0, zorder=2))
    cover, transit = [], []
    for k, a, b in _runs(geometry, track):
        (cover if k else transit).append(track.xy_m[a:b])
    ax.add_collection(LineCollection(transit, colors="#f4a261", linewidths=0.6, zorder=3))
    ax.add_collection(LineCollection(cover, colors="#1d3557", linewidths=0.8, zorder=4))
    hx, hy = geometry.home_xy
    ax.plot(hx, hy, marker="*", color="#e63946", ms=14, zorder=5, ls="none")
    ax.set_aspect("equal")
    ax.autoscale_view()
    status = "completed" if report.completed else "did not finish"
    ax.set_title(
        f"{report.vehicle} as flown ({status}): coverage {100 * report.achieved_coverage:.2f} % "
        f"of the lake (planned {100 * report.planned_coverage:.2f} %), "
        f"{len(lost)} of {len(report.passes)} passes lost",
        fontsize=10,
    )
    ax.set_xlabel(f"easting m (EPSG:{epsg})" if epsg else "easting m")
    ax.set_ylabel("northing m")
    ax.plot([], [], color="#8d99ae", lw=2.5, label="planned pass")
    ax.plot([], [], color="#e63946", lw=3.0, label="pass that lost coverage")
    ax.plot([], [], color="#1d3557", label="flown on a pass")
    ax.plot([], [], color="#f4a261", label="flown between passes")
    ax.plot([], [], marker="*", color="#e63946", ls="none", label="home")
    ax.legend(loc="best", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def flown_files(
    lake: Polygon | MultiPolygon,
    geometry: MissionGeometry,
    track: FlownTrack,
    report: FlownReport,
    to_lonlat: ToLonLat,
    *,
    epsg: int | None = None,
) -> dict[str, bytes]:
    """``{"track.geojson": ..., "flown.png": ...}``, ready for an OutputSet."""
    doc = track_feature_collection(geometry, track, to_lonlat)
    return {
        "track.geojson": (json.dumps(doc, allow_nan=False) + "\n").encode("utf-8"),
        "flown.png": plot_flown(lake, geometry, track, report, epsg=epsg),
    }
