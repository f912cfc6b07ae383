"""mission-planner: shortest Dubins coverage missions from a lake outline to the autopilot."""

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

__all__ = [
    "InfeasiblePlan",
    "InvalidGeometry",
    "InvalidOption",
    "LinkError",
    "MissionPlannerError",
    "SolverGaveUp",
    "TooManyItems",
    "UploadTimeout",
    "VehicleRejected",
]
