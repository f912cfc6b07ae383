"""The safety net of a plan's missions: the fence the autopilot enforces, and its rally points.

``plan_safety_net(result, missions, FenceOptions())`` runs on missions built and checked
(:func:`mission_planner.missions.plan_missions` calls it with ``MissionOptions.geofence``),
on the tracks the autopilot will drive (straight from item to item, home again):

* a boat's inclusion polygon lies inside the lake by the fence margin (default half the
  shore margin) and holds every track plus the clearance; each island the polygon reaches is
  an exclusion (circle or polygon) holding the island plus the fence margin, off the tracks.
  A plane flies over land: its inclusion holds its tracks plus twice the turn radius;
* simplification only shrinks the inclusion and grows the exclusions inside those bands, and
  the whole fence must fit the vehicle's fence storage (ArduPilot's byte count);
* one fence for every mission when it fits; else one per mission (sortie), each round its own
  part of the lake. A mission whose own fence still does not fit (a long shoreline pass on a
  wiggly shore needs a vertex at every bend) gets none and is reported with the points it
  needs; with the storage given, that is an error (:func:`refuse_unfenced`). The
  campaign first cuts such sorties into the fewest whose fences fit (:func:`fence_fits`);
* islands are fenced nearest the path first while the storage lasts; the rest are reported.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from mission_planner.coverage.verify import buffer_lines
from mission_planner.errors import InfeasiblePlan, InvalidOption
from mission_planner.geofence.params import fence_parameters
from mission_planner.geofence.rally import rally_points
from mission_planner.geofence.zones import (
    CIRCLE_WRITTEN_GROWTH,
    INCLUSION_REACHES_M,
    MetreZone,
    exclusion_zone,
    inclusion_zone,
)
from mission_planner.mission.check import mission_track_xy
from mission_planner.mission.geofence import (
    MAX_POLYGON_VERTICES,
    RALLY_MAX_POINTS,
    SD_FENCE_MAX_KB,
    FenceZone,
    Geofence,
    RallyPoint,
    fence_storage_bytes,
    fence_storage_size,
)
from mission_planner.mission.profiles import PROFILES
from mission_planner.mission.types import Mission
from mission_planner.summary import (
    FenceSetFigures,
    GeofenceFigures,
    ParamAdvice,
    UnfencedFigures,
)

__all__ = [
    "FenceOptions",
    "FenceSet",
    "FenceShape",
    "SafetyNet",
    "Unfenced",
    "fence_fits",
    "plan_safety_net",
    "refuse_unfenced",
]

#: A boat's clearance from its tracks to the fence, as shares of the gap between the shore
#: margin and the fence margin: half where the fence fits, a quarter where it must cut closer.
_BOAT_CLEARANCE_SHARES = (0.5, 0.25)
#: A plane's clearance, in turn radii (a turn overshot in wind), and its band's outer edge.
_PLANE_CLEARANCE_RADII = 2.0
_QUAD_SEGS = 4
#: Where the water leaves room, a boat's fence keeps this far from its tracks (metres): a
#: turn overshot, a GPS error, a current; near the shore the clearance above applies.
_OPEN_WATER_CLEARANCE_M = 5.0


@dataclass(frozen=True)
class FenceOptions:
    """``fence_margin_m`` None: half a boat's shore margin; ``fence_points`` None: the
    fence storage of ArduPilot boards with 16 KB or more (84 points), or with ``sd_fence_kb``
    the microSD file of that many KB (``BRD_SD_FENCE``, recommended in fence.param);
    ``rally_points``: the most rally points per fence (AP_Rally's 50 on those boards)."""

    fence_margin_m: float | None = None
    fence_points: int | None = None
    rally_points: int = RALLY_MAX_POINTS
    #: cut sorties whose fence does not fit into shorter ones whose fences do (False: fly
    #: them without a fence, reported)
    recut: bool = True
    sd_fence_kb: int | None = None

    @property
    def storage_given(self) -> bool:
        """Whether the user said what their vehicle stores (then a fence over it is an error)."""
        return self.fence_points is not None or self.sd_fence_kb is not None

    def check(self, vehicle: str, shore_margin_m: float) -> None:
        """Refuse bad options before any planning (InvalidOption, naming the option)."""
        if self.fence_points is not None and self.fence_points < 3:
            raise InvalidOption(
                f"--fence-points must be at least 3 (one polygon), got {self.fence_points}"
            )
        if self.sd_fence_kb is not None:
            if self.fence_points is not None:
                raise InvalidOption(
                    "give --fence-points or --fence-sd-kb, not both: the microSD file's size "
                    "sets the points"
                )
            if not 1 <= self.sd_fence_kb <= SD_FENCE_MAX_KB:
                raise InvalidOption(
                    f"--fence-sd-kb must be 1..{SD_FENCE_MAX_KB} (BRD_SD_FENCE, KB of the "
                    f"microSD card), got {self.sd_fence_kb}"
                )
        if self.rally_points < 0:
            raise InvalidOption(f"--rally-points must be >= 0, got {self.rally_points}")
        margin = self.fence_margin_m
        if margin is None:
            return
        if vehicle != "boat":
            raise InvalidOption("--fence-margin is a boat's: a plane's fence is sized by its turns")
        if not (math.isfinite(margin) and 0 <= margin < shore_margin_m):
            raise InvalidOption(
                f"--fence-margin must be from 0 up to (not) the {shore_margin_m:g} m shore "
                f"margin, got {margin:g} m: the fence must lie between the shore and the path"
            )


@dataclass(frozen=True)
class FenceSet:
    """One fence and its rally points, for the missions ``stems`` (every mission, or one)."""

    stems: tuple[str, ...]
    fence: Geofence
    rally: tuple[RallyPoint, ...]
    zones_xy: tuple[MetreZone, ...]
    rally_xy: np.ndarray
    clearance_m: float
    islands_fenced: int
    islands_unfenced: int
    #: the islands the inclusion reaches but the storage left unfenced: (lon, lat, area m²)
    islands_left_out: tuple[tuple[float, float, float], ...]
    rally_reach_fraction: float
    rally_farthest_m: float


@dataclass(frozen=True)
class SafetyNet:
    """The fences and rally points of a plan's missions, and the figures behind them."""

    sets: tuple[FenceSet, ...]
    unfenced: tuple[Unfenced, ...]
    per_mission: bool
    fence_margin_m: float
    budget_points: int
    vertices_before: int
    #: sorties whose fence did not fit, and the sorties they were re-cut into (the campaign's)
    recut: tuple[int, int] | None = None
    #: the microSD fence file the budget assumes (BRD_SD_FENCE), None: internal storage
    sd_fence_kb: int | None = None

    def figures(self, vehicle: str) -> GeofenceFigures:
        """The summary's figures of the net, with the parameters it needs on ``vehicle``."""
        parameters = fence_parameters(vehicle, self.sd_fence_kb)
        return GeofenceFigures(
            fence_margin_m=self.fence_margin_m,
            budget_points=self.budget_points,
            outline_vertices=self.vertices_before,
            per_mission=self.per_mission,
            fences=tuple(
                FenceSetFigures(
                    s.stems,
                    s.fence.item_count,
                    s.fence.storage_bytes,
                    s.clearance_m,
                    s.islands_fenced,
                    s.islands_unfenced,
                    s.islands_left_out,
                    len(s.rally),
                    s.rally_reach_fraction,
                    s.rally_farthest_m,
                )
                for s in self.sets
            ),
            unfenced=tuple(
                UnfencedFigures(u.stem, u.points, u.storage_bytes) for u in self.unfenced
            ),
            parameters=tuple(ParamAdvice(*p) for p in parameters),
            recut=self.recut,
        )

    def for_stem(self, stem: str) -> FenceSet | None:
        """The fence and rally points of mission ``stem``; None if its fence did not fit."""
        return next((s for s in self.sets if stem in s.stems), None)


@dataclass(frozen=True)
class Unfenced:
    """A mission whose fence does not fit the vehicle's fence storage, and what it needs."""

    stem: str
    points: int
    storage_bytes: int


@dataclass(frozen=True)
class _Needs:
    """Why a fence did not fit: the points and bytes it needed."""

    points: int
    storage_bytes: int


def plan_safety_net(
    result: object,
    missions: Sequence[object],
    options: FenceOptions,
    shape: FenceShape | None = None,
) -> SafetyNet:
    """The fence and rally points of ``missions`` (PlannedMission values of the Plan
    ``result``), drawn in ``shape`` (``FenceShape.of(result, options)``: pass one to share
    its fences with :func:`fence_fits` and later nets)."""
    budget = _budget(options, result.summary.vehicle)  # type: ignore[attr-defined]
    shape = FenceShape.of(result, options) if shape is None else shape
    area = result.area  # type: ignore[attr-defined]
    stems = [m.stem for m in missions]  # type: ignore[attr-defined]
    tracks = {
        m.stem: mission_track_xy(m.mission, area.from_lonlat_xy)  # type: ignore[attr-defined]
        for m in missions
    }
    storage = 8 * budget
    # one fence round every mission, if it fits; else one each (where the missions' tracks
    # fall apart in pieces, as sorties from far-apart sites can, no one fence holds them)
    whole = shape.fence([tracks[s] for s in stems], storage)
    if (isinstance(whole, _Fitted) and whole.islands_unfenced == 0) or len(stems) == 1:
        fitted = [(tuple(stems), shape.drawn_or_refused(whole, [tracks[s] for s in stems]))]
    else:
        fitted = [((s,), shape.own_fence(tracks[s], storage)) for s in stems]
    sets, unfenced = [], []
    for stems, fit in fitted:
        if isinstance(fit, _Needs):
            unfenced.append(Unfenced(stems[0], fit.points, fit.storage_bytes))
            continue
        sets.append(_fence_set(stems, fit, [tracks[s] for s in stems], area, options, shape))
    return SafetyNet(
        tuple(sets),
        tuple(unfenced),
        per_mission=len(fitted) > 1,
        fence_margin_m=shape.fence_margin_m,
        budget_points=budget,
        vertices_before=shape.vertices_before,
        sd_fence_kb=options.sd_fence_kb,
    )


def refuse_unfenced(net: SafetyNet, options: FenceOptions) -> None:
    """With the storage given (the user's own board: ``fence_points`` or ``sd_fence_kb``), a
    mission left without a fence is an error that names the points it needs."""
    if not net.unfenced or not options.storage_given:
        return
    worst = max(net.unfenced, key=lambda u: u.points)
    more = f" ({len(net.unfenced)} missions do not fit)" if len(net.unfenced) > 1 else ""
    given = (
        f"--fence-points {options.fence_points}"
        if options.sd_fence_kb is None
        else f"the {net.budget_points} of --fence-sd-kb {options.sd_fence_kb}"
    )
    raise InfeasiblePlan(
        f"{worst.stem}: its fence needs {worst.points} points ({worst.storage_bytes} bytes), "
        f"more than {given}{more}"
    )


def fence_fits(
    result: object, options: FenceOptions, shape: FenceShape | None = None
) -> Callable[[Mission], bool]:
    """Whether one mission's own fence fits the vehicle's storage (as :func:`plan_safety_net`
    draws it): the campaign re-cuts sorties whose fence does not."""
    shape = FenceShape.of(result, options) if shape is None else shape
    storage = 8 * _budget(options, result.summary.vehicle)  # type: ignore[attr-defined]
    from_lonlat = result.area.from_lonlat_xy  # type: ignore[attr-defined]

    def fits(mission: Mission) -> bool:
        track = mission_track_xy(mission, from_lonlat)
        return isinstance(shape.own_fence(track, storage), _Fitted)

    return fits


def _budget(options: FenceOptions, vehicle: str) -> int:
    """The fence points: the option's, the microSD file's (storage / 8, as ArduPilot's
    ``max_items()``), else the vehicle profile's."""
    if options.fence_points is not None:
        return options.fence_points
    if options.sd_fence_kb is not None:
        return fence_storage_size(options.sd_fence_kb) // 8
    return PROFILES[vehicle].fence_points


@dataclass(frozen=True)
class _Fitted:
    zones: tuple[MetreZone, ...]
    clearance_m: float
    islands_fenced: int
    islands_unfenced: int
    left_out: tuple[Polygon, ...] = ()


@dataclass(frozen=True)
class FenceShape:
    """The lake (a boat's) or the sky (a plane's) a fence is drawn in."""

    boat: bool
    parts: tuple[Polygon, ...]
    shore_margin_m: float
    fence_margin_m: float
    turn_radius_m: float
    #: per part: its outline less the fence margin, and its islands plus it (a boat's; drawn
    #: once, not for every fence tried: a campaign's re-cut tries hundreds on a reservoir)
    _margins: dict[int, tuple[BaseGeometry, list[Polygon]]] = field(
        default_factory=dict, compare=False, repr=False
    )
    #: every fence drawn, by storage and tracks: a re-cut's probes draw the fences of the
    #: pieces it keeps, and the net after the re-cut those of every sortie it left alone
    #: (Jocassee's fenced missions ask for 159 fences, 97 of them new: 16 s of drawing)
    _fences: dict[tuple, _Fitted | _Needs | None] = field(
        default_factory=dict, compare=False, repr=False
    )

    @classmethod
    def of(cls, result: object, options: FenceOptions) -> FenceShape:
        boat = result.summary.boat  # type: ignore[attr-defined]
        polygon = result.area.polygon  # type: ignore[attr-defined]
        parts = tuple(shapely.get_parts(polygon))
        shore = 0.0 if boat is None else boat.shore_margin_m
        options.check("plane" if boat is None else "boat", shore)
        if boat is None:
            return cls(False, parts, 0.0, 0.0, result.turn_radius_m)  # type: ignore[attr-defined]
        margin = shore / 2 if options.fence_margin_m is None else options.fence_margin_m
        return cls(True, parts, shore, margin, result.turn_radius_m)  # type: ignore[attr-defined]

    @property
    def vertices_before(self) -> int:
        return sum(len(shapely.get_coordinates(p)) for p in self.parts)

    def clearances(self) -> list[float]:
        if not self.boat:
            return [_PLANE_CLEARANCE_RADII * self.turn_radius_m]
        gap = self.shore_margin_m - self.fence_margin_m
        return [share * gap for share in _BOAT_CLEARANCE_SHARES]

    def fence(self, tracks: Sequence[np.ndarray], storage: int) -> _Fitted | _Needs | None:
        """The fewest-point fence holding ``tracks`` within ``storage`` bytes, or what the
        smallest one found needs; None where no fence holds them at any clearance (they fall
        apart in pieces, or come too near the shore). Drawn once for the same tracks and
        storage."""
        key = (storage, *((t.shape, t.tobytes()) for t in tracks))
        if key not in self._fences:
            self._fences[key] = self._drawn(tracks, storage)
        return self._fences[key]

    def own_fence(self, track: np.ndarray, storage: int) -> _Fitted | _Needs:
        """One mission's fence (:meth:`fence`): one track never falls apart, so where none
        holds it the track is too near the shore, an error."""
        return self.drawn_or_refused(self.fence([track], storage), [track])

    def drawn_or_refused(
        self, fit: _Fitted | _Needs | None, tracks: Sequence[np.ndarray]
    ) -> _Fitted | _Needs:
        """``fit``, the fence of ``tracks``; where there is none, the error that says how
        near the shore they come."""
        if fit is not None:
            return fit
        shore = shapely.union_all([p.boundary for p in self.parts])
        near = float(shapely.distance(_track_lines(tracks), shore))
        least = min(self.clearances())
        raise InfeasiblePlan(
            f"no fence fits between the shore and the missions: they come within "
            f"{near:.2f} m of the shore, inside the {self.fence_margin_m:g} m fence margin "
            f"plus the least clearance ({least:.2f} m); lower --fence-margin"
        )

    def _drawn(self, tracks: Sequence[np.ndarray], storage: int) -> _Fitted | _Needs | None:
        lines = _track_lines(tracks)
        # the open-water reach of the tracks is the same at every clearance: buffered once
        reach = functools.cache(lambda: _buffer(lines, _OPEN_WATER_CLEARANCE_M))
        smallest: _Needs | None = None
        for clearance in self.clearances():
            fit = self._fence_at(lines, reach, clearance, storage)
            if isinstance(fit, _Fitted):
                return fit
            if fit is not None and (smallest is None or fit.points < smallest.points):
                smallest = fit
        return smallest

    def _margin_of(self, k: int) -> tuple[BaseGeometry, list[Polygon]]:
        if k not in self._margins:
            part = self.parts[k]
            water = _buffer(Polygon(part.exterior), -self.fence_margin_m)
            islands = [_buffer(Polygon(r), self.fence_margin_m) for r in part.interiors]
            self._margins[k] = (water, islands)
        return self._margins[k]

    def _fence_at(
        self,
        lines: BaseGeometry,
        reach: Callable[[], BaseGeometry],
        clearance: float,
        storage: int,
    ) -> _Fitted | _Needs | None:
        keep_clear = _buffer(lines, clearance)
        inner = _filled(keep_clear)
        if inner is None:
            return None
        if self.boat:
            band = self.shore_margin_m - self.fence_margin_m - clearance
            near = _around(inner, band + _OPEN_WATER_CLEARANCE_M)
            k = (  # a lake of one part (most): no clipping of its whole outline per fence tried
                0
                if len(self.parts) == 1
                else max(
                    range(len(self.parts)),
                    key=lambda i: (
                        shapely.intersection(self.parts[i], near).intersection(inner).area
                    ),
                )
            )
            water, all_islands = self._margin_of(k)
            outer = shapely.intersection(water, near)  # the fence's whole search lies in `near`
            outer = max(shapely.get_parts(outer), key=lambda p: p.intersection(inner).area)
            islands = [i for i in all_islands if i.intersects(near)]
            keep_clear = _open_water_clearance(reach(), keep_clear, outer, islands, band)
            inner = _filled(keep_clear)
            if inner is None:
                return None
        else:
            outer = _filled(_buffer(lines, 2 * clearance))
            band, islands = clearance, []
        target = (storage - fence_storage_bytes([0])) // 8  # vertices one polygon may have
        inclusion = inclusion_zone(outer, inner, band, target) if outer is not None else None
        if inclusion is None:
            return None
        zones = [inclusion]
        if inclusion.items > MAX_POLYGON_VERTICES or _bytes(zones) > storage:
            return _Needs(_points(zones), _bytes(zones))
        assert inclusion.polygon is not None
        reached = [k for k in islands if k.intersects(inclusion.polygon)]
        reached.sort(key=lambda k: float(shapely.distance(k, lines)))
        left_out: list[Polygon] = []
        for island in reached:
            zone = exclusion_zone(island, keep_clear, clearance)
            if zone is None:
                return None  # the track passes closer to this island than the clearance
            if zone.items > MAX_POLYGON_VERTICES or _bytes([*zones, zone]) > storage:
                left_out.append(island)
                continue
            zones.append(zone)
        return _Fitted(tuple(zones), clearance, len(zones) - 1, len(left_out), tuple(left_out))


def _fence_set(
    stems: tuple[str, ...],
    fit: _Fitted,
    tracks: list[np.ndarray],
    area: object,
    options: FenceOptions,
    shape: FenceShape,
) -> FenceSet:
    inclusion = fit.zones[0].shape
    exclusions = [z.shape for z in fit.zones[1:]]
    free = shapely.difference(inclusion, shapely.union_all(exclusions)) if exclusions else inclusion
    rally = rally_points(tracks, free, options.rally_points)
    lon, lat = area.to_lonlat(rally.xy[:, 0], rally.xy[:, 1])  # type: ignore[attr-defined]
    points = tuple(RallyPoint(float(la), float(lo), 0.0) for lo, la in zip(lon, lat, strict=True))
    lines = _track_lines(tracks)
    edges = shapely.union_all([inclusion.exterior, *[e.boundary for e in exclusions]])
    return FenceSet(
        stems,
        Geofence(tuple(_lonlat_zone(z, area) for z in fit.zones)),
        points,
        fit.zones,
        rally.xy,
        clearance_m=float(shapely.distance(lines, edges)),
        islands_fenced=fit.islands_fenced,
        islands_unfenced=fit.islands_unfenced,
        islands_left_out=tuple(_island_figures(k, area) for k in fit.left_out),
        rally_reach_fraction=rally.reach_fraction,
        rally_farthest_m=rally.farthest_m,
    )


def _open_water_clearance(
    reach: BaseGeometry,
    keep_clear: BaseGeometry,
    outer: BaseGeometry,
    islands: Sequence[Polygon],
    band_m: float,
) -> BaseGeometry:
    """``keep_clear`` widened to the open-water clearance from the tracks (``reach``: the
    tracks buffered by it) wherever the water leaves room: up to ``band_m`` short of where
    the fence may go (``outer``, the islands), so that the band is never narrower than where
    the tracks run along the shore margin."""
    room = shapely.difference(
        _buffer(outer, -band_m), shapely.union_all([_buffer(i, band_m) for i in islands])
    )
    wide = shapely.union(keep_clear, shapely.intersection(reach, room))
    # a sliver of room cut off from the tracks (behind a point of land) is not clearance
    return shapely.union_all([p for p in shapely.get_parts(wide) if p.intersects(keep_clear)])


def _track_lines(tracks: Sequence[np.ndarray]) -> BaseGeometry:
    """The missions' tracks (each (n, 2) metres) as one MultiLineString."""
    return shapely.multilinestrings([LineString(t) for t in tracks if len(t) >= 2])


def _island_figures(island: Polygon, area: object) -> tuple[float, float, float]:
    """Where an island left unfenced is (lon, lat of a point on it) and its area (m²)."""
    p = island.representative_point()
    lon, lat = area.to_lonlat(np.array([p.x]), np.array([p.y]))  # type: ignore[attr-defined]
    return float(lon[0]), float(lat[0]), float(island.area)


def _lonlat_zone(zone: MetreZone, area: object) -> FenceZone:
    to_lonlat = area.to_lonlat  # type: ignore[attr-defined]
    if zone.polygon is None:
        assert zone.center is not None
        lon, lat = to_lonlat(np.array([zone.center[0]]), np.array([zone.center[1]]))
        # the metres of a UTM zone are at most 0.1 % off the ground's: a circle is drawn
        # 0.1 % larger so that it still holds its island
        return FenceZone(
            zone.inclusion,
            center=(float(lat[0]), float(lon[0])),
            radius_m=zone.radius_m * CIRCLE_WRITTEN_GROWTH,
        )
    xy = np.asarray(zone.polygon.exterior.coords)[:-1]
    lon, lat = to_lonlat(xy[:, 0], xy[:, 1])
    return FenceZone(
        zone.inclusion, tuple((float(a), float(o)) for o, a in zip(lon, lat, strict=True))
    )


def _buffer(geom: BaseGeometry, distance_m: float) -> BaseGeometry:
    """``geom`` grown (or, negative, shrunk) by at least ``distance_m`` everywhere: a buffer's
    arcs are chords inside the true circle, so the distance is stretched to make up for them.
    Lines are buffered one by one (:func:`buffer_lines`, far sooner for a campaign's tracks)."""
    stretched = distance_m / math.cos(math.pi / (4 * _QUAD_SEGS))
    if geom.geom_type in ("LineString", "MultiLineString"):
        return buffer_lines(geom, stretched, _QUAD_SEGS)
    return geom.buffer(stretched, _QUAD_SEGS)


def _around(inner: Polygon, band_m: float) -> Polygon:
    """A box that holds everything :func:`inclusion_zone` draws or tests for ``inner``: its
    chain lies within the farthest reach of ``inner``, the chords between chain points in
    the chain's convex hull, and the erosion by half the band reads the water up to that much
    beyond; a box (convex) round all that, with a metre to spare. Clipping the water to it
    first changes none of those (a point's erosion depends on its half-band disc only)."""
    reach = max(INCLUSION_REACHES_M) + band_m + 1.0
    x0, y0, x1, y1 = inner.bounds
    return shapely.box(x0 - reach, y0 - reach, x1 + reach, y1 + reach)


def _filled(geom: BaseGeometry) -> Polygon | None:
    """The one polygon ``geom`` is, holes filled; None when it falls apart in pieces."""
    parts = [g for g in shapely.get_parts(geom) if isinstance(g, Polygon)]
    if len(parts) != 1:
        return None
    return Polygon(parts[0].exterior)


def _points(zones: Sequence[MetreZone]) -> int:
    return sum(z.items for z in zones)


def _bytes(zones: Sequence[MetreZone]) -> int:
    return fence_storage_bytes([None if z.polygon is None else z.items for z in zones])
