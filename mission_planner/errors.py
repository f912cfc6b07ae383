"""One exception family for everything the planner, the mission writer and the link can refuse."""

from __future__ import annotations

__all__ = [
    "InfeasiblePlan",
    "InvalidGeometry",
    "InvalidOption",
    "LinkError",
    "MissionPlannerError",
    "SolverGaveUp",
    "TooManyItems",
    "UnsafePlan",
    "UploadTimeout",
    "VehicleRejected",
]


class MissionPlannerError(Exception):
    """Base of every error this package raises on purpose; the CLI prints it as one line."""


class InvalidGeometry(MissionPlannerError):
    """The input outline is unusable; the message names the feature and the coordinate."""


class InvalidOption(MissionPlannerError):
    """A parameter is out of range or not one of the valid choices (which the message lists)."""


class InfeasiblePlan(MissionPlannerError):
    """No valid plan exists for these inputs (e.g. a reduction left no tour)."""


class UnsafePlan(InfeasiblePlan):
    """A path or mission that would leave safe water or its fence, or miss its own share of
    the passes: refused by the library itself, so no caller can send it to a vehicle."""


class SolverGaveUp(MissionPlannerError):
    """The solver found no tour within its limits."""


class LinkError(MissionPlannerError):
    """Talking to the vehicle failed."""


class UploadTimeout(LinkError):
    """The vehicle stopped answering during a mission transfer."""


class VehicleRejected(LinkError):
    """The vehicle answered a MISSION_ACK other than ACCEPTED (``result``: the enum name).

    ``capacity`` is the item count a NO_SPACE refusal said the vehicle stores (None: unsaid).
    """

    def __init__(self, message: str, result: str = "", capacity: int | None = None) -> None:
        super().__init__(message)
        self.result = result
        self.capacity = capacity


class TooManyItems(MissionPlannerError):
    """The mission has more items than the vehicle can store."""
