"""The flown track: samples of time, position, heading and the mission item being flown to.

Positions are metres in the caller's frame (the lake's UTM zone for reports). ``seq`` is the
NAV item the vehicle was heading to when the sample was taken (MAVLink's MISSION_CURRENT), so
a sample is "on a pass" exactly when its ``seq`` is one of that pass's targets.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["FlownTrack", "ToXY"]

ToXY = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""lon/lat degrees (arrays) -> metres (arrays)."""


@dataclass(frozen=True, eq=False)
class FlownTrack:
    """A sampled track (arrays of one length) and how the flight ended.

    ``heading_rad`` follows the internal convention (counter-clockwise from +easting); NaN
    where the source did not say. ``alt_m`` is relative to home. ``completed`` is True when the
    mission ran to its end on its own (``end_reason`` says how, or why not). ``reached`` lists
    the items the vehicle reported reached, in order.
    """

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    heading_rad: np.ndarray
    seq: np.ndarray
    alt_m: np.ndarray
    completed: bool
    end_reason: str
    reached: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        floats = ("t_s", "x_m", "y_m", "heading_rad", "alt_m")
        for name in floats:
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))
        object.__setattr__(self, "seq", np.asarray(self.seq, dtype=np.int64))
        n = self.t_s.shape[0]
        for name in (*floats, "seq"):
            arr = getattr(self, name)
            if arr.ndim != 1 or arr.shape[0] != n:
                raise ValueError(f"FlownTrack.{name} must be a 1-D array of {n} samples")

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    @property
    def xy_m(self) -> np.ndarray:
        """(n, 2) positions."""
        return np.column_stack([self.x_m, self.y_m])

    @property
    def duration_s(self) -> float:
        """Time from the first sample to the last."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self) else 0.0

    @property
    def length_m(self) -> float:
        """Length of the sampled polyline."""
        if len(self) < 2:
            return 0.0
        return float(np.hypot(np.diff(self.x_m), np.diff(self.y_m)).sum())

    @classmethod
    def from_lonlat(
        cls,
        t_s: np.ndarray,
        lon_deg: np.ndarray,
        lat_deg: np.ndarray,
        to_xy: ToXY,
        *,
        heading_deg: np.ndarray | None = None,
        seq: np.ndarray,
        alt_m: np.ndarray | None = None,
        completed: bool,
        end_reason: str,
        reached: tuple[int, ...] = (),
    ) -> FlownTrack:
        """A track from lon/lat samples (as MAVLink reports them), projected with ``to_xy``.

        ``heading_deg`` is a compass heading (clockwise from north), as in GLOBAL_POSITION_INT.
        The few-tenths-of-a-degree between grid and true north in a UTM zone is ignored.
        """
        lon = np.asarray(lon_deg, dtype=float)
        lat = np.asarray(lat_deg, dtype=float)
        if lon.size:
            x, y = to_xy(lon, lat)
        else:
            x, y = np.zeros(0), np.zeros(0)
        if heading_deg is None:
            heading = np.full(lon.shape, np.nan)
        else:
            heading = np.radians(90.0 - np.asarray(heading_deg, dtype=float))
        alt = np.zeros(lon.shape) if alt_m is None else np.asarray(alt_m, dtype=float)
        return cls(
            t_s=np.asarray(t_s, dtype=float),
            x_m=np.asarray(x, dtype=float),
            y_m=np.asarray(y, dtype=float),
            heading_rad=heading,
            seq=np.asarray(seq),
            alt_m=alt,
            completed=completed,
            end_reason=end_reason,
            reached=reached,
        )
