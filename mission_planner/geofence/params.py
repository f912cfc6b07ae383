"""The parameters that make the fence and rally points work: recommended, never set.

Values follow ArduPilot's parameter tables (``libraries/AC_Fence/AC_Fence.cpp``,
``libraries/AP_Rally/AP_Rally.cpp``, ``Rover/fence.cpp``, ``ArduPlane/fence.cpp``). Written as
Mission Planner's parameter file (``NAME,VALUE`` lines, ``#`` comments), and printed; the
upload never changes a vehicle's parameters by itself.
"""

from __future__ import annotations

from mission_planner.mission.geofence import FENCE_STORAGE_BYTES

__all__ = ["fence_parameters", "parameter_file_text"]


def fence_parameters(vehicle: str, sd_fence_kb: int | None = None) -> list[tuple[str, float, str]]:
    """(name, value, why) for a boat's or a plane's fence and rally points; with
    ``sd_fence_kb``, the microSD fence file the fences were sized for."""
    common = [
        ("FENCE_ENABLE", 1, "enforce the fence (default 0: off)"),
        (
            "FENCE_TYPE",
            4,
            "polygon and circle zones only: the default adds a FENCE_RADIUS circle round home "
            "(Rover 6: circle + polygon) that a large lake breaches",
        ),
    ]
    if sd_fence_kb is not None:
        common.append(
            (
                "BRD_SD_FENCE",
                sd_fence_kb,
                f"keep the fence in APM/fence.stg, {sd_fence_kb} KB of the microSD card: the "
                f"fences need more than the {FENCE_STORAGE_BYTES // 8} points of internal storage "
                "(AC_PolyFence_loader::init; reboot after setting it)",
            )
        )
    if vehicle == "boat":
        return [
            *common,
            (
                "FENCE_ACTION",
                4,
                "SmartRTL, else Hold: SmartRTL retraces the path by water; RTL (1) drives "
                "straight to the nearest rally point or home, maybe over land",
            ),
            (
                "RALLY_LIMIT_KM",
                0,
                "any rally point, however far (Rover's 0.5 km falls back to home)",
            ),
            ("RALLY_INCL_HOME", 0, "the rally points, not home wherever the boat was armed"),
        ]
    return [
        *common,
        ("FENCE_ACTION", 1, "RTL, to the nearest rally point"),
        ("RALLY_LIMIT_KM", 0, "any rally point, however far"),
    ]


def parameter_file_text(vehicle: str, sd_fence_kb: int | None = None) -> str:
    """``fence.param``: Mission Planner's parameter file of :func:`fence_parameters`."""
    lines = ["# Recommended by mission-planner for the fence and rally points; not set by upload."]
    for name, value, why in fence_parameters(vehicle, sd_fence_kb):
        lines += [f"# {why}", f"{name},{value:g}"]
    return "\n".join(lines) + "\n"
