"""Shared by the link tests: fast protocol timers on both sides and ready-made missions."""

from __future__ import annotations

from mission_planner.link import ProtocolTiming
from mission_planner.mission import PROFILES, Mission, build_mission, get_profile
from mission_planner.sim.mock_autopilot import MockTiming
from mission_planner.testing.survey import LocalProjection, lawnmower_path

PROJ = LocalProjection()

# The mock answers within a millisecond on loopback, so both sides may re-request fast.
FAST_MOCK = MockTiming(rerequest_s=0.01, upload_timeout_s=3.0, heartbeat_s=0.1)
FAST_GCS = ProtocolTiming(
    heartbeat_timeout_s=3.0,
    retry_s=0.2,
    item_retry_s=0.02,
    idle_timeout_s=1.5,
    statustext_linger_s=0.2,
)
FAST_CLI = [
    "--heartbeat-timeout",
    "3",
    "--retry",
    "0.2",
    "--item-retry",
    "0.02",
    "--idle-timeout",
    "1.5",
]


def plane_600() -> Mission:
    """A 600-item ArduPlane survey: takeoff, 65 camera passes, landing approach."""
    m = build_mission(
        lawnmower_path(65),
        PROJ.to_lonlat,
        get_profile("plane"),
        home_lonlat=PROJ.origin,
        arc_tolerance_m=0.3,
        camera_trigger_m=10.0,
    )
    assert len(m.items) == 600
    return m


def boat_mission(passes: int = 6, **kw) -> Mission:
    return build_mission(
        lawnmower_path(passes), PROJ.to_lonlat, PROFILES["boat"], home_lonlat=PROJ.origin, **kw
    )
