"""The autopilot's safety net from the plan: a fence from the water, rally points, parameters."""

from mission_planner.geofence.net import (
    FenceOptions,
    FenceSet,
    FenceShape,
    SafetyNet,
    fence_fits,
    plan_safety_net,
    refuse_unfenced,
)
from mission_planner.geofence.params import fence_parameters, parameter_file_text

__all__ = [
    "FenceOptions",
    "FenceSet",
    "FenceShape",
    "SafetyNet",
    "fence_fits",
    "fence_parameters",
    "parameter_file_text",
    "plan_safety_net",
    "refuse_unfenced",
]
