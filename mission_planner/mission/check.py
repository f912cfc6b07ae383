"""Does a mission, as its items say, cover its vehicle's share of the lake? Checked from the items.

The places the mission sends the vehicle (:func:`~mission_planner.mission.build.flown_positions`,
degrees on the 1e-7 grid that every file format holds exactly) are mapped back to metres. A leg
between two consecutive places is a coverage leg when it runs along the vehicle's passes: its
ends within ``LEG_TOLERANCE_M`` of them (the degree grid and the projection round trip move a
point about a centimetre), points between them within that plus the arc tolerance. The share
is the lake within half a swath of the vehicle's passes; what the mission covers is the lake
within half a swath of its coverage legs (the same buffer as
:mod:`mission_planner.coverage.verify`).
Legs are recognised by the passes, not by how the builder tagged them, so the check does not
trust the builder: a pass the items skip, a moved waypoint, a wrong projection or a sortie cut
that loses a piece all show up as share not covered.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon

from mission_planner.coverage.types import Pass
from mission_planner.coverage.verify import lines_covered, pass_lines
from mission_planner.errors import UnsafePlan
from mission_planner.mission.build import flown_positions
from mission_planner.mission.types import Mission

__all__ = [
    "LEG_TOLERANCE_M",
    "MIN_SHARE_COVERAGE",
    "FromLonLat",
    "MissionMissesShare",
    "ShareCoverage",
    "check_share_coverage",
    "coverage_legs",
    "fleet_share_coverage",
    "mission_track_xy",
    "share_coverage",
    "track_inside",
]

FromLonLat = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

#: A mission position this close to a pass (metres) lies on it: 1e-7 degrees is about 1 cm.
LEG_TOLERANCE_M = 0.05
#: Points along a leg that must all lie on passes for it to be a coverage leg.
_LEG_SAMPLES = 9
#: The least fraction of its share a mission may cover. Exact missions reach 1 - 1e-5 or so
#: (centimetre rounding of the ends); 0.1 % more is slack, a skipped pass is far beyond it.
MIN_SHARE_COVERAGE = 0.999


class MissionMissesShare(UnsafePlan):
    """A vehicle's mission items do not drive over the passes it was given."""


@dataclass(frozen=True)
class ShareCoverage:
    """How much of a vehicle's share (the lake near its passes) its mission covers."""

    fraction: float
    share_area_m2: float
    missed_area_m2: float
    coverage_legs: int
    passes: int


def mission_track_xy(mission: Mission, from_lonlat: FromLonLat) -> np.ndarray:
    """(n, 2) metres of every place the mission sends the vehicle, in order, home first."""
    pts = flown_positions(mission.items)
    if not pts:
        return np.zeros((0, 2))
    lat, lon = np.array(pts, dtype=float).T
    x, y = from_lonlat(lon, lat)
    return np.column_stack([np.asarray(x, float), np.asarray(y, float)])


def track_inside(
    mission: Mission,
    from_lonlat: FromLonLat,
    region: Polygon | MultiPolygon,
    spacing_m: float = 1.0,
) -> tuple[float, tuple[float, float] | None]:
    """Share of the mission's track (:func:`mission_track_xy`: straight from place to place,
    home again on RTL) inside ``region``, sampled every ``spacing_m``; and the first sample
    outside it (metres), if any."""
    xy = mission_track_xy(mission, from_lonlat)
    if len(xy) < 2:
        return 1.0, None
    samples = [xy[:1]]
    for a, b in itertools.pairwise(xy):
        k = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing_m)))
        samples.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    points = np.concatenate(samples)
    shapely.prepare(region)
    inside = shapely.contains_xy(region, points[:, 0], points[:, 1])
    if inside.all():
        return 1.0, None
    first = points[int(np.argmin(inside))]
    return float(inside.mean()), (float(first[0]), float(first[1]))


# A leg shorter than this goes nowhere and covers nothing (metres).
_ZERO_LEG_M = 1e-6


def coverage_legs(
    track_xy: np.ndarray,
    passes: Sequence[Pass],
    tol_m: float = LEG_TOLERANCE_M,
    slack_m: float = 0.0,
) -> list[np.ndarray]:
    """The legs (each a (2, 2) array) that run along the passes, end to end.

    A leg counts when its ends lie on passes (within ``tol_m``) and ``_LEG_SAMPLES`` points
    spread between them do too (within ``tol_m + slack_m``: a chord of a curved pass strays up
    to the arc tolerance from it). One leg may run along two passes that meet in line (the
    builder merges them); a transit between two passes in line does not count.
    """
    if not passes:
        return []
    return _legs_along(track_xy, _pass_tree(pass_lines(passes)), tol_m, slack_m)


