"""Compare a planned mission with the one read back from the vehicle, field by field.

An autopilot does not store mission items verbatim, so an exact comparison would fail every
upload. The rules here say, per firmware and command, what a vehicle keeps of each field:
MISSION_ITEM_INT frames come back as their non-INT numbers, latitude/longitude on the 1e-7
degree grid, altitude truncated to centimetres, and ArduPilot packs some params into small
integers (Rover and Copter keep only a waypoint's param1 as whole seconds; Plane keeps param2
and param3 as whole metres, at most 255). What the rules tolerate is listed as a note; anything
else is a real difference and fails the upload.

The facts come from ArduPilot's ``AP_Mission::mavlink_int_to_mission_cmd`` and
``mission_cmd_to_mavlink_int``; item 0 is never compared, since ArduPilot answers with its own
home position whatever was sent.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np

from mission_planner.errors import InvalidOption
from mission_planner.link.types import UploadReport, VehicleInfo, VerificationFailed
from mission_planner.mission.files import vehicle_name_for_mav_type
from mission_planner.mission.mavlink_enums import (
    LOCATION_COMMANDS,
    MavAutopilot,
    MavCmd,
    MavFrame,
    MavMissionType,
    MavType,
)
from mission_planner.mission.profiles import PROFILES
from mission_planner.mission.types import Mission, MissionItem

__all__ = [
    "Comparison",
    "check_vehicle_type",
    "compare_items",
    "firmware_rules_name",
    "kept_read_back_report",
    "read_back_report",
]

Rule = Callable[[float], float] | None
"""What the vehicle keeps of a planned param value; None: it does not keep the field."""

_DEG_TOL = 1e-7 + 1e-12
_ALT_TOL_M = 0.01 + 1e-4


def _f32(v: float) -> float:
    return float(np.float32(v))


def _keep(v: float) -> float:
    return _f32(v)


def _trunc_clamp(v: float, lo: int, hi: int) -> float:
    if math.isnan(v):
        return math.nan
    return float(min(hi, max(lo, math.trunc(v))))


def _u8(v: float) -> float:
    return _trunc_clamp(v, 0, 0xFF)


def _u16(v: float) -> float:
    return _trunc_clamp(v, 0, 0xFFFF)


def _i16(v: float) -> float:
    return _trunc_clamp(v, -0x8000, 0x7FFF)


def _i8(v: float) -> float:
    return _trunc_clamp(v, -0x80, 0x7F)


def _u8_max255(v: float) -> float:
    """Plane waypoint radii: limited to 255 before being packed into a byte."""
    return _trunc_clamp(v, 0, 255)


def _low_byte_u16(v: float) -> float:
    return float(int(_u16(v)) & 0xFF) if not math.isnan(v) else math.nan


def _signed_u16_abs(v: float) -> float:
    """A radius stored as |v| in 16 bits plus a direction flag."""
    return math.copysign(_u16(abs(v)), -1.0 if v < 0 else 1.0) if not math.isnan(v) else v


def _signed_byte_abs(v: float) -> float:
    """A radius stored as |v| in one byte (shifted into a high byte) plus a direction flag."""
    if math.isnan(v):
        return v
    return math.copysign(float(int(_u16(abs(v))) & 0xFF), -1.0 if v < 0 else 1.0)


def _sign_one(v: float) -> float:
    return -1.0 if v < 0 else 1.0


def _positive_flag(v: float) -> float:
    return 1.0 if v > 0 else 0.0


_ParamRules = tuple[Rule, Rule, Rule, Rule]

# ArduPilot, all vehicles. NAV_WAYPOINT differs per vehicle and is added below.
_ARDUPILOT: dict[int, _ParamRules] = {
    MavCmd.NAV_LOITER_UNLIM: (None, None, _signed_u16_abs, None),
    MavCmd.NAV_LOITER_TURNS: (_low_byte_u16, None, _signed_byte_abs, _positive_flag),
    MavCmd.NAV_LOITER_TIME: (_u16, None, _sign_one, _positive_flag),
    MavCmd.NAV_RETURN_TO_LAUNCH: (None, None, None, None),
    MavCmd.NAV_LAND: (_u16, None, None, _sign_one),
    MavCmd.NAV_TAKEOFF: (_u16, None, None, None),
    MavCmd.NAV_CONTINUE_AND_CHANGE_ALT: (_u16, None, None, None),
    MavCmd.NAV_LOITER_TO_ALT: (None, _signed_u16_abs, None, _positive_flag),
    MavCmd.NAV_SPLINE_WAYPOINT: (_u16, None, None, None),
    MavCmd.CONDITION_DELAY: (_keep, None, None, None),
    MavCmd.CONDITION_DISTANCE: (_keep, None, None, None),
    MavCmd.CONDITION_YAW: (_keep, _keep, _i8, _u8),
    MavCmd.DO_JUMP: (_u16, _i16, None, None),
    MavCmd.DO_CHANGE_SPEED: (_u8, _keep, _keep, None),
    MavCmd.DO_SET_HOME: (_u16, None, None, None),
    MavCmd.DO_SET_RELAY: (_u8, _u8, None, None),
    MavCmd.DO_SET_SERVO: (_u8, _u16, None, None),
    MavCmd.DO_LAND_START: (None, None, None, None),
    MavCmd.DO_SET_ROI: (_u16, None, None, None),
    MavCmd.DO_SET_CAM_TRIGG_DIST: (_keep, None, None, None),
    MavCmd.JUMP_TAG: (_u16, None, None, None),
}
_WAYPOINT_PLANE: _ParamRules = (None, _u8_max255, _u8_max255, None)
_WAYPOINT_OTHER: _ParamRules = (_u16, None, None, None)  # Rover, Copter: delay in seconds
_STRICT: _ParamRules = (_keep, _keep, _keep, _keep)

_FRAME_CLASS = {
    MavFrame.GLOBAL: "absolute",
    MavFrame.GLOBAL_INT: "absolute",
    MavFrame.MISSION: "absolute",
    MavFrame.GLOBAL_RELATIVE_ALT: "relative",
    MavFrame.GLOBAL_RELATIVE_ALT_INT: "relative",
    MavFrame.GLOBAL_TERRAIN_ALT: "terrain",
    MavFrame.GLOBAL_TERRAIN_ALT_INT: "terrain",
}


def firmware_rules_name(vehicle: VehicleInfo | None) -> str:
    """Which storage rules apply: "ardupilot-plane", "ardupilot" or "strict"."""
    if vehicle is None or vehicle.autopilot != MavAutopilot.ARDUPILOTMEGA:
        return "strict"
    return "ardupilot-plane" if vehicle.mav_type == MavType.FIXED_WING else "ardupilot"


class Comparison:
    """The outcome of a comparison: real ``differences`` and tolerated ``notes``."""

    def __init__(self) -> None:
        self.differences: list[str] = []
        self.notes: list[str] = []

    @property
    def equal(self) -> bool:
        """No real difference."""
        return not self.differences


def _same(a: float, b: float, tol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tol


def compare_items(
    planned: Sequence[MissionItem],
    vehicle_items: Sequence[MissionItem],
    vehicle: VehicleInfo | None,
) -> Comparison:
    """Compare item lists; item 0 (home) is skipped. See the module docstring for the rules."""
    out = Comparison()
    rules_name = firmware_rules_name(vehicle)
    if len(planned) != len(vehicle_items):
        out.differences.append(
            f"the vehicle holds {len(vehicle_items)} items, {len(planned)} were planned"
        )
        return out
    tolerated: dict[str, int] = {}
    for want, got in zip(planned[1:], vehicle_items[1:], strict=True):
        _compare_one(want, got, rules_name, out.differences, tolerated)
    out.notes = [f"{what} ({n} item{'s' if n != 1 else ''})" for what, n in tolerated.items()]
    return out


def _count(tolerated: dict[str, int], key: str) -> None:
    tolerated[key] = tolerated.get(key, 0) + 1


def _compare_one(
    want: MissionItem,
    got: MissionItem,
    rules_name: str,
    diffs: list[str],
    tolerated: dict[str, int],
) -> None:
    seq = want.seq
    if want.command != got.command:
        diffs.append(f"item {seq}: command {want.command} planned, the vehicle has {got.command}")
        return
    ardupilot = rules_name != "strict"
    cmd = want.command
    if ardupilot and cmd == MavCmd.NAV_WAYPOINT:
        rules = _WAYPOINT_PLANE if rules_name == "ardupilot-plane" else _WAYPOINT_OTHER
    elif ardupilot:
        rules = _ARDUPILOT.get(cmd, _STRICT)
    else:
        rules = _STRICT
    for k, rule in enumerate(rules, start=1):
        planned_v = getattr(want, f"param{k}")
        got_v = getattr(got, f"param{k}")
        if rule is None:
            kept = _same(planned_v, got_v, 1e-6 * max(1.0, abs(planned_v)))
            if planned_v != 0.0 and not math.isnan(planned_v) and not kept:
                _count(tolerated, f"command {cmd} param{k} is not stored by this firmware")
            continue
        expected = rule(_f32(planned_v))
        if math.isnan(planned_v) and rule is not _keep:
            continue  # the firmware would have refused a NaN here; nothing to compare
        if not _same(expected, got_v, 1e-6 * max(1.0, abs(expected))):
            diffs.append(
                f"item {seq}: param{k} planned {planned_v:g} (stored as {expected:g}), "
                f"the vehicle has {got_v:g}"
            )
        elif expected != _f32(planned_v):
            _count(tolerated, f"command {cmd} param{k} stored rounded")
    location = cmd in LOCATION_COMMANDS if ardupilot else True
    if not location:
        moved = (want.x, want.y, want.z) != (got.x, got.y, got.z)
        if (want.x != 0.0 or want.y != 0.0 or want.z != 0.0) and moved:
            _count(tolerated, f"command {cmd} x/y/z not stored by this firmware")
        return
    want_class = _FRAME_CLASS.get(want.frame, f"frame {want.frame}")
    got_class = _FRAME_CLASS.get(got.frame, f"frame {got.frame}")
    if want_class != got_class:
        diffs.append(f"item {seq}: frame {want.frame} planned, the vehicle has {got.frame}")
    if want.is_global:
        for name, a, b in (("latitude", want.x, got.x), ("longitude", want.y, got.y)):
            if not _same(a, b, _DEG_TOL):
                diffs.append(f"item {seq}: {name} planned {a:.7f}, the vehicle has {b:.7f}")
    else:
        for name, a, b in (("x", want.x, got.x), ("y", want.y, got.y)):
            if round(a) != round(b):
                diffs.append(f"item {seq}: {name} planned {a:g}, the vehicle has {b:g}")
    if not _same(want.z, got.z, _ALT_TOL_M):
        diffs.append(f"item {seq}: altitude planned {want.z:.2f} m, the vehicle has {got.z:.2f} m")
    if not ardupilot and want.autocontinue != got.autocontinue:
        diffs.append(f"item {seq}: autocontinue {want.autocontinue}, vehicle {got.autocontinue}")


def check_vehicle_type(mission: Mission, vehicle: VehicleInfo, where: str) -> None:
    """Refuse to send a mission planned for one kind of vehicle to another kind."""
    profile = PROFILES.get(mission.vehicle)
    if profile is None or vehicle.mav_type in (profile.mav_type, MavType.GENERIC):
        return  # planned for no profile, the right vehicle, or one that does not say what it is
    theirs = vehicle_name_for_mav_type(vehicle.mav_type)
    raise InvalidOption(
        f"the mission was planned for a {mission.vehicle}, but the vehicle on {where} reports "
        f"MAV_TYPE {vehicle.mav_type} ({theirs}); re-plan with --vehicle {theirs} or pass "
        "--any-vehicle"
    )


def kept_read_back_report(
    report: UploadReport,
    planned: Sequence[MissionItem],
    vehicle_items: Sequence[MissionItem],
    mission_type: int,
    *,
    where: str,
    verify_s: float,
) -> UploadReport:
    """A fence's (1) or rally's (2) upload report completed by its read-back; raises
    VerificationFailed. ArduPilot keeps lat/lon exactly (1e-7 degrees), a vertex's count
    and a circle's radius (float) in param1, drops a fence item's z and frame (read back 0),
    and keeps a rally point's altitude in whole metres (``sim.mock_safety_storage``)."""
    what = MavMissionType(mission_type).label
    diffs = []
    if len(planned) != len(vehicle_items):
        diffs.append(f"the vehicle holds {len(vehicle_items)} items, {len(planned)} were sent")
    for want, got in zip(planned, vehicle_items, strict=False):
        seq = want.seq
        if want.command != got.command:
            diffs.append(f"item {seq}: command {want.command} sent, the vehicle has {got.command}")
            continue
        for name, a, b in (("latitude", want.x, got.x), ("longitude", want.y, got.y)):
            if not _same(a, b, _DEG_TOL):
                diffs.append(f"item {seq}: {name} sent {a:.7f}, the vehicle has {b:.7f}")
        if mission_type == MavMissionType.FENCE and not _same(
            _f32(want.param1), got.param1, 1e-6 * max(1.0, abs(want.param1))
        ):
            diffs.append(f"item {seq}: param1 sent {want.param1:g}, the vehicle has {got.param1:g}")
        if mission_type == MavMissionType.RALLY and math.trunc(want.z) != got.z:
            diffs.append(f"item {seq}: altitude sent {want.z:g} m, the vehicle has {got.z:g} m")
    done = dataclasses.replace(
        report, verify_s=verify_s, verified=not diffs, differences=tuple(diffs)
    )
    if diffs:
        shown = "; ".join(diffs[:5])
        raise VerificationFailed(f"the {what} read back from {where} differs: {shown}", done)
    return done


def read_back_report(
    report: UploadReport,
    planned: Sequence[MissionItem],
    vehicle_items: Sequence[MissionItem],
    vehicle: VehicleInfo,
    *,
    where: str,
    verify_s: float,
    statustexts: tuple[str, ...],
    notes: Sequence[str] = (),
    why: str = "",
) -> UploadReport:
    """The upload's report completed by the read-back comparison; raises VerificationFailed
    (listing the first differences) when the vehicle does not hold what was planned.

    Every backend ends its upload here, so all say the same. ``notes`` are the backend's own
    (added to what the comparison tolerated); ``why`` is appended to the failure message.
    """
    cmp = compare_items(planned, vehicle_items, vehicle)
    done = dataclasses.replace(
        report,
        verify_s=verify_s,
        verified=cmp.equal,
        differences=tuple(cmp.differences),
        notes=(*cmp.notes, *notes),
        statustexts=statustexts,
    )
    if not cmp.equal:
        shown = "; ".join(cmp.differences[:5])
        more = f" (and {len(cmp.differences) - 5} more)" if len(cmp.differences) > 5 else ""
        raise VerificationFailed(
            f"the mission read back from {where} differs from the one sent{why}: {shown}{more}",
            done,
        )
    return done
