"""Value types of the campaign stage: launch sites and sorties (metres inside, lon/lat kept)."""

from __future__ import annotations

from dataclasses import dataclass, field

from mission_planner.coverage.types import Pass, Path, Tour
from mission_planner.mission.types import Mission

__all__ = ["Campaign", "LaunchSite", "Sortie"]


@dataclass(frozen=True)
class LaunchSite:
    """Where sorties start and end: a boat ramp or a plane's field.

    ``xy_m`` is where the vehicle is put in (a boat's is snapped into its routing water);
    ``moved_m`` how far that is from what was given; ``given`` False when the planner chose it.
    """

    index: int
    xy_m: tuple[float, float]
    lonlat: tuple[float, float]
    moved_m: float
    given: bool


@dataclass(frozen=True)
class Sortie:
    """One trip from a site and back: its tour (passes in order), path and mission as written.

    ``length_m`` is measured on the mission's items (what the autopilot is sent), ways out and
    back included; ``way_m`` is the part of the path before the first pass and after the last.
    """

    vehicle: int
    number: int
    site: int
    tour: Tour = field(repr=False)
    path: Path = field(repr=False)
    mission: Mission = field(repr=False)
    length_m: float
    way_m: float
    items: int

    @property
    def passes(self) -> int:
        return len(self.tour.steps)


@dataclass(frozen=True)
class Campaign:
    """Every sortie of a survey, per vehicle in the order flown, and how they were found."""

    sites: tuple[LaunchSite, ...]
    sorties: tuple[Sortie, ...]
    budget_m: float
    method: str
    speed_m_s: float
    #: the passes the sorties' steps index: the plan's, those too long for a sortie cut
    #: into pieces (``campaign.pieces``)
    passes: tuple[Pass, ...]

    @property
    def length_m(self) -> float:
        return float(sum(s.length_m for s in self.sorties))

    @property
    def way_m(self) -> float:
        return float(sum(s.way_m for s in self.sorties))

    def vehicle_lengths_m(self, vehicles: int) -> list[float]:
        """Each vehicle's sorties end to end (flown one after another)."""
        out = [0.0] * vehicles
        for s in self.sorties:
            out[s.vehicle] += s.length_m
        return out
