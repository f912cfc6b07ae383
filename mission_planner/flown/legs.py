"""A mission's legs and passes in metres, read from its items and pass markers.

Items are walked in order as ArduPilot's AP_Mission runs them: a NAV command (id <= 95) is a
target; the DO commands after it run when it is reached. So a pass marker after NAV item ``s``
opens a pass when ``s`` is reached, and the pass is flown while the current target is a NAV
item after ``s``, up to and including the one after which the closing marker stands. Legs run
from the previous positioned target (home at the start) to each target, which is the line
ArduPilot's L1 controller tracks and measures its cross-track error from.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mission_planner.errors import InvalidOption
from mission_planner.flown.track import FlownTrack
from mission_planner.mission.markers import pass_marker
from mission_planner.mission.mavlink_enums import MavCmd
from mission_planner.mission.types import Mission, MissionItem

__all__ = [
    "NAV_LAST",
    "LegErrors",
    "MissionGeometry",
    "PassRun",
    "is_nav",
    "mission_geometry",
]

NAV_LAST = 95  # MAV_CMD_NAV_LAST: ArduPilot's AP_Mission::is_nav_cmd
_SELF_POSITIONED = frozenset({MavCmd.NAV_TAKEOFF, MavCmd.NAV_LAND})

ToXY = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def is_nav(item: MissionItem) -> bool:
    """A NAV command: the vehicle goes somewhere (or waits) until it completes."""
    return item.command <= NAV_LAST


@dataclass(frozen=True, eq=False)
class PassRun:
    """One marked pass: flown while the current target is in (``start_seq``, ``end_seq``].

    ``start_seq`` is the NAV item whose completion opens the pass (0: the mission start);
    ``xy_m`` the planned polyline, from where it opens through each of its targets.
    """

    index: int
    start_seq: int
    end_seq: int
    target_seqs: tuple[int, ...]
    xy_m: np.ndarray

    @property
    def length_m(self) -> float:
        return float(np.hypot(*np.diff(self.xy_m, axis=0).T).sum())


@dataclass(frozen=True, eq=False)
class LegErrors:
    """Cross-track error per leg (by target ``seq``): samples, max and mean of |error|, metres."""

    seq: np.ndarray
    samples: np.ndarray
    max_m: np.ndarray
    mean_m: np.ndarray
    on_pass: np.ndarray

    def __len__(self) -> int:
        return int(self.seq.shape[0])


@dataclass(frozen=True, eq=False)
class MissionGeometry:
    """Where each NAV item sends the vehicle and which of them make up passes (metres).

    Arrays are indexed by item ``seq``: ``target_xy`` (NaN where the item is not a positioned
    NAV command), ``origin_xy`` (start of the leg to it), ``pass_of`` (pass index, 0 if none).
    """

    items: tuple[MissionItem, ...]
    home_xy: tuple[float, float]
    target_xy: np.ndarray
    origin_xy: np.ndarray
    pass_of: np.ndarray
    passes: tuple[PassRun, ...]
    marker: str

    @property
    def nav_seqs(self) -> tuple[int, ...]:
        """Seqs of the NAV items, in order (item 0, home, excluded)."""
        return tuple(it.seq for it in self.items[1:] if is_nav(it))

    @property
    def last_nav_seq(self) -> int:
        navs = self.nav_seqs
        return navs[-1] if navs else 0

    def pass_index(self, seq: np.ndarray) -> np.ndarray:
        """Pass index (0: none) for each current-target seq (out-of-range seqs give 0)."""
        s = np.asarray(seq, dtype=np.int64)
        ok = (s >= 0) & (s < self.pass_of.shape[0])
        return np.where(ok, self.pass_of[np.clip(s, 0, self.pass_of.shape[0] - 1)], 0)

    def planned_polyline(self) -> np.ndarray:
        """Home, then every positioned target in order: the mission's own track (metres)."""
        pts = [self.home_xy]
        for seq in self.nav_seqs:
            p = self.target_xy[seq]
            if np.isfinite(p).all():
                pts.append((float(p[0]), float(p[1])))
        return np.asarray(pts, dtype=float)

    def cross_track(self, track: FlownTrack) -> tuple[np.ndarray, LegErrors]:
        """Signed cross-track error of every sample (m, + left of the leg) and per-leg figures.

        Measured from the line through the leg's origin and target, as ArduPilot does; a
        sample heading for an item without a position gets NaN.
        """
        n_items = self.target_xy.shape[0]
        seq = np.clip(track.seq, 0, n_items - 1)
        a = self.origin_xy[seq]
        b = self.target_xy[seq]
        ab = b - a
        length = np.hypot(ab[:, 0], ab[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            ux, uy = ab[:, 0] / length, ab[:, 1] / length
            px, py = track.x_m - a[:, 0], track.y_m - a[:, 1]
            xtrack = ux * py - uy * px
        short = length < 1e-6
        xtrack[short] = np.hypot(track.x_m - b[:, 0], track.y_m - b[:, 1])[short]
        valid = np.isfinite(xtrack) & (track.seq >= 0) & (track.seq < n_items)
        legs = np.unique(seq[valid])
        counts = np.zeros(n_items, dtype=np.int64)
        sums = np.zeros(n_items)
        maxes = np.zeros(n_items)
        absx = np.abs(xtrack[valid])
        np.add.at(counts, seq[valid], 1)
        np.add.at(sums, seq[valid], absx)
        np.maximum.at(maxes, seq[valid], absx)
        errors = LegErrors(
            seq=legs,
            samples=counts[legs],
            max_m=maxes[legs],
            mean_m=sums[legs] / np.maximum(counts[legs], 1),
            on_pass=self.pass_of[legs] > 0,
        )
        return xtrack, errors


def mission_geometry(
    mission: Mission, to_xy: ToXY, *, require_passes: bool = True
) -> MissionGeometry:
    """Legs and marked passes of ``mission``, projected with ``to_xy`` (lon, lat -> metres).

    Raises InvalidOption when the mission marks no pass (see ``mission.markers``) and
    ``require_passes``: without markers there is no telling a pass from a turn, and guessing
    would make the coverage figures lie.
    """
    items = mission.items
    n = len(items)
    if n < 2:
        raise InvalidOption("the mission has no items besides home: nothing to fly")
    if any(it.command == MavCmd.DO_JUMP for it in items):
        raise InvalidOption(
            "the mission uses DO_JUMP; flown coverage is measured on missions that run "
            "straight through (mission-planner writes none)"
        )
    lon = np.array([it.y for it in items], dtype=float)
    lat = np.array([it.x for it in items], dtype=float)
    x, y = to_xy(lon, lat)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    home = (float(x[0]), float(y[0]))
    target = np.full((n, 2), np.nan)
    origin = np.full((n, 2), np.nan)
    last_pos = home
    for it in items[1:]:
        if not is_nav(it):
            continue
        pos = _nav_position(it, (float(x[it.seq]), float(y[it.seq])), home, last_pos)
        if pos is None:
            continue
        target[it.seq] = pos
        origin[it.seq] = last_pos
        last_pos = pos
    passes, markers = _passes(items, target, home)
    if not markers and require_passes:
        raise InvalidOption(
            "the mission marks no passes (a JUMP_TAG or DO_SET_CAM_TRIGG_DIST at each pass start "
            "and end), so its passes cannot be told from its turns; plan it again with "
            "--pass-markers (or --camera-trigger M)"
        )
    pass_of = np.zeros(n, dtype=np.int64)
    for run in passes:
        pass_of[list(run.target_seqs)] = run.index
    return MissionGeometry(
        items=items,
        home_xy=home,
        target_xy=target,
        origin_xy=origin,
        pass_of=pass_of,
        passes=tuple(passes),
        marker=" and ".join(sorted(markers)) or "none",
    )


def _nav_position(
    item: MissionItem,
    xy: tuple[float, float],
    home: tuple[float, float],
    here: tuple[float, float],
) -> tuple[float, float] | None:
    """Where a NAV item sends the vehicle: its location, home for RTL, None if it stays put."""
    if item.command == MavCmd.NAV_RETURN_TO_LAUNCH:
        return home
    if item.is_global and (item.x != 0.0 or item.y != 0.0):
        return xy
    if item.command in _SELF_POSITIONED:
        return here  # ArduPilot takes off / lands where it is when the item has no location
    return None


def _passes(
    items: tuple[MissionItem, ...], target: np.ndarray, home: tuple[float, float]
) -> tuple[list[PassRun], set[str]]:
    """Runs between opening and closing markers; a run left open closes at the last target."""
    runs: list[PassRun] = []
    markers: set[str] = set()
    last_nav = 0
    open_at: int | None = None

    def close(end: int) -> None:
        nonlocal open_at
        if open_at is None:
            return
        start, open_at = open_at, None
        seqs = tuple(
            s
            for s in range(start + 1, end + 1)
            if is_nav(items[s]) and np.isfinite(target[s]).all()
        )
        if not seqs:
            return
        first = home if start == 0 or not np.isfinite(target[start]).all() else target[start]
        xy = np.vstack([np.asarray(first, dtype=float), target[list(seqs)]])
        runs.append(PassRun(len(runs) + 1, start, end, seqs, xy))

    for it in items[1:]:
        if is_nav(it):
            last_nav = it.seq
            continue
        kind = pass_marker(it)
        if kind is None:
            continue
        markers.add(MavCmd(it.command).name)
        if kind == "start":
            close(last_nav)
            open_at = last_nav
        else:
            close(last_nav)
    close(last_nav)
    return runs, markers
