"""Names and defaults the command line shows, in a module that imports nothing heavy.

``mission-planner --help``, ``download`` and ``clear`` build their parsers from these without
loading numba, OR-Tools, SciPy or matplotlib; the packages that use them re-export them.
"""

from __future__ import annotations

__all__ = [
    "CLUSTERING",
    "DEFAULT_RESERVE",
    "DEFAULT_SHORE_MARGIN_M",
    "FLOWN_VEHICLES",
]

#: Default distance a boat keeps from the mapped shoreline: GPS error plus outline error.
DEFAULT_SHORE_MARGIN_M = 5.0
#: The share of a battery every sortie leaves unused (wind, current, a detour, ageing cells).
DEFAULT_RESERVE = 0.2

#: The ``--clustering`` choices for several vehicles; the first is the default.
CLUSTERING: tuple[str, ...] = ("route", "area")

#: The vehicles ``simulate`` and ``sitl_scripts/fly_mission.py`` fly.
FLOWN_VEHICLES: tuple[str, ...] = ("boat", "plane")
