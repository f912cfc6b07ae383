"""The vehicle parameters a mission relies on: the one place that says which, and why.

A mission file cannot carry autopilot parameters, yet some missions only fly as planned when
the vehicle is set up for them. Each rule below names the parameter, the values that work, the
value ``upload --set-params`` writes, and the ArduPilot source that makes it matter.
``vehicle_parameters(mission)`` lists those this mission needs; the plan prints them, and
``upload`` reads them from the vehicle and warns (``link.params``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mission_planner.mission.mavlink_enums import MavCmd
from mission_planner.mission.types import Mission

__all__ = ["ParamRequirement", "vehicle_parameters"]


@dataclass(frozen=True)
class ParamRequirement:
    """One parameter the mission needs: ``accepts(value)``, and what to set with a flag."""

    name: str
    why: str
    allowed: tuple[float, ...] = ()  # these values exactly, or
    at_most: float | None = None  # no more than this
    set_to: float | None = None  # what --set-params writes (None: never set automatically)
    blocks: bool = False  # with a wrong value the vehicle will not fly the mission at all
    unit: str = ""

    def accepts(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        if self.allowed and not any(value == v for v in self.allowed):
            return False
        return self.at_most is None or value <= self.at_most + 1e-6

    @property
    def wanted(self) -> str:
        """The accepted values in words: "1 or 2", "at most 2"."""
        if self.allowed:
            values = [f"{v:g}" for v in self.allowed]
            return values[0] if len(values) == 1 else ", ".join(values[:-1]) + " or " + values[-1]
        return f"at most {self.at_most:g}{' ' + self.unit if self.unit else ''}"

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "wanted": self.wanted, "why": self.why}


def _plane_rules(mission: Mission) -> list[ParamRequirement]:
    rules = []
    if any(it.command == MavCmd.DO_LAND_START for it in mission.items):
        # ArduPlane/AP_Arming_Plane.cpp, mission_checks(): with RTL_AUTOLAND 0 and a
        # DO_LAND_START in the mission, arming fails "DO_LAND_START set and RTL_AUTOLAND
        # disabled". RTL_AUTOLAND (ArduPlane/Parameters.cpp) defaults to 0; 1 flies home then
        # lands by the DO_LAND_START sequence, 2 goes to that sequence directly.
        rules.append(
            ParamRequirement(
                "RTL_AUTOLAND",
                "the mission has DO_LAND_START: with 0 (ArduPlane's default) the plane refuses "
                "to arm (PreArm: DO_LAND_START set and RTL_AUTOLAND disabled)",
                allowed=(1.0, 2.0),
                set_to=2.0,
                blocks=True,
            )
        )
    return rules


def _boat_rules(mission: Mission) -> list[ParamRequirement]:
    radii = [
        it.param2 for it in mission.items[1:] if it.command == MavCmd.NAV_WAYPOINT and it.param2
    ]
    if not radii:
        return []
    # ArduRover keeps no acceptance radius per waypoint (AP_Mission stores only the hold time
    # for Rover; the read-backs in ../shared/sitl_records show param2 dropped): it reaches every
    # waypoint within WP_RADIUS (libraries/AR_WPNav/AR_WPNav.cpp, default 2 m). A larger one cuts
    # the corners the plan's coverage and shore clearance were checked with.
    planned = min(radii)
    return [
        ParamRequirement(
            "WP_RADIUS",
            f"ArduRover ignores a waypoint's own acceptance radius ({planned:g} m planned) and "
            "turns for the next one within WP_RADIUS; a larger one cuts corners",
            at_most=planned,
            unit="m",
        )
    ]


_RULES = {"plane": _plane_rules, "boat": _boat_rules}


def vehicle_parameters(missions: Mission | Sequence[Mission]) -> list[ParamRequirement]:
    """What the mission(s) need from the vehicle's parameters, one rule per parameter."""
    group = [missions] if isinstance(missions, Mission) else list(missions)
    found: dict[str, ParamRequirement] = {}
    for mission in group:
        rules = _RULES.get(mission.vehicle)
        for rule in rules(mission) if rules is not None else []:
            old = found.get(rule.name)
            if old is None or (
                rule.at_most is not None and old.at_most is not None and rule.at_most < old.at_most
            ):
                found[rule.name] = rule
    return list(found.values())
