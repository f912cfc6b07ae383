"""As flown: what a vehicle really covers when an autopilot flies the mission's waypoints.

The same figures for every source of a track: the simulated vehicle (``mission-planner
simulate``), the flying mock autopilot, or ArduPilot SITL (``sitl_scripts/fly_mission.py``).

* ``track``: :class:`FlownTrack`, the sampled track and the mission item it was heading to;
* ``legs``: :func:`mission_geometry`, the mission's legs and passes in metres (pass markers);
* ``report``: :func:`flown_report`, achieved against planned coverage, cross-track, shore;
* ``outputs``: ``track.geojson`` and ``flown.png``.
"""

from mission_planner.flown.legs import LegErrors, MissionGeometry, PassRun, mission_geometry
from mission_planner.flown.report import FlownReport, PassFigures, flown_report, format_report
from mission_planner.flown.track import FlownTrack

__all__ = [
    "FlownReport",
    "FlownTrack",
    "LegErrors",
    "MissionGeometry",
    "PassFigures",
    "PassRun",
    "flown_report",
    "format_report",
    "mission_geometry",
]
