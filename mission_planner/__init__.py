"""mission-planner: shortest Dubins coverage missions from a lake outline to the autopilot.

``plan()`` runs the pipeline; ``build_mission`` turns a path into MAVLink items for a vehicle
profile; ``connect`` opens a link that uploads and verifies them.

The names below load their modules on first use (PEP 562), so ``import mission_planner`` and
the light commands (``--help``, ``download``, ``clear``) do not pay for numba, OR-Tools, SciPy
or matplotlib; the error family is loaded at once.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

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

if TYPE_CHECKING:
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

_LAZY = {
    "VerificationFailed": "mission_planner.link",
    "connect": "mission_planner.link",
    "Mission": "mission_planner.mission",
    "MissionItem": "mission_planner.mission",
    "build_mission": "mission_planner.mission",
    "read_mission": "mission_planner.mission",
    "split_mission": "mission_planner.mission",
    "write_mission_files": "mission_planner.mission",
    "Plan": "mission_planner.planner",
    "plan": "mission_planner.planner",
}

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


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mission_planner' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value
