"""The figures a campaign is cut from: per pass of a tour, and from every site to every pass.

For one vehicle's tour, each step (a pass in its direction) has its coverage length, the
transit into it from the step before (as the plan drives it: a Dubins path, or a boat's way by
water) and the mission items both take. From every launch site, the way out to each step's
entry and back from its exit: exact Dubins lengths for a free plane; for a boat, the water
route (one Dijkstra over the navmesh per site, then a funnel per pass end, found once per site
and looked up after: ``WaterLegs``) plus the turn onto the pass. Item counts of the ways are
estimates from the turns they make; the sorties built from them are checked exactly
(``campaign.build``), so an estimate never reaches a vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from mission_planner.boat import WaterTransits
from mission_planner.boat.water import inside_point
from mission_planner.coverage.dubins import dubins_lengths, dubins_path_batch
from mission_planner.coverage.graph import arrival_poses, departure_poses
from mission_planner.coverage.tour import leg_lengths
from mission_planner.coverage.types import Pass, Path, Pose, Segment, Straight, TourStep
from mission_planner.mission.build import track_points

__all__ = ["SiteWays", "StepFigures", "WaterLegs", "site_ways", "step_figures"]

# The turn the connector at a way's pass end may add to the turn onto the pass (radians).
_CORNER_TURN_RAD = math.pi / 3
# How far inside the water a pass end outside it is moved (metres).
_NUDGE_M = 0.01
# Largest angle one chord may span (as mission.build writes arcs).
_MAX_CHORD_RAD = math.pi / 2


@dataclass(frozen=True)
class StepFigures:
    """Per step of a tour: poses in and out (n, 3), lengths (m) and mission items.

    ``link_m[k]`` and ``link_items[k]`` are the transit from step k - 1 into step k (0 for the
    first step, whose way in is a sortie's way out); ``wrap_m`` and ``wrap_items`` the transit
    from the last step back into the first (inf if there is none), which a rotation of the
    closed tour drives. ``lead_in_m`` is each step's lead-in (None: none), counted in the
    transit into it.
    """

    steps: tuple[TourStep, ...]
    entries: np.ndarray
    exits: np.ndarray
    coverage_m: np.ndarray
    link_m: np.ndarray
    pass_items: np.ndarray
    link_items: np.ndarray
    wrap_m: float = math.inf
    wrap_items: int = 0
    lead_in_m: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def leads_m(self) -> np.ndarray:
        """Each step's lead-in (0 where none)."""
        return np.zeros(len(self)) if self.lead_in_m is None else self.lead_in_m

    def rotated(self, offset: int) -> StepFigures:
        """The same closed tour started at step ``offset`` (its wrap transit now inside it)."""
        n = len(self)
        idx = (np.arange(n) + offset) % n
        link = np.r_[self.wrap_m, self.link_m[1:]][idx]
        items = np.r_[self.wrap_items, self.link_items[1:]][idx]
        wrap_m, wrap_items = float(link[0]), int(items[0])
        link[0], items[0] = 0.0, 0
        return StepFigures(
            tuple(self.steps[i] for i in idx),
            self.entries[idx],
            self.exits[idx],
            self.coverage_m[idx],
            link,
            self.pass_items[idx],
            items,
            wrap_m,
            wrap_items,
            self.leads_m[idx],
        )


@dataclass(frozen=True)
class SiteWays:
    """From each site (rows) to each step (columns): the way out to its entry and back from its
    exit, in metres (inf where the water joins them nowhere) and estimated items."""

    out_m: np.ndarray
    back_m: np.ndarray
    out_items: np.ndarray
    back_items: np.ndarray

    def rotated(self, offset: int) -> SiteWays:
        """The columns of :meth:`StepFigures.rotated` with the same ``offset``."""
        idx = (np.arange(self.out_m.shape[1]) + offset) % self.out_m.shape[1]
        return SiteWays(
            self.out_m[:, idx], self.back_m[:, idx], self.out_items[:, idx], self.back_items[:, idx]
        )


class WaterLegs:
    """The water routes from a site to every pass end, each site's found once (one Dijkstra,
    a funnel an end: ``NavMesh.legs_from``) and looked up per step after. A campaign splits
    its tours again and again from the same sites over the same pass ends (every round of
    ``plan._optimise``, every re-cut); on Lake Saimaa the routes were 45 % of its time."""

    def __init__(self, passes: Sequence[Pass], transits: WaterTransits) -> None:
        # per pass: its entries driven up and down, then its exits (a lead-in's start is its
        # own point); the same point is routed once
        ends = [(p.entry(False), p.entry(True), p.exit(False), p.exit(True)) for p in passes]
        xy = np.array([(q.x_m, q.y_m) for four in ends for q in four], dtype=float)
        self._ends, inverse = np.unique(xy.reshape(-1, 2), axis=0, return_inverse=True)
        self._slots = inverse.reshape(-1, 4)
        self._transits = transits
        self._targets: np.ndarray | None = None  # the ends, moved into the routing water
        self._sites: dict[tuple[float, float], tuple[np.ndarray, ...]] = {}

    def of(
        self, site_xy: tuple[float, float], steps: Sequence[TourStep], *, out: bool
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Length, legs and last bearing (``NavMesh.legs_from``) of the route from the site to
        each step's entry (``out``) or to its exit, in the steps' order."""
        if site_xy not in self._sites:
            if self._targets is None:
                self._targets = _into(self._transits.mesh_water, self._ends)
            found = self._transits.mesh.legs_from(site_xy, self._targets, self._ends)
            self._sites[site_xy] = found
        passes = np.array([s.pass_index for s in steps], dtype=np.int64)
        reverse = np.array([s.reverse for s in steps], dtype=np.int64)
        end = self._slots[passes, reverse + (0 if out else 2)]
        length, legs, bearing = self._sites[site_xy]
        return length[end], legs[end], bearing[end]


def step_figures(
    steps: Sequence[TourStep],
    passes: Sequence[Pass],
    turn_radius_m: float,
    transits: WaterTransits | None,
    arc_tolerance_m: float,
    items_per_pass: int,
) -> StepFigures:
    """The figures of ``steps`` driven in order (``items_per_pass``: markers or triggers)."""
    steps = tuple(steps)
    entries = np.array([passes[s.pass_index].entry(s.reverse).as_array() for s in steps])
    exits = np.array([passes[s.pass_index].exit(s.reverse).as_array() for s in steps])
    n = len(steps)
    legs = [(Pose(*exits[k - 1]), Pose(*entries[k])) for k in range(n)]  # legs[0]: the wrap
    if transits is None:
        link = leg_lengths(legs, turn_radius_m)
        ways = dubins_path_batch([a for a, _ in legs], [b for _, b in legs], turn_radius_m)
    else:
        link = np.array([transits.length(a, b) for a, b in legs])
        ways = [
            transits.path(a, b) if math.isfinite(x) else ()
            for (a, b), x in zip(legs, link, strict=True)
        ]
    counts = np.array([_vertices(w, arc_tolerance_m) for w in ways], dtype=np.int64)
    # Into a pass with a lead-in, a mission writes only the lead-in's start (the turn is the
    # autopilot's), and the lead-in itself is driven before the pass (``track_points``).
    lead = np.array([passes[s.pass_index].lead_in_m for s in steps], dtype=float)
    link = link + lead
    counts = np.where(lead > 0, 1, counts)
    link_m, link_items = np.r_[0.0, link[1:]], np.r_[0, counts[1:]]
    coverage = np.array([passes[s.pass_index].length_m for s in steps])
    pass_items = np.array(
        [_vertices(_covering(passes[s.pass_index], s.reverse), arc_tolerance_m) for s in steps],
        dtype=np.int64,
    )
    pass_items += items_per_pass + (lead > 0)  # a lead-in's end is the pass's start
    wrap_m, wrap_items = float(link[0]), int(counts[0])
    if n < 2:
        wrap_m = math.inf
    return StepFigures(
        steps, entries, exits, coverage, link_m, pass_items, link_items, wrap_m, wrap_items, lead
    )


def site_ways(
    sites_xy: Sequence[tuple[float, float]],
    fig: StepFigures,
    turn_radius_m: float,
    arc_tolerance_m: float,
    water: WaterLegs | None,
) -> SiteWays:
    """The ways between every site and every step (see the module docstring): by ``water``
    for a boat, Dubins paths for a free plane (None)."""
    rows = [
        _dubins_ways(xy, fig, turn_radius_m, arc_tolerance_m)
        if water is None
        else _water_ways(xy, fig, water, turn_radius_m, arc_tolerance_m)
        for xy in sites_xy
    ]
    out_m, back_m, out_items, back_items = (np.array(col) for col in zip(*rows, strict=True))
    return SiteWays(out_m, back_m, out_items.astype(np.int64), back_items.astype(np.int64))


def _dubins_ways(
    xy: tuple[float, float], fig: StepFigures, r: float, tol: float
) -> tuple[np.ndarray, ...]:
    """A free plane's ways: the Dubins paths the sortie's tour will fly (exact lengths)."""
    starts = departure_poses(xy, fig.entries[:, :2])
    ends = arrival_poses(fig.exits[:, :2], xy)
    out_m = dubins_lengths(starts, fig.entries, r) + fig.leads_m
    back_m = dubins_lengths(fig.exits, ends, r)
    # Facing the pass from the site, the way out turns about the heading change onto it
    # (written as waypoints, unless the pass has a lead-in: then only the lead-in's start).
    turn_in = np.abs(_wrap(fig.entries[:, 2] - starts[:, 2]))
    turn_out = np.abs(_wrap(ends[:, 2] - fig.exits[:, 2]))
    out_items = np.where(fig.leads_m > 0, 2, 2 + 2 * _chords(r, turn_in, tol))
    return out_m, back_m, out_items, 2 + 2 * _chords(r, turn_out, tol)


def _water_ways(
    xy: tuple[float, float], fig: StepFigures, water: WaterLegs, r: float, tol: float
) -> tuple[np.ndarray, ...]:
    """A boat's ways: the water route from the site to each pass end, each ending in the turn
    from its last leg onto the pass, or off it."""
    routes = [water.of(xy, fig.steps, out=out) for out in (True, False)]
    length, legs, bearing = (np.concatenate(col) for col in zip(*routes, strict=True))
    n = len(fig)
    poses = np.vstack([fig.entries, fig.exits])
    # The pass end's heading, travelling site -> pass (a way back runs the other way).
    towards = poses[:, 2] + np.r_[np.zeros(n), np.full(n, math.pi)]
    turn = np.where(legs > 0, np.abs(_wrap(towards - np.nan_to_num(bearing))), 0.0)
    length = np.where(legs > 0, length + r * turn, np.where(np.isfinite(length), 0.0, np.inf))
    # One waypoint a corner (``build.way_by_water``'s legs), and the turn's chords.
    items = 2 + np.maximum(legs - 1, 0) + 2 * _chords(r, turn + _CORNER_TURN_RAD, tol)
    items = np.where(np.isfinite(length) & (legs > 0), items, np.where(np.isfinite(length), 2, 0))
    return length[:n], length[n:], items[:n], items[n:]


def _into(water: object, xy: np.ndarray) -> np.ndarray:
    """Each point, or the nearest point of ``water`` to it when it lies outside: the nearest
    boundary point (vectorised), nudged a centimetre on inwards; ``inside_point`` for the few
    a nudge leaves outside (at a concave corner)."""
    inside = shapely.contains_xy(water, xy[:, 0], xy[:, 1])
    out = xy.copy()
    outside = np.flatnonzero(~inside)
    if len(outside) == 0:
        return out
    lines = shapely.shortest_line(shapely.boundary(water), shapely.points(xy[outside]))
    edge = shapely.get_coordinates(lines).reshape(-1, 2, 2)[:, 0, :]
    away = edge - xy[outside]
    step = np.hypot(*away.T)[:, None]
    nudged = edge + _NUDGE_M * away / np.where(step > 0, step, 1.0)
    out[outside] = nudged
    still = outside[~shapely.contains_xy(water, nudged[:, 0], nudged[:, 1])]
    for k in still:
        out[k] = inside_point(water, shapely.Point(xy[k]))
    return out


def _chords(r: float, angle: np.ndarray, tol: float) -> np.ndarray:
    """Chords an arc of ``angle`` radians needs at the arc tolerance (as ``arc_steps``)."""
    step = min(2.0 * math.acos(max(-1.0, 1.0 - tol / r)), _MAX_CHORD_RAD)
    return np.ceil(np.asarray(angle) / step - 1e-12).astype(np.int64)


def _wrap(a: np.ndarray | float) -> np.ndarray:
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def _covering(p: Pass, reverse: bool) -> tuple[Segment, ...]:
    """The pass's coverage segments (its lead-in, if any, is counted with the way in)."""
    return tuple(s for s in p.segments(reverse) if not (isinstance(s, Straight) and s.lead_in))


def _vertices(segments: Sequence[Segment], tol: float) -> int:
    """Waypoints the segments become (their track's vertices after the first)."""
    moving = [s for s in segments if s.length_m > 1e-9]
    if not moving:
        return 0
    return len(track_points(Path(tuple(moving)), tol)) - 1
