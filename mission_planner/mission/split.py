"""Split one long path into sorties: each starts and ends at the launch point, within the limits.

A sortie flies a transit out to where the previous one stopped, a chunk of the path, and comes
back. Chunks share their boundary vertex, so nothing of the path is skipped. How the vehicle gets
out and back is a strategy: "straight" (a plane; ArduPilot's own RTL flies straight home too),
or a callable ``transit(from_xy, to_xy) -> (k, 2) polyline`` in metres, which is how a caller
that knows the water (the lake polygon) keeps a boat's transits off the shore and islands.
Retracing the tour itself is no option: on a closed tour, out and back along it is the whole tour.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np

from mission_planner.coverage.types import TRANSIT, Kind, Path
from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.mission.build import (
    ToLonLat,
    TrackPoints,
    build_items,
    mission_length_m,
    track_points,
)
from mission_planner.mission.profiles import VehicleProfile
from mission_planner.mission.types import Mission, MissionItem

__all__ = ["TRANSITS", "TransitFn", "split_mission"]

TransitFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
TRANSITS: tuple[str, ...] = ("straight",)


def split_mission(
    path: Path,
    to_lonlat: ToLonLat,
    profile: VehicleProfile,
    *,
    home_lonlat: tuple[float, float],
    arc_tolerance_m: float = 0.3,
    camera_trigger_m: float | None = None,
    max_items: int | None = None,
    max_length_m: float | None = None,
    transit: Literal["straight"] | TransitFn = "straight",
    land_heading_deg: float | None = None,
    home_alt_m: float = 0.0,
    pass_markers: bool = False,
) -> list[Mission]:
    """Sorties covering ``path`` in order, each within ``max_items`` and ``max_length_m``.

    The launch point is the path's start (metres) and ``home_lonlat`` in degrees. A path that
    fits in one sortie comes back as a one-element list. With "straight" transit a boat's way
    out may cross land where the shore is concave or an island lies between; pass a
    water-aware ``transit`` then. Raises InfeasiblePlan when not even one leg of the path fits
    a sortie.
    """
    limit = profile.max_items if max_items is None else max_items
    if limit < 2:
        raise InvalidOption(f"--max-items must be >= 2, got {limit}")
    if max_length_m is not None and not (math.isfinite(max_length_m) and max_length_m > 0):
        raise InvalidOption(f"--max-length must be > 0 m, got {max_length_m}")
    transit_fn = _transit_strategy(transit)
    pts = track_points(path, arc_tolerance_m)
    n = len(pts)
    launch = pts.xy_m[0]
    closed = bool(np.hypot(*(pts.xy_m[-1] - launch)) <= profile.acceptance_radius_m)
    ctx = _Ctx(pts, launch, closed, transit_fn)

    def build(a: int, b: int) -> tuple[list[MissionItem], float]:
        sortie = ctx.sortie(a, b)
        items = build_items(
            sortie,
            to_lonlat,
            profile,
            home_lonlat=home_lonlat,
            camera_trigger_m=camera_trigger_m,
            land_heading_deg=land_heading_deg,
            final_heading_rad=path.end.heading_rad if b == n - 1 else None,
            home_alt_m=home_alt_m,
            pass_markers=pass_markers,
        )
        return items, mission_length_m(items)

    def fits(a: int, b: int) -> list[MissionItem] | None:
        if b - a >= limit:  # home and vertices a + 1..b are items: too many, not built
            return None  # (a whole reservoir's path can hold more than MAVLink's 65,536)
        items, length = build(a, b)
        if len(items) > limit:
            return None
        if max_length_m is not None and length > max_length_m:
            return None
        return items

    whole = fits(0, n - 1)
    if whole is not None:
        return [_mission(whole, profile, home_alt_m)]

    missions: list[Mission] = []
    a = 0
    while a < n - 1:
        best_b, best_items = _furthest_fit(a, n - 1, fits)
        if best_items is None:
            _explain_infeasible(a, build, limit, max_length_m, arc_tolerance_m)
        if best_b < n - 1:
            cut = _preferred_cut(pts, a, best_b)
            if cut != best_b:
                cut_items = fits(a, cut)
                if cut_items is not None:
                    best_b, best_items = cut, cut_items
        assert best_items is not None
        missions.append(_mission(best_items, profile, home_alt_m))
        a = best_b
    return missions


class _Ctx:
    """The pieces every candidate sortie is assembled from (kept together to avoid globals)."""

    def __init__(
        self,
        pts: TrackPoints,
        launch: np.ndarray,
        closed: bool,
        transit_fn: Callable[[_Ctx, int, bool], np.ndarray],
    ) -> None:
        self.pts, self.launch, self.closed = pts, launch, closed
        self.transit_fn = transit_fn

    def sortie(self, a: int, b: int) -> TrackPoints:
        """Track launch -> vertex a -> ... -> vertex b (-> launch along the transit).

        With the built-in straight transit the way home is left to the end action (RTL, hold
        and land all fly straight to home), so it adds no items.
        """
        pts = self.pts
        if a == 0:
            parts = [pts.xy_m[:1]]
            kinds: list[Kind] = []
        else:
            way = self.transit_fn(self, a, True)
            parts = [way]
            kinds = [TRANSIT] * (len(way) - 1)
        parts.append(pts.xy_m[a + 1 : b + 1])
        kinds += [k for k in pts.kind_in[a + 1 : b + 1] if k is not None]
        if not (b == len(pts) - 1 and self.closed) and self.transit_fn is not _straight:
            # A routed way home becomes waypoints; the straight one is the end action's.
            back = self.transit_fn(self, b, False)
            parts.append(back[1:])
            kinds += [TRANSIT] * (len(back) - 1)
        xy = np.concatenate(parts)
        return TrackPoints(xy, (None, *kinds), (*kinds, None))


def _straight(ctx: _Ctx, i: int, outbound: bool) -> np.ndarray:
    """Launch and vertex i, joined directly."""
    v = ctx.pts.xy_m[i]
    return np.array([ctx.launch, v]) if outbound else np.array([v, ctx.launch])


def _custom(fn: TransitFn) -> Callable[[_Ctx, int, bool], np.ndarray]:
    def run(ctx: _Ctx, i: int, outbound: bool) -> np.ndarray:
        v = ctx.pts.xy_m[i]
        a, b = (ctx.launch, v) if outbound else (v, ctx.launch)
        line = np.asarray(fn(a.copy(), b.copy()), dtype=float)
        if line.ndim != 2 or line.shape[1] != 2 or len(line) < 2:
            raise InvalidOption("a transit function must return a (k >= 2, 2) polyline")
        return line

    return run


def _transit_strategy(transit: str | TransitFn) -> Callable[[_Ctx, int, bool], np.ndarray]:
    if callable(transit):
        return _custom(transit)
    if transit == "straight":
        return _straight
    raise InvalidOption(f"unknown transit {transit!r}; choose one of {', '.join(TRANSITS)}")


def _furthest_fit(
    a: int, last: int, fits: Callable[[int, int], list[MissionItem] | None]
) -> tuple[int, list[MissionItem] | None]:
    """Largest b in (a, last] whose sortie fits: doubling, then bisection (each probe built)."""
    first = fits(a, a + 1)
    if first is None:
        return a + 1, None
    good_b, good_items = a + 1, first
    step = 1
    bad_b = None
    while bad_b is None:
        step *= 2
        b = min(a + step, last)
        items = fits(a, b)
        if items is None:
            bad_b = b
        else:
            good_b, good_items = b, items
            if b == last:
                return good_b, good_items
    while bad_b - good_b > 1:
        mid = (good_b + bad_b) // 2
        items = fits(a, mid)
        if items is None:
            bad_b = mid
        else:
            good_b, good_items = mid, items
    return good_b, good_items


def _preferred_cut(pts: TrackPoints, a: int, b: int) -> int:
    """Cut at the last pass boundary in the second half of (a, b], else at b itself."""
    lo = a + max(1, (b - a) // 2)
    for i in range(b, lo - 1, -1):
        if pts.kind_in[i] != pts.kind_out[i]:
            return i
    return b


def _explain_infeasible(
    a: int,
    build: Callable[[int, int], tuple[list[MissionItem], float]],
    limit: int,
    max_length_m: float | None,
    arc_tolerance_m: float,
) -> None:
    items, length = build(a, a + 1)
    if len(items) > limit:
        raise InfeasiblePlan(
            f"cannot split: the trip out to path vertex {a + 1} and back alone needs "
            f"{len(items)} items, more than --max-items {limit}; raise --max-items, use a "
            f"coarser --arc-tolerance (now {arc_tolerance_m:g} m), or a straight transit"
        )
    raise InfeasiblePlan(
        f"cannot split: the sortie out to path vertex {a + 1} and back is {length:.0f} m, "
        f"longer than --max-length {max_length_m:.0f} m; raise --max-length or launch closer"
    )


def _mission(items: list[MissionItem], profile: VehicleProfile, home_alt_m: float) -> Mission:
    return Mission(
        items=tuple(items),
        vehicle=profile.name,
        home_lat_deg=items[0].x,
        home_lon_deg=items[0].y,
        home_alt_m=home_alt_m,
        speed_m_s=profile.speed_m_s,
    )
