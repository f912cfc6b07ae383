"""The as-flown report: achieved against planned coverage, cross-track, time and the shore.

One function, :func:`flown_report`, serves every source of a track (the simulated vehicle, the
flying mock, ArduPilot SITL), so their figures mean the same thing:

* planned coverage: area(lake ∩ buffer(the mission's pass legs, w/2)) / area(lake);
* achieved coverage: area(lake ∩ buffer(the track while on passes, w/2)) / area(lake);
* per pass: the share of its planned strip (lake ∩ buffer(pass legs, w/2)) that its own flown
  part covers; a pass is *lost* when that share is below ``1 - loss_threshold``;
* cross-track error of the samples from their leg (passes, and all legs);
* for boats: the closest the track comes to the shore (negative: on land) and how much of it
  runs outside the water, beside the same for the mission's own legs.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.errors import InvalidOption
from mission_planner.flown.legs import MissionGeometry
from mission_planner.flown.track import FlownTrack

__all__ = ["FlownReport", "PassFigures", "flown_report", "format_report", "pass_polylines"]

_QUAD_SEGS = 16
# Flown polylines are thinned to this before buffering: far below any swath, and it keeps
# buffering a 10^5-sample track cheap.
_SIMPLIFY_M = 0.05


@dataclass(frozen=True)
class PassFigures:
    """One pass as planned and as flown (lengths in metres, coverage as a fraction)."""

    index: int
    start_seq: int
    end_seq: int
    planned_length_m: float
    flown_length_m: float
    strip_coverage: float
    xtrack_max_m: float
    xtrack_mean_m: float
    lost: bool


@dataclass(frozen=True)
class FlownReport:
    """Figures of one flight; see the module docstring for what each means."""

    vehicle: str
    swath_width_m: float
    completed: bool
    end_reason: str
    time_s: float
    track_length_m: float
    items: int
    marker: str
    planned_coverage: float
    achieved_coverage: float
    xtrack_max_m: float
    xtrack_mean_m: float
    xtrack_max_all_m: float
    loss_threshold: float
    passes: tuple[PassFigures, ...]
    min_shore_distance_m: float | None = None
    outside_water_m: float | None = None
    planned_outside_water_m: float | None = None

    @property
    def achieved_over_planned(self) -> float:
        """Achieved coverage as a share of the planned coverage."""
        return self.achieved_coverage / self.planned_coverage if self.planned_coverage else 0.0

    @property
    def lost_passes(self) -> tuple[PassFigures, ...]:
        """Passes whose own strip lost more than ``loss_threshold``."""
        return tuple(p for p in self.passes if p.lost)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready figures (passes as a list of dicts, NaN as None)."""
        d = asdict(self)
        d["achieved_over_planned"] = self.achieved_over_planned
        d["lost_passes"] = [p.index for p in self.lost_passes]
        return _no_nan(d)


def _no_nan(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _no_nan(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_no_nan(x) for x in v]
    return v


def pass_polylines(geometry: MissionGeometry, track: FlownTrack) -> list[tuple[int, np.ndarray]]:
    """(pass index, (k, 2) polyline) for every stretch of consecutive samples on one pass.

    The vehicle reached the pass's first and last waypoints somewhere between two samples;
    each stretch is extended to the midpoints with its neighbours (unbiased on average), and a
    pass flown entirely between two samples gets the midpoint of that gap.
    """
    k = geometry.pass_index(track.seq)
    n = len(k)
    if not n:
        return []
    xy = track.xy_m
    change = np.flatnonzero(np.diff(k)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [n]])
    out = []
    seen = set()
    for a, b in zip(starts, ends, strict=True):
        if k[a] == 0:
            continue
        pieces = [xy[a:b]]
        if a > 0:
            pieces.insert(0, 0.5 * (xy[a - 1] + xy[a])[None, :])
        if b < n:
            pieces.append(0.5 * (xy[b - 1] + xy[b])[None, :])
        out.append((int(k[a]), np.concatenate(pieces)))
        seen.add(int(k[a]))
    seq = track.seq
    for run in geometry.passes:
        if run.index in seen:
            continue
        gap = np.flatnonzero((seq[:-1] <= run.start_seq) & (seq[1:] > run.end_seq))
        if gap.size:
            i = int(gap[0])
            out.append((run.index, 0.5 * (xy[i] + xy[i + 1])[None, :]))
    return out


