"""mission-planner: shortest Dubins coverage missions from a lake outline to the autopilot.

``plan()`` runs the pipeline; ``build_mission`` turns a path into MAVLink items for a vehicle
profile; ``connect`` opens a link that uploads and verifies them.
"""

from mission_planner.errors import (
    InfeasiblePlan,
    InvalidGeometry,
    InvalidOption,
    LinkError,
    MissionPlannerError,
    SolverGaveUp,
    TooManyItems,
    UploadTimeout,
    VehicleRejected,
)
from mission_planner.link import VerificationFailed, connect
from mission_planner.mission import (
    Mission,
    MissionItem,
    build_mission,
    read_mission,
    split_mission,
    write_mission_files,
)
from mission_planner.planner import Plan, plan

__all__ = [
    "InfeasiblePlan",
    "InvalidGeometry",
    "InvalidOption",
    "LinkError",
    "Mission",
    "MissionItem",
    "MissionPlannerError",
    "Plan",
    "SolverGaveUp",
    "TooManyItems",
    "UploadTimeout",
    "VehicleRejected",
    "VerificationFailed",
    "build_mission",
    "connect",
    "plan",
    "read_mission",
    "split_mission",
    "write_mission_files",
]
