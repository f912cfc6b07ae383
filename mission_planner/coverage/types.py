"""Value types of the coverage stage: poses, passes, path primitives and paths (metres, radians).

Headings are counter-clockwise from +easting (the internal convention); compass headings exist
only at the user and MAVLink boundaries. This module imports no algorithm module.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = [
    "COVERAGE",
    "FINISHES",
    "TRANSIT",
    "Arc",
    "Cell",
    "Kind",
    "Pass",
    "Path",
    "Pose",
    "Segment",
    "Straight",
    "Tour",
    "TourStep",
    "reversed_segment",
]

Kind = Literal["coverage", "transit"]
COVERAGE: Kind = "coverage"
TRANSIT: Kind = "transit"
#: Where a tour may end: back at its start, or wherever its last pass ends.
FINISHES = ("start", "anywhere")


def _check_finite(name: str, *values: float) -> None:
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")


@dataclass(frozen=True)
class Pose:
    """A planar pose: position in metres and heading in radians (CCW from +x)."""

    x_m: float
    y_m: float
    heading_rad: float

    def __post_init__(self) -> None:
        _check_finite("Pose", self.x_m, self.y_m, self.heading_rad)

    def as_array(self) -> np.ndarray:
        return np.array([self.x_m, self.y_m, self.heading_rad])


@dataclass(frozen=True)
class Straight:
    """Drive straight ahead from ``start`` for ``length_m`` metres.

    A ``lead_in`` is the straight a plane aligns on before a pass: its mission writes only
    the lead-in's start and leaves the turn before it to the autopilot (see
    ``mission.build.track_points``).
    """

    start: Pose
    length_m: float
    kind: Kind = TRANSIT
    lead_in: bool = False

    def __post_init__(self) -> None:
        _check_finite("Straight.length_m", self.length_m)
        if self.length_m < 0:
            raise ValueError(f"Straight.length_m must be >= 0, got {self.length_m}")

    def pose_at(self, s_m: float | np.ndarray) -> np.ndarray:
        """Poses at arc lengths ``s_m`` along the segment, as an (..., 3) array."""
        s = np.asarray(s_m, dtype=float)
        h = self.start.heading_rad
        x = self.start.x_m + s * math.cos(h)
        y = self.start.y_m + s * math.sin(h)
        return np.stack([x, y, np.full_like(s, h)], axis=-1)

    @property
    def end(self) -> Pose:
        h = self.start.heading_rad
        return Pose(
            self.start.x_m + self.length_m * math.cos(h),
            self.start.y_m + self.length_m * math.sin(h),
            h,
        )


@dataclass(frozen=True)
class Arc:
    """Turn on a circle of ``radius_m`` from ``start``: ``turn`` +1 is left (CCW), -1 right (CW).

    ``angle_rad`` is the swept angle, >= 0; the arc length is ``radius_m * angle_rad``.
    """

    start: Pose
    radius_m: float
    turn: int
    angle_rad: float
    kind: Kind = TRANSIT

    def __post_init__(self) -> None:
        _check_finite("Arc", self.radius_m, self.angle_rad)
        if self.radius_m <= 0:
            raise ValueError(f"Arc.radius_m must be > 0, got {self.radius_m}")
        if self.turn not in (1, -1):
            raise ValueError(f"Arc.turn must be +1 (left) or -1 (right), got {self.turn}")
        if self.angle_rad < 0:
            raise ValueError(f"Arc.angle_rad must be >= 0, got {self.angle_rad}")

    @property
    def length_m(self) -> float:
        return self.radius_m * self.angle_rad

    @property
    def center(self) -> tuple[float, float]:
        h, r, d = self.start.heading_rad, self.radius_m, self.turn
        return (self.start.x_m - d * r * math.sin(h), self.start.y_m + d * r * math.cos(h))

    def pose_at(self, s_m: float | np.ndarray) -> np.ndarray:
        """Poses at arc lengths ``s_m`` along the arc, as an (..., 3) array."""
        s = np.asarray(s_m, dtype=float)
        cx, cy = self.center
        r, d = self.radius_m, self.turn
        phi = self.start.heading_rad + d * s / r
        x = cx + d * r * np.sin(phi)
        y = cy - d * r * np.cos(phi)
        return np.stack([x, y, phi], axis=-1)

    @property
    def end(self) -> Pose:
        cx, cy = self.center
        r, d = self.radius_m, self.turn
        phi = self.start.heading_rad + d * self.angle_rad
        return Pose(cx + d * r * math.sin(phi), cy - d * r * math.cos(phi), phi)


Segment = Straight | Arc


@dataclass(frozen=True)
class Path:
    """A continuous drivable path: straights and arcs, each tagged coverage or transit."""

    segments: tuple[Segment, ...]

    @property
    def length_m(self) -> float:
        return float(sum(s.length_m for s in self.segments))

    def length_of(self, kind: Kind) -> float:
        return float(sum(s.length_m for s in self.segments if s.kind == kind))

    @property
    def coverage_length_m(self) -> float:
        return self.length_of(COVERAGE)

    @property
    def transit_length_m(self) -> float:
        return self.length_of(TRANSIT)

    @property
    def start(self) -> Pose:
        return self.segments[0].start

    @property
    def end(self) -> Pose:
        return self.segments[-1].end

    def runs(self) -> list[tuple[Kind, tuple[Segment, ...]]]:
        """Consecutive segments of the same kind, grouped: [(kind, segments), ...]."""
        out: list[tuple[Kind, list[Segment]]] = []
        for seg in self.segments:
            if out and out[-1][0] == seg.kind:
                out[-1][1].append(seg)
            else:
                out.append((seg.kind, [seg]))
        return [(k, tuple(segs)) for k, segs in out]

    def sample(self, spacing_m: float, kind: Kind | None = None) -> list[np.ndarray]:
        """Polylines (each an (N, 3) array of x, y, heading) every <= ``spacing_m`` along the path.

        One polyline per run of consecutive segments of ``kind`` (all segments if None); each
        includes the exact start and end of its run.
        """
        if spacing_m <= 0:
            raise ValueError(f"spacing_m must be > 0, got {spacing_m}")
        lines: list[np.ndarray] = []
        for run_kind, segs in self.runs() if kind is not None else [(None, self.segments)]:
            if kind is not None and run_kind != kind:
                continue
            lines.append(sample_run(segs, spacing_m))
        return lines


def sample_run(
    segments: Sequence[Segment], spacing_m: float, *, straights_whole: bool = False
) -> np.ndarray:
    """Poses (N, 3) every <= ``spacing_m`` along consecutive segments, all in one go.

    The same points as each segment's ``sample_segment``, the shared ends once. Safety checks
    sample every transit priced at 1 m (issue 19's profile: a third of a boat plan's pricing
    went on the per-segment calls), so this is vectorised over the segments.
    ``straights_whole``: a straight contributes its two ends only (a polyline of the run).
    """
    return sample_run_indexed(segments, spacing_m, straights_whole=straights_whole)[0]


def sample_run_indexed(
    segments: Sequence[Segment], spacing_m: float, *, straights_whole: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sample_run`, and for each pose the index of the segment it lies on (a shared
    end belongs to the segment it ends)."""
    return _sample_rows(
        [_sample_row(s) for s in segments], np.array([0]), spacing_m, straights_whole
    )