def _line(xy: np.ndarray) -> BaseGeometry:
    if xy.shape[0] == 1:
        return shapely.points(xy[0])
    return LineString(xy)


def _buffered(lines: list[np.ndarray], half_width: float) -> BaseGeometry:
    if not lines:
        return Polygon()
    geoms = [shapely.simplify(_line(xy), _SIMPLIFY_M) for xy in lines]
    return shapely.buffer(shapely.union_all(geoms), half_width, quad_segs=_QUAD_SEGS)


def flown_report(
    geometry: MissionGeometry,
    track: FlownTrack,
    lake: Polygon | MultiPolygon,
    swath_width_m: float,
    *,
    vehicle: str,
    loss_threshold: float = 0.05,
) -> FlownReport:
    """The figures of ``track`` flown over ``lake`` (metres, the original outline).

    ``vehicle`` "boat" adds the shore figures. ``loss_threshold`` (a fraction) is how much of
    its strip a pass may miss before it is reported as lost.
    """
    if not (math.isfinite(swath_width_m) and swath_width_m > 0):
        raise InvalidOption(f"--swath-width must be > 0 m, got {swath_width_m}")
    if not 0 <= loss_threshold < 1:
        raise InvalidOption(f"the loss threshold must be 0..100 %, got {100 * loss_threshold:g}")
    if len(track) == 0:
        raise InvalidOption("the flight recorded no position: nothing to report")
    half = swath_width_m / 2.0
    lake_area = float(lake.area)
    planned_cover = _buffered([p.xy_m for p in geometry.passes], half)
    planned = float(shapely.intersection(lake, planned_cover).area) / lake_area
    flown = pass_polylines(geometry, track)
    achieved_cover = _buffered([xy for _, xy in flown], half)
    achieved = float(shapely.intersection(lake, achieved_cover).area) / lake_area

    xtrack, _ = geometry.cross_track(track)
    on_pass = geometry.pass_index(track.seq) > 0
    finite = np.isfinite(xtrack)
    absx = np.abs(xtrack)
    pass_x = absx[on_pass & finite]
    all_x = absx[finite]

    by_pass: dict[int, list[np.ndarray]] = {}
    for k, xy in flown:
        by_pass.setdefault(k, []).append(xy)
    k_of_sample = geometry.pass_index(track.seq)
    figures = []
    strips = shapely.intersection(
        shapely.buffer(
            np.array([LineString(p.xy_m) for p in geometry.passes], dtype=object),
            half,
            quad_segs=_QUAD_SEGS,
        ),
        lake,
    )
    for run, strip in zip(geometry.passes, strips, strict=True):
        pieces = by_pass.get(run.index, [])
        strip_area = float(strip.area)
        if strip_area <= 0:
            share = 1.0
        elif pieces:
            share = float(shapely.intersection(strip, _buffered(pieces, half)).area) / strip_area
        else:
            share = 0.0
        xs = absx[(k_of_sample == run.index) & finite]
        figures.append(
            PassFigures(
                index=run.index,
                start_seq=run.start_seq,
                end_seq=run.end_seq,
                planned_length_m=run.length_m,
                flown_length_m=float(sum(_polyline_length(xy) for xy in pieces)),
                strip_coverage=share,
                xtrack_max_m=float(xs.max()) if xs.size else math.nan,
                xtrack_mean_m=float(xs.mean()) if xs.size else math.nan,
                lost=share < 1.0 - loss_threshold,
            )
        )
    shore: dict[str, float | None] = {}
    if vehicle == "boat":
        shore = _shore_figures(lake, track, geometry)
    return FlownReport(
        vehicle=vehicle,
        swath_width_m=swath_width_m,
        completed=track.completed,
        end_reason=track.end_reason,
        time_s=track.duration_s,
        track_length_m=track.length_m,
        items=len(geometry.items),
        marker=geometry.marker,
        planned_coverage=planned,
        achieved_coverage=achieved,
        xtrack_max_m=float(pass_x.max()) if pass_x.size else math.nan,
        xtrack_mean_m=float(pass_x.mean()) if pass_x.size else math.nan,
        xtrack_max_all_m=float(all_x.max()) if all_x.size else math.nan,
        loss_threshold=loss_threshold,
        passes=tuple(figures),
        **shore,
    )


