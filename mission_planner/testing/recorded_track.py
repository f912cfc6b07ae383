"""Read back a ``track.geojson`` (as ``flown.outputs`` writes it) into a :class:`FlownTrack`.

The tracks ArduPilot SITL flew with our missions (``../shared/sitl_records``) come in that
format: one LineString per stretch, ``kind`` coverage (with its ``pass``) or transit, and the
stretch's time span. The file keeps no per-sample item number, so each sample gets the first
target of its pass (transit samples get 0): enough for the coverage figures and the pass
cross-track, which ask only which pass a sample was flown on. Times are spread evenly over
each stretch.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import shapely

from mission_planner.flown.legs import MissionGeometry
from mission_planner.flown.track import FlownTrack, ToXY

__all__ = ["pass_cross_track_m", "read_recorded_track"]


def read_recorded_track(path: Path, geometry: MissionGeometry, to_xy: ToXY) -> FlownTrack:
    """The recorded track in metres (``to_xy``: lon, lat -> x, y), samples tagged by pass."""
    features = json.loads(Path(path).read_text())["features"]
    first_target = {run.index: run.target_seqs[0] for run in geometry.passes}
    t, lon, lat, seq = [], [], [], []
    for f in features:
        coords = np.asarray(f["geometry"]["coordinates"], dtype=float)
        props = f["properties"]
        k = int(props.get("pass", 0)) if props.get("kind") == "coverage" else 0
        t += np.linspace(props["t_start_s"], props["t_end_s"], len(coords)).tolist()
        lon += coords[:, 0].tolist()
        lat += coords[:, 1].tolist()
        seq += [first_target.get(k, 0)] * len(coords)
    return FlownTrack.from_lonlat(
        np.array(t),
        np.array(lon),
        np.array(lat),
        to_xy,
        seq=np.array(seq),
        completed=True,
        end_reason="recorded",
    )


def pass_cross_track_m(
    geometry: MissionGeometry, track: FlownTrack, extend_m: float = 20.0
) -> dict[int, float]:
    """Per pass, the largest distance of a sample flown on it from its planned polyline, whose
    first and last legs run on ``extend_m`` past its ends: as ArduPilot's cross-track, from
    the line of the leg, so a boat still short of the pass start counts only its offset.

    The same measure for a recorded and a simulated track, so the two compare fairly
    (``MissionGeometry.cross_track`` needs the leg of every sample, which a file lacks).
    """
    k = geometry.pass_index(track.seq)
    out = {}
    for run in geometry.passes:
        on = k == run.index
        if not on.any() or len(run.xy_m) < 2:
            continue
        xy = np.array(run.xy_m, dtype=float)
        for end, inner in ((0, 1), (-1, -2)):
            d = xy[end] - xy[inner]
            n = float(np.hypot(*d))
            if n > 1e-9:
                xy[end] = xy[end] + d / n * extend_m
        pts = shapely.points(track.x_m[on], track.y_m[on])
        out[run.index] = float(shapely.distance(shapely.linestrings(xy), pts).max())
    return out