def sample_runs(
    runs: Sequence[Sequence[Segment]], spacing_m: float, *, straights_whole: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sample_run` of every run at once (each run's points after the run before's),
    and for each pose the index of its run: one vectorised pass for the thousands of runs
    of a boat's path or passes (Hartwell's 8,820 coverage runs: 1.18 -> 0.17 s)."""
    sizes = np.array([len(r) for r in runs], dtype=np.int64)
    rows = [_sample_row(s) for r in runs for s in r]
    starts = np.cumsum(sizes) - sizes
    poses, seg = _sample_rows(rows, starts[sizes > 0], spacing_m, straights_whole)
    run_of_segment = np.repeat(np.arange(len(runs)), sizes)
    return poses, run_of_segment[seg]


def _sample_rows(
    rows_list: list[tuple[float, ...]], run_starts: np.ndarray, spacing_m: float, whole: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Poses along segment rows (see ``_sample_row``), each run of them from ``run_starts``
    on continuous, and the row each pose lies on."""
    rows = np.array(rows_list, dtype=float).reshape(-1, 6)
    x0, y0, h0, length, radius, turn = rows.T
    steps = np.maximum(1, np.ceil(length / spacing_m)).astype(np.int64)
    if whole:
        steps = np.where(radius > 0, steps, 1)
    first = np.ones(len(rows), dtype=np.int64)  # a later segment's start is the one before's end
    first[run_starts[run_starts < len(rows)]] = 0
    counts = steps + 1 - first
    seg = np.repeat(np.arange(len(rows)), counts)
    offsets = np.cumsum(counts) - counts
    j = np.arange(int(counts.sum())) - offsets[seg] + first[seg]
    s = length[seg] * (j / steps[seg])
    h, r, d = h0[seg], radius[seg], turn[seg]
    arc = r > 0
    phi = np.where(arc, h + d * s / np.where(arc, r, 1.0), h)
    x = np.where(arc, x0[seg] - d * r * np.sin(h) + d * r * np.sin(phi), x0[seg] + s * np.cos(h))
    y = np.where(arc, y0[seg] + d * r * np.cos(h) - d * r * np.cos(phi), y0[seg] + s * np.sin(h))
    return np.stack([x, y, phi], axis=-1), seg


def _sample_row(seg: Segment) -> tuple[float, ...]:
    p = seg.start
    if isinstance(seg, Arc):
        return (p.x_m, p.y_m, p.heading_rad, seg.length_m, seg.radius_m, float(seg.turn))
    return (p.x_m, p.y_m, p.heading_rad, seg.length_m, 0.0, 0.0)


def sample_segment(seg: Segment, spacing_m: float) -> np.ndarray:
    """Poses along one segment every <= ``spacing_m``, both ends included, as (N, 3)."""
    n = max(1, math.ceil(seg.length_m / spacing_m))
    return seg.pose_at(np.linspace(0.0, seg.length_m, n + 1))


@dataclass(frozen=True)
class Cell:
    """One boustrophedon cell: a polygon monotone in the sweep direction (shapely, metres)."""

    index: int
    polygon: object = field(repr=False)  # shapely Polygon; typed loosely to keep imports light


@dataclass(frozen=True)
class Pass:
    """One pass: its covering segment from ``a`` to ``b`` (metres) and the strip width it covers.

    Driven "up" means a -> b, "down" means b -> a. A pass that is not straight (a shoreline
    pass) carries its ``route``: the straights and arcs driven up, from ``a`` to ``b``.
    A straight pass with ``lead_in_m`` > 0 is entered that far before its covering segment,
    on its line (a plane's lead-in): its entry pose is the lead-in's start.
    """

    index: int
    cell_index: int
    a: tuple[float, float]
    b: tuple[float, float]
    width_m: float
    route: tuple[Segment, ...] | None = field(default=None, repr=False, compare=False)
    lead_in_m: float = 0.0

    def __post_init__(self) -> None:
        if self.lead_in_m and (self.route is not None or self.lead_in_m < 0):
            raise ValueError(f"a lead-in is >= 0 m on a straight pass, got {self.lead_in_m}")

    @property
    def length_m(self) -> float:
        if self.route is not None:
            return float(sum(s.length_m for s in self.route))
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])

    @property
    def heading_up_rad(self) -> float:
        """Heading at ``a`` when driven up (the whole pass's heading if it is straight)."""
        if self.route is not None:
            return self.route[0].start.heading_rad
        return math.atan2(self.b[1] - self.a[1], self.b[0] - self.a[0])

    def entry(self, reverse: bool) -> Pose:
        """Pose where the pass starts when driven up (``reverse`` False) or down: its lead-in's
        start if it has one."""
        start = self._covering_entry(reverse)
        if not self.lead_in_m:
            return start
        h = start.heading_rad
        back = self.lead_in_m
        return Pose(start.x_m - back * math.cos(h), start.y_m - back * math.sin(h), h)

    def _covering_entry(self, reverse: bool) -> Pose:
        if reverse:
            end = self._end_up()
            return Pose(end.x_m, end.y_m, end.heading_rad + math.pi)
        return Pose(self.a[0], self.a[1], self.heading_up_rad)

    def exit(self, reverse: bool) -> Pose:
        """Pose where the pass ends when driven up (``reverse`` False) or down."""
        if reverse:
            return Pose(self.a[0], self.a[1], self.heading_up_rad + math.pi)
        return self._end_up()

    def segments(self, reverse: bool) -> tuple[Segment, ...]:
        """What the vehicle drives on this pass in the given direction: its coverage segments,
        after its lead-in if it has one."""
        if self.route is None:
            cover = Straight(self._covering_entry(reverse), self.length_m, COVERAGE)
            if not self.lead_in_m:
                return (cover,)
            return (Straight(self.entry(reverse), self.lead_in_m, TRANSIT, lead_in=True), cover)
        if not reverse:
            return self.route
        return tuple(reversed_segment(s) for s in reversed(self.route))

    def _end_up(self) -> Pose:
        if self.route is not None:
            return self.route[-1].end
        return Pose(self.b[0], self.b[1], self.heading_up_rad)


def reversed_segment(seg: Segment) -> Segment:
    """The same piece of ground driven the other way (an arc keeps its circle, turns mirrored)."""
    end = seg.end
    start = Pose(end.x_m, end.y_m, end.heading_rad + math.pi)
    if isinstance(seg, Straight):
        return Straight(start, seg.length_m, seg.kind)  # driven backwards, no longer a lead-in
    return Arc(start, seg.radius_m, -seg.turn, seg.angle_rad, seg.kind)


@dataclass(frozen=True)
class TourStep:
    """One pass of a tour and the direction it is driven in."""

    pass_index: int
    reverse: bool


@dataclass(frozen=True)
class Tour:
    """The solver's answer: passes in order with directions, from ``start`` and back to it.

    A tour that is not ``closed`` ends where its last pass ends (``--finish anywhere``).
    """

    start: Pose
    steps: tuple[TourStep, ...]
    transit_length_m: float
    status: Literal["optimal", "feasible"] = "feasible"
    lower_bound_m: float | None = None
    closed: bool = True