def _polyline_length(xy: np.ndarray) -> float:
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if xy.shape[0] > 1 else 0.0


def _shore_figures(
    lake: Polygon | MultiPolygon, track: FlownTrack, geometry: MissionGeometry
) -> dict[str, float | None]:
    """Closest approach to the shore (negative on land) and lengths outside the water."""
    x, y = track.x_m, track.y_m
    inside = shapely.contains_xy(lake, x, y)
    segments = _boundary_segments(lake)
    tree = shapely.STRtree(segments)
    _, dist = tree.query_nearest(shapely.points(x, y), return_distance=True, all_matches=False)
    signed = np.where(inside, dist, -dist)
    flown_line = shapely.simplify(_line(track.xy_m), _SIMPLIFY_M)
    planned_line = _line(geometry.planned_polyline())
    return {
        "min_shore_distance_m": float(signed.min()),
        "outside_water_m": float(shapely.difference(flown_line, lake).length),
        "planned_outside_water_m": float(shapely.difference(planned_line, lake).length),
    }


def _boundary_segments(lake: Polygon | MultiPolygon) -> np.ndarray:
    """Every shoreline edge (outer shores and islands) as its own two-point LineString."""
    polys = lake.geoms if isinstance(lake, MultiPolygon) else [lake]
    pieces = []
    for poly in polys:
        for ring in (poly.exterior, *poly.interiors):
            c = np.asarray(ring.coords)[:, :2]
            pieces.append(np.stack([c[:-1], c[1:]], axis=1))
    pairs = np.concatenate(pieces)
    return shapely.linestrings(pairs)


def format_report(report: FlownReport, *, source: str = "") -> str:
    """The report as an aligned two-column table; ``source`` says what flew (first row)."""
    r = report
    rows: list[tuple[str, str]] = []
    if source:
        rows.append(("flown by", source))
    status = "completed" if r.completed else "did NOT finish"
    rows.append(
        (
            "flight",
            f"{status} ({r.end_reason}) in {r.time_s / 3600:.2f} h, "
            f"{r.track_length_m / 1000:.2f} km flown",
        )
    )
    rows.append(
        (
            "planned coverage",
            f"{100 * r.planned_coverage:.3f} %  ({len(r.passes)} passes marked by {r.marker}, "
            f"{r.items} items)",
        )
    )
    rows.append(
        (
            "achieved coverage",
            f"{100 * r.achieved_coverage:.3f} %  "
            f"({100 * r.achieved_over_planned:.2f} % of planned)",
        )
    )
    rows.append(
        (
            "cross-track error",
            f"on passes max {_m(r.xtrack_max_m)}, mean {_m(r.xtrack_mean_m)}; "
            f"all legs max {_m(r.xtrack_max_all_m)}",
        )
    )
    if r.min_shore_distance_m is not None:
        d = r.min_shore_distance_m
        where = f"closest {d:.1f} m from the shore" if d >= 0 else f"reaches {-d:.1f} m ON LAND"
        rows.append(
            (
                "shore",
                f"{where}; "
                f"{r.outside_water_m:.0f} m of track outside the water "
                f"(the mission's own legs: {r.planned_outside_water_m:.0f} m)",
            )
        )
    lost = r.lost_passes
    keep = 100 * (1 - r.loss_threshold)
    if not lost:
        rows.append(("passes lost", f"none below {keep:g} % of their strip"))
    else:
        listed = ", ".join(f"{p.index} ({100 * p.strip_coverage:.1f} %)" for p in lost[:20])
        more = f" and {len(lost) - 20} more" if len(lost) > 20 else ""
        rows.append(
            (
                "passes lost",
                f"{len(lost)} of {len(r.passes)} below {keep:g} % of their strip: {listed}{more}",
            )
        )
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _m(v: float) -> str:
    return "-" if not math.isfinite(v) else f"{v:.2f} m"
