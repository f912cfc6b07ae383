"""Transits that stay in the water: a Dubins word if one does, else a routed path around land.

``WaterTransits.path(a, b)`` is what the boat drives from pose ``a`` to pose ``b``:
1. the shortest of the Dubins words that stays inside safe water (the turn at a pass end
   usually does; an alternate word often does when the shortest swings onto the shore),
   found by a compiled kernel, for many transits at once where the solve asks ahead;
2. otherwise the shortest water path between the two points (a funnel through the
   triangulated routing water, which keeps a turning clearance from the shore), its corners
   rounded to the turn radius, joined to the two poses by Dubins connectors; the connectors'
   landing points along the first and last legs are tried at a few distances, the first
   safe one taken.
Every answer is checked exactly against safe water's edges (:mod:`.shore_index`); a transit
with no safe answer gets an infinite length (the tour must then avoid it). Answers are cached:
the tour solver asks again.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import shapely
from shapely.geometry import Point

from mission_planner.boat.fillet import fillet_rows
from mission_planner.boat.navmesh import NavMesh
from mission_planner.boat.shore_index import ShoreIndex
from mission_planner.boat.water import Water, inside_point
from mission_planner.coverage.dubins import dubins_rows, dubins_word_path, dubins_words
from mission_planner.coverage.segment_rows import row_end, rows_length, segments_from_rows
from mission_planner.coverage.types import TRANSIT, Pose, Segment
from mission_planner.errors import UnsafePlan

__all__ = ["CHECK_SPACING_M", "WaterTransits"]

#: Curved passes and fences are checked against safe water every this many metres.
CHECK_SPACING_M = 1.0
#: The navigation mesh triangulates the routing water simplified by this much (metres): far
#: inside the turning clearance the routing water keeps from the shore, and every routed
#: transit is checked exactly against the safe water anyway. Hartwell's routing water:
#: 159,353 vertices -> 83,660, its mesh built in 1.0 s instead of 2.8 s.
MESH_SIMPLIFY_M = 0.1
# Where the connectors land on the first and last legs of a routed path, in turn radii from
# the leg's end, in the order tried (the first safe one is taken: they differ by a few radii).
_LANDINGS = ((2, 2), (1, 1), (4, 4), (2, 1), (1, 2), (0.5, 0.5), (4, 2), (2, 4), (8, 8))


class WaterTransits:
    """Safe transits between poses in one boat's water, cached, with counts of what was done."""

    #: methods two threads may call at once (a part's transits priced ahead on one while the
    #: tour of the part before is priced on the other): the safe-words kernel has scratch of
    #: its own, the other shore kernels hold the GIL over the index's, the mesh keeps a
    #: scratch per thread, and the caches are dicts (a transit two threads price at once is
    #: priced, and counted, twice: the same answer; the solve's two threads price different
    #: parts)
    THREAD_SAFE = frozenset({"clear_lines", "word_lengths", "length", "path"})

    def __init__(self, water: Water, turn_radius_m: float) -> None:
        self.water = water
        self.turn_radius_m = turn_radius_m
        #: the water the mesh triangulates (the routing water, simplified): points a route
        #: starts or ends at are snapped into it
        self.mesh_water = shapely.simplify(water.routing, MESH_SIMPLIFY_M)
        self.mesh = NavMesh(self.mesh_water)
        self._shore = ShoreIndex(water.safe)
        # length and path rows of each transit priced (rows None: a Dubins word, in _words)
        self._cache: dict[tuple[float, ...], tuple[float, np.ndarray | None]] = {}
        # shortest safe Dubins word of transits priced in bulk: (word or -1, its t p q, length)
        self._words: dict[tuple[float, ...], tuple[int, tuple[float, float, float], float]] = {}
        self.routed = 0  # transits that had to go around land
        self.failed = 0  # transits with no safe path found
        self.word_time_s = 0.0  # finding the safe Dubins words (in bulk or one by one)
        self.routing_time_s = 0.0  # routing the rest round land
        self._stats = threading.Lock()  # the counts and times, kept by two threads at once

    @property
    def priced(self) -> int:
        """Distinct transits priced so far (a Dubins word, a routed path, or none found)."""
        return len(self._cache.keys() | self._words.keys())

    def clear_lines(self, xy: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Which points (n, 2) a straight line from ``xy`` reaches inside safe water (both
        ends in it, no edge met): there the water distance is the straight distance.

        Only ``xy`` is tested against the water: a line from inside that meets no edge of
        the boundary ends inside (the points' own tests were 0.9 s of Lake Murray's boat)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        start = np.broadcast_to(np.asarray(xy, dtype=float), points.shape)
        if not self.water.inside(start[:1])[0]:
            return np.zeros(len(points), dtype=bool)
        return ~self._shore.lines_cross(start, points)

    def word_lengths(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Length of each transit (n, 3) -> (n, 3) where a Dubins word of it stays in safe
        water (the shortest such, as :meth:`length` would find), inf where it must be routed.

        Compiled and in bulk (a few µs a transit): the solve prices its likely transits this
        way before it starts. The words found are remembered; routing waits until a tour
        asks for the transit.
        """
        t0 = time.perf_counter()
        starts = np.asarray(starts, dtype=float).reshape(-1, 3)
        ends = np.asarray(ends, dtype=float).reshape(-1, 3)
        words = dubins_words(starts, ends, self.turn_radius_m)
        best, lengths = self._shore.first_safe_words(words, starts, self.turn_radius_m)
        inside = self.water.inside(starts[:, :2])
        best[~inside], lengths[~inside] = -1, np.inf
        rows = words[np.arange(len(best)), np.maximum(best, 0)].tolist()
        for key, word, tpq, length in zip(
            np.hstack([starts, ends]).tolist(), best.tolist(), rows, lengths.tolist(), strict=True
        ):
            self._words[tuple(key)] = (word, tuple(tpq), length)
        with self._stats:
            self.word_time_s += time.perf_counter() - t0
        return lengths

    @property
    def slack_m(self) -> float:
        """A transit turns at most about a full circle at each end beyond the water distance."""
        return 4 * math.pi * self.turn_radius_m

    def length(self, a: Pose, b: Pose) -> float:
        """Length of the safe transit from ``a`` to ``b`` (inf if none was found)."""
        return self._answer(a, b)[0]

    def path(self, a: Pose, b: Pose) -> tuple[Segment, ...]:
        """The safe transit; UnsafePlan when there is none (never a plain Dubins path that
        would cross land: the solver prices such a transit infinite, so a tour only asks for
        one when no tour avoids it)."""
        length, rows = self._answer(a, b)
        if not math.isfinite(length):
            raise UnsafePlan(
                f"no transit by water from ({a.x_m:.0f}, {a.y_m:.0f}) to ({b.x_m:.0f}, "
                f"{b.y_m:.0f}) m in the lake's UTM zone keeps a turning clearance from the "
                "shore; try a smaller --turn-radius or --shore-margin"
            )
        if rows is None:
            word, tpq, _ = self._words[(a.x_m, a.y_m, a.heading_rad, b.x_m, b.y_m, b.heading_rad)]
            return dubins_word_path(a, word, tpq, self.turn_radius_m)
        return segments_from_rows(rows, TRANSIT)

    def polyline(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """A (k, 2) way by water from point ``p`` to ``q``, for what the autopilot drives
        straight: a sortie's way out from the launch and back to it.

        Both points lie on the planned path (so in working water, within a turning clearance
        of routing water); the way bends only inside routing water, whose corners keep that
        clearance from the shore. With no way through it is the straight line, which the
        mission check then refuses.
        """
        p_xy, q_xy = (float(p[0]), float(p[1])), (float(q[0]), float(q[1]))
        a = self._into_routing(Pose(*p_xy, 0.0))
        b = self._into_routing(Pose(*q_xy, 0.0))
        route = self.mesh.shortest_path(a, b)
        if route is None:
            return np.array([p_xy, q_xy])
        way = np.vstack([[p_xy], route, [q_xy]])
        keep = np.r_[True, np.hypot(*np.diff(way, axis=0).T) > 1e-9]
        return way[keep]

    def _safe_rows(self, rows: np.ndarray) -> bool:
        """The path (rows) starts in safe water and none of its pieces meets its edge.

        Exact (no sampling), and 20x sooner than sampling every metre through shapely: on
        84,000 Dubins words on Lake Murray 0.25 ms -> 11 µs each, and 8 words that the 1 m
        samples passed touch the shore between two samples.
        """
        if len(rows) == 0:
            return True
        if not self.water.inside(rows[:1, 1:3])[0]:
            return False
        return not self._shore.rows_cross(rows)

    def _answer(self, a: Pose, b: Pose) -> tuple[float, np.ndarray | None]:
        key = (a.x_m, a.y_m, a.heading_rad, b.x_m, b.y_m, b.heading_rad)
        found = self._cache.get(key)
        if found is None:
            found = self._solve(a, b)
            self._cache[key] = found
        return found

    def _solve(self, a: Pose, b: Pose) -> tuple[float, np.ndarray | None]:
        key = (a.x_m, a.y_m, a.heading_rad, b.x_m, b.y_m, b.heading_rad)
        if key not in self._words:
            self.word_lengths(np.array([key[:3]]), np.array([key[3:]]))
        word, _, length = self._words[key]
        if word >= 0:
            return length, None
        t0 = time.perf_counter()
        routed = self._routed(a, b)
        with self._stats:
            self.routing_time_s += time.perf_counter() - t0
            if routed is None:
                self.failed += 1
            else:
                self.routed += 1
        if routed is None:
            return math.inf, None
        return rows_length(routed), routed

    def _routed(self, a: Pose, b: Pose) -> np.ndarray | None:
        """The shortest safe candidate among routed paths with different connector landings."""
        route = self.mesh.shortest_path(self._into_routing(a), self._into_routing(b))
        if route is None:
            return None
        # a pose on a mesh corner starts the route twice there: the landing needs a direction
        route = route[np.r_[True, np.hypot(*np.diff(route, axis=0).T) > 1e-9]]
        if len(route) < 2:
            return None
        r = self.turn_radius_m
        first = np.hypot(*(route[1] - route[0]))
        last = np.hypot(*(route[-1] - route[-2]))
        for land_a, land_b in _LANDINGS:
            s_a, s_b = min(land_a * r, first / 2), min(land_b * r, last / 2)
            if len(route) == 2 and s_a + s_b > first:
                continue
            candidate = self._through(a, b, route, s_a, s_b)
            if self._safe_rows(candidate):
                return candidate
        return None

    def _through(self, a: Pose, b: Pose, route: np.ndarray, s_a: float, s_b: float) -> np.ndarray:
        """Rows of the route filleted between connector landings ``s_a`` and ``s_b`` along its
        first and last legs, joined to the poses by Dubins connectors."""
        r = self.turn_radius_m
        u0 = (route[1] - route[0]) / np.hypot(*(route[1] - route[0]))
        u1 = (route[-1] - route[-2]) / np.hypot(*(route[-1] - route[-2]))
        inner = np.vstack([route[0] + s_a * u0, route[1:-1], route[-1] - s_b * u1])
        middle = fillet_rows(inner, r)
        start, end = a.as_array(), b.as_array()
        if len(middle) == 0:
            return dubins_rows(start, end, r)
        head = dubins_rows(start, middle[0, 1:4], r)
        tail = dubins_rows(row_end(middle[-1]), end, r)
        return np.vstack([head, middle, tail])

    def _into_routing(self, pose: Pose) -> tuple[float, float]:
        """The pose's position, or the nearest routing-water point if it lies outside."""
        xy = (pose.x_m, pose.y_m)
        if self.mesh.locate(xy) is not None:
            return xy
        return inside_point(self.mesh_water, Point(xy))
