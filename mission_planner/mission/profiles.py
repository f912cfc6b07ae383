"""Vehicle profiles: what an ArduPilot boat or plane needs in its mission, chosen by name.

A profile is plain data (speeds, radii, altitudes, item limit, MAVLink vehicle/firmware types).
``get_profile`` looks one up and applies the user's overrides; an unknown name lists the choices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

from mission_planner.errors import InvalidOption
from mission_planner.mission.geofence import FENCE_STORAGE_BYTES
from mission_planner.mission.mavlink_enums import MavAutopilot, MavType

__all__ = [
    "ARDUPLANE_L1_DAMPING",
    "ARDUPLANE_L1_PERIOD_S",
    "END_ACTIONS",
    "LEAD_IN_L1",
    "PROFILES",
    "EndAction",
    "VehicleProfile",
    "get_profile",
    "plane_lead_in_m",
]

EndAction = Literal["rtl", "hold", "land"]
END_ACTIONS: tuple[str, ...] = ("rtl", "hold", "land")

#: ArduPlane's L1 guidance defaults, NAVL1_PERIOD and NAVL1_DAMPING (AP_L1_Control.cpp's
#: var_info: PERIOD 17, DAMPING 0.75); its L1 distance is damping x period x speed / pi.
ARDUPLANE_L1_PERIOD_S = 17.0
ARDUPLANE_L1_DAMPING = 0.75
#: A plane's lead-in before each pass, in L1 distances: the shortest that flew both of
#: bench/plane_turns.py's lakes with at least the coverage of sampled turns in calm air.
LEAD_IN_L1 = 1.5


def plane_lead_in_m(speed_m_s: float) -> float:
    """The lead-in a plane at ``speed_m_s`` aligns on before a pass (``LEAD_IN_L1`` x L1)."""
    return LEAD_IN_L1 * ARDUPLANE_L1_DAMPING * ARDUPLANE_L1_PERIOD_S * speed_m_s / math.pi


@dataclass(frozen=True)
class VehicleProfile:
    """Mission defaults for one kind of vehicle.

    ``altitude_m`` is relative to home (a boat's is 0). ``max_items`` counts item 0 (home);
    655 is what ArduPilot fits in the mission storage of 16 KB-storage boards.
    ``speed_type`` is DO_CHANGE_SPEED's param1 (0 airspeed, 1 ground speed).
    ``endurance_h`` is how long one battery lasts at the survey speed: every sortie fits it,
    less the reserve (``--endurance``, ``--reserve``). ``fence_points`` is what its fence
    storage holds (``--fence-points``).
    """

    name: str
    firmware: str
    mav_type: int
    mav_autopilot: int
    speed_m_s: float
    speed_type: int
    turn_radius_m: float
    altitude_m: float
    acceptance_radius_m: float
    max_items: int
    endurance_h: float
    end: EndAction
    ends_allowed: tuple[str, ...]
    takeoff_pitch_deg: float = 0.0
    land_approach_m: float = 0.0
    land_approach_alt_m: float = 0.0
    #: fence points the vehicle stores: ArduPilot's AC_PolyFence_loader ``max_items()`` is
    #: its fence storage / 8, and StorageManager.cpp gives Rover and Plane 672 bytes on boards
    #: with 16 KB of storage or more (CubeOrange, SITL): 84 (``mission.geofence``)
    fence_points: int = FENCE_STORAGE_BYTES // 8

    def __post_init__(self) -> None:
        for name in ("speed_m_s", "turn_radius_m", "acceptance_radius_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidOption(f"vehicle {self.name}: {name} must be > 0, got {value}")
        if not (math.isfinite(self.endurance_h) and self.endurance_h > 0):
            raise InvalidOption(
                f"vehicle {self.name}: --endurance must be > 0 h, got {self.endurance_h:g}"
            )
        if not (math.isfinite(self.altitude_m) and self.altitude_m >= 0):
            raise InvalidOption(
                f"vehicle {self.name}: altitude_m must be >= 0, got {self.altitude_m}"
            )
        if not 2 <= self.max_items <= 0xFFFF:
            raise InvalidOption(
                f"vehicle {self.name}: max_items must be 2..65535, got {self.max_items}"
            )
        if self.end not in self.ends_allowed:
            raise InvalidOption(
                f"vehicle {self.name}: end action {self.end!r} is not one of "
                f"{', '.join(self.ends_allowed)}"
            )


PROFILES: dict[str, VehicleProfile] = {
    "boat": VehicleProfile(
        name="boat",
        firmware="ArduRover",
        mav_type=MavType.SURFACE_BOAT,
        mav_autopilot=MavAutopilot.ARDUPILOTMEGA,
        speed_m_s=2.0,
        speed_type=1,
        turn_radius_m=8.0,
        altitude_m=0.0,
        acceptance_radius_m=2.0,
        max_items=655,
        # Survey USVs run 4-8 h on a battery at 1-3 m/s (surveyingpedia.com's USV glossary;
        # the 2-8 h): the low end, so a default plan never outlasts a small boat.
        endurance_h=4.0,
        end="rtl",
        ends_allowed=("rtl", "hold"),
    ),
    "plane": VehicleProfile(
        name="plane",
        firmware="ArduPlane",
        mav_type=MavType.FIXED_WING,
        mav_autopilot=MavAutopilot.ARDUPILOTMEGA,
        speed_m_s=18.0,
        speed_type=0,
        turn_radius_m=50.0,
        altitude_m=100.0,
        acceptance_radius_m=10.0,
        max_items=655,
        # Electric mapping fixed-wings fly about 1-1.5 h at cruise: the low end.
        endurance_h=1.0,
        end="land",
        ends_allowed=("rtl", "hold", "land"),
        takeoff_pitch_deg=15.0,
        land_approach_m=400.0,
        land_approach_alt_m=30.0,
    ),
}


def get_profile(
    name: str,
    *,
    speed_m_s: float | None = None,
    turn_radius_m: float | None = None,
    altitude_m: float | None = None,
    acceptance_radius_m: float | None = None,
    max_items: int | None = None,
    end: str | None = None,
    endurance_h: float | None = None,
) -> VehicleProfile:
    """The profile called ``name`` with any given overrides applied (and checked)."""
    try:
        base = PROFILES[name]
    except KeyError:
        raise InvalidOption(
            f"unknown vehicle {name!r}; choose one of {', '.join(sorted(PROFILES))}"
        ) from None
    if end is not None and end not in END_ACTIONS:
        raise InvalidOption(f"unknown end action {end!r}; choose one of {', '.join(END_ACTIONS)}")
    overrides = {
        "speed_m_s": speed_m_s,
        "turn_radius_m": turn_radius_m,
        "altitude_m": altitude_m,
        "acceptance_radius_m": acceptance_radius_m,
        "max_items": max_items,
        "end": end,
        "endurance_h": endurance_h,
    }
    changes = {k: v for k, v in overrides.items() if v is not None}
    if name == "boat" and changes.get("altitude_m", 0.0) != 0.0:
        raise InvalidOption("vehicle boat: --altitude applies to planes only (a boat's is 0)")
    return replace(base, **changes)
