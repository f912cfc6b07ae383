"""The validated plan request: every option check runs here, before any work.

``PlanRequest(...)`` raises :class:`InvalidOption` (one line, naming the option) for a bad value
or a combination that cannot work; a request that exists is one the pipeline can run. It
knows nothing of lakes: the checks that need the lake (a swath wider than it) come with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from mission_planner.coverage.multi.separation import stagger_delays
from mission_planner.coverage.partition import DENSE_MAX_PASSES
from mission_planner.coverage.reductions import parse_graph
from mission_planner.coverage.solvers import SOLVERS
from mission_planner.coverage.trim import check_coverage_target
from mission_planner.coverage.types import FINISHES
from mission_planner.defaults import CLUSTERING, DEFAULT_SHORE_MARGIN_M
from mission_planner.errors import InvalidOption
from mission_planner.mission.profiles import PROFILES

__all__ = ["VEHICLES", "PlanRequest"]

#: The vehicle kinds a plan is laid out for.
VEHICLES = ("plane", "boat")


@dataclass(frozen=True)
class PlanRequest:
    """What to plan (metres, seconds, degrees as documented on :func:`planner.plan`).

    ``vehicle`` has no default: a plane's transits may cross land, a boat's never do, and a
    library default that differs from the CLI's gave two plans for one command line. The
    speed defaults to that vehicle's profile, as on the command line.
    """

    swath_width: float
    turn_radius: float
    angle_deg: float | None = None
    start_lonlat: tuple[float, float] | None = None
    solver: str = "native"
    graph: str = "complete"
    time_limit_s: float = 10.0
    seed: int = 0
    iterations: int | None = None
    speed_m_s: float | None = None
    vehicles: int = 1
    clustering: str = "route"
    dense_max_passes: int = DENSE_MAX_PASSES
    vehicle: str | None = None
    shore_margin_m: float = DEFAULT_SHORE_MARGIN_M
    coverage_target: float = 1.0
    stagger_s: float = 0.0
    fence: str | FilePath | dict[str, Any] | None = None
    finish: str = "start"
    lead_in_m: float = 0.0

    def __post_init__(self) -> None:
        if self.vehicle not in VEHICLES:
            raise InvalidOption(
                f"vehicle must be 'plane' or 'boat' (there is no default), got {self.vehicle!r}"
            )
        if self.speed_m_s is None:
            object.__setattr__(self, "speed_m_s", PROFILES[self.vehicle].speed_m_s)
        for ok, message in self._value_checks():
            if not ok:
                raise InvalidOption(message)
        object.__setattr__(self, "coverage_target", check_coverage_target(self.coverage_target))
        stagger_delays(self.vehicles, self.stagger_s)  # a bad --stagger-s
        parse_graph(self.graph)  # a typo in --graph
        self._check_combinations()

    def _value_checks(self) -> list[tuple[bool, str]]:
        r, w = self.turn_radius, self.swath_width
        angle = self.angle_deg
        return [
            (math.isfinite(w) and w > 0, f"--swath-width must be > 0 m, got {w}"),
            (math.isfinite(r) and r >= 0, f"--turn-radius must be >= 0 m, got {r}"),
            (r <= 100_000, f"--turn-radius {r} m is absurd (over 100 km)"),
            (
                math.isfinite(self.time_limit_s) and self.time_limit_s > 0,
                f"--time-limit must be > 0 s, got {self.time_limit_s}",
            ),
            (
                self.iterations is None or self.iterations >= 0,
                f"--iterations must be >= 0, got {self.iterations}",
            ),
            (
                math.isfinite(self.speed_m_s) and self.speed_m_s > 0,
                f"--speed must be > 0 m/s, got {self.speed_m_s}",
            ),
            (self.vehicles >= 1, f"--vehicles must be >= 1, got {self.vehicles}"),
            (
                angle is None or math.isfinite(angle),
                f"--angle must be a number of degrees or 'auto', got {angle}",
            ),
            (
                self.solver in SOLVERS,
                f"unknown solver {self.solver!r}; choose one of {', '.join(sorted(SOLVERS))}",
            ),
            (
                self.clustering in CLUSTERING,
                f"unknown --clustering {self.clustering!r}; choose one of {', '.join(CLUSTERING)}",
            ),
            (
                self.finish in FINISHES,
                f"--finish must be one of {', '.join(FINISHES)}, got {self.finish!r}",
            ),
            (
                math.isfinite(self.lead_in_m) and self.lead_in_m >= 0,
                f"--lead-in must be >= 0 m, got {self.lead_in_m}",
            ),
        ]

    def _check_combinations(self) -> None:
        if self.lead_in_m and (self.vehicle != "plane" or self.fence is not None):
            raise InvalidOption(
                "--lead-in is for a plane in free airspace: it leaves the turns to the "
                "autopilot, and a boat's or a fenced plane's turns must keep to the water"
            )
        if self.vehicle == "boat" and self.fence is not None:
            raise InvalidOption("--fence is for planes: a boat's path keeps to the lake already")
        if self.vehicle == "boat" and self.turn_radius <= 0:
            raise InvalidOption(
                "--turn-radius must be > 0 m for a boat: its turns are kept inside the water "
                "with clearance proportional to the radius (the boat profile's is 8 m)"
            )
        if self.graph != "complete" and self.vehicles > 1:
            raise InvalidOption("--graph reductions apply to one vehicle; use --vehicles 1")
        if self.finish == "anywhere" and self.vehicles > 1:
            raise InvalidOption(
                "--finish anywhere applies to one vehicle: a fleet's routes all come back to "
                "the start; use --finish start with --vehicles"
            )

    @property
    def closed(self) -> bool:
        """The tour comes back to its start."""
        return self.finish == "start"

    @property
    def free_plane(self) -> bool:
        """A plane with no fence, alone, on the complete graph: the tour-aware trim applies
        (a reduction's parity rules would not hold for the renumbered passes)."""
        return (
            self.vehicle == "plane"
            and self.fence is None
            and self.vehicles == 1
            and self.graph == "complete"
        )