def _pass_tree(lines: Sequence[LineString]) -> shapely.STRtree:
    return shapely.STRtree(np.array(lines, dtype=object))


def _legs_along(
    track_xy: np.ndarray, tree: shapely.STRtree, tol_m: float, slack_m: float
) -> list[np.ndarray]:
    """:func:`coverage_legs` against the passes' lines in ``tree`` (built once for a
    campaign's sorties: rebuilding them per sortie was 0.9 s each on Lake Murray)."""
    if len(track_xy) < 2:
        return []
    a, b = track_xy[:-1], track_xy[1:]
    f = np.linspace(0.0, 1.0, _LEG_SAMPLES)
    samples = a[:, None, :] + f[None, :, None] * (b - a)[:, None, :]  # (legs, k, 2)
    reach = np.where(np.isin(np.arange(len(f)), (0, len(f) - 1)), tol_m, tol_m + slack_m)
    flat = shapely.points(samples.reshape(-1, 2))
    found, _ = tree.query(flat, "dwithin", distance=np.tile(reach, len(a)))
    on = np.zeros(len(flat), dtype=bool)
    on[found] = True
    moves = np.hypot(*(b - a).T) > _ZERO_LEG_M  # e.g. home to a boat's start waypoint there
    along = np.flatnonzero(on.reshape(samples.shape[:2]).all(axis=1) & moves)
    return [track_xy[k : k + 2] for k in along]


def share_coverage(
    missions: Sequence[Mission],
    passes: Sequence[Pass],
    lake: MultiPolygon | Polygon,
    swath_width_m: float,
    from_lonlat: FromLonLat,
    slack_m: float = 0.0,
) -> ShareCoverage:
    """Fraction of the vehicle's share that its missions' (sorties') coverage legs cover.

    ``slack_m`` (the arc tolerance) narrows the share by that much on each side: a curved
    pass is flown as chords up to that far from it, and may miss its outermost rim.
    """
    drawn = pass_lines(passes)
    tree = _pass_tree(drawn) if drawn else None
    legs = [
        leg
        for m in missions
        if tree is not None
        for leg in _legs_along(mission_track_xy(m, from_lonlat), tree, LEG_TOLERANCE_M, slack_m)
    ]
    lines = MultiLineString(drawn)
    share = shapely.intersection(
        lake, lines_covered(lines, max(swath_width_m - 2.0 * slack_m, 0.0))
    )
    covered = lines_covered(MultiLineString(legs), swath_width_m) if legs else Polygon()
    missed = float(shapely.difference(share, covered).area)
    area = float(share.area)
    fraction = 1.0 - missed / area if area > 0 else 1.0
    return ShareCoverage(fraction, area, missed, len(legs), len(passes))


def check_share_coverage(
    coverage: ShareCoverage, who: str, minimum: float = MIN_SHARE_COVERAGE
) -> None:
    """Raise MissionMissesShare, naming ``who`` and the shortfall, below ``minimum``."""
    if coverage.fraction >= minimum:
        return
    raise MissionMissesShare(
        f"{who}: the mission items cover only {100 * coverage.fraction:.3f} % of the lake near "
        f"its {coverage.passes} passes ({coverage.missed_area_m2:.0f} m² missed, "
        f"{coverage.coverage_legs} coverage legs found; at least {100 * minimum:.1f} % needed); "
        "nothing was written. The mission builder lost or moved part of this vehicle's passes: "
        "please report it with the command line"
    )


def fleet_share_coverage(
    shares: Sequence[Sequence[Pass]],
    missions: Sequence[Sequence[Mission]],
    lake: MultiPolygon | Polygon,
    swath_width_m: float,
    from_lonlat: FromLonLat,
    slack_m: float = 0.0,
) -> list[ShareCoverage]:
    """Every vehicle's missions (its sorties) against its passes; raises on the first short one.

    ``shares[v]`` are vehicle v's passes and ``missions[v]`` its mission(s). A single vehicle
    is named "the mission" in the error, several "vehicle N" (from 1). ``slack_m``: as in
    :func:`share_coverage`.
    """
    out = []
    for v, (passes, mine) in enumerate(zip(shares, missions, strict=True)):
        coverage = share_coverage(mine, passes, lake, swath_width_m, from_lonlat, slack_m)
        check_share_coverage(coverage, "the mission" if len(shares) == 1 else f"vehicle {v + 1}")
        out.append(coverage)
    return out
