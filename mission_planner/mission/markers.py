"""Pass markers: which mission legs are survey passes, said in the mission itself.

A survey's coverage claim is about its passes, so whoever checks what a vehicle really covered
(``mission-planner simulate``, ``sitl_scripts/fly_mission.py``) must know which legs they are
from the mission file alone. Two markers do that, both plain MAVLink DO commands that ArduPilot
runs when the waypoint before them is reached (AP_Mission starts the DO commands that follow a
NAV command once that command completes):

* ``DO_SET_CAM_TRIGG_DIST`` (what ``--camera-trigger`` writes, and what QGroundControl's survey
  writes): a distance > 0 after the waypoint where a pass starts, 0 after the one where it ends;
* ``JUMP_TAG`` (MAVLink common 600, ArduPilot 4.4 and later), written by ``--pass-markers``:
  tag ``k`` after the waypoint where pass ``k`` starts (so ``DO_JUMP_TAG k`` resumes the survey
  at pass k) and tag ``PASS_END_TAG + k`` after the one where it ends.

Both cost two items a pass, so neither is written unless asked for: on a 655-item vehicle that
budget is often the binding limit. Passes are numbered from 1 in mission order.
"""

from __future__ import annotations

from typing import Literal

from mission_planner.errors import InvalidOption
from mission_planner.mission.mavlink_enums import MavCmd
from mission_planner.mission.types import MissionItem

__all__ = [
    "MAX_TAGGED_PASSES",
    "PASS_END_TAG",
    "MarkerKind",
    "pass_end_tag",
    "pass_marker",
    "pass_start_tag",
]

PASS_END_TAG = 10000
MAX_TAGGED_PASSES = PASS_END_TAG - 1
MarkerKind = Literal["start", "end"]


def pass_start_tag(k: int) -> int:
    """JUMP_TAG number marking the start of pass ``k`` (1-based)."""
    _check(k)
    return k


def pass_end_tag(k: int) -> int:
    """JUMP_TAG number marking the end of pass ``k`` (1-based)."""
    _check(k)
    return PASS_END_TAG + k


def _check(k: int) -> None:
    if not 1 <= k <= MAX_TAGGED_PASSES:
        raise InvalidOption(
            f"pass {k} cannot be tagged: JUMP_TAG pass markers number passes 1.."
            f"{MAX_TAGGED_PASSES}; mark them with --camera-trigger instead"
        )


def pass_marker(item: MissionItem) -> MarkerKind | None:
    """What ``item`` says about the pass around it: "start", "end" or None."""
    if item.command == MavCmd.DO_SET_CAM_TRIGG_DIST:
        return "start" if item.param1 > 0 else "end"
    if item.command == MavCmd.JUMP_TAG:
        tag = int(item.param1)
        if 1 <= tag <= MAX_TAGGED_PASSES:
            return "start"
        if PASS_END_TAG < tag <= PASS_END_TAG + MAX_TAGGED_PASSES:
            return "end"
    return None
