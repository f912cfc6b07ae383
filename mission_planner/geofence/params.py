"""The parameters that make the fence and rally points work: recommended, never set.

Values follow ArduPilot's parameter tables (``libraries/AC_Fence/AC_Fence.cpp``,
``libraries/AP_Rally/AP_Rally.cpp``, ``Rover/fence.cpp``, ``ArduPlane/fence.cpp``). Written as
Mission Planner's parameter file (``NAME,VALUE`` lines, ``#`` comments), and printed; the
upload never changes a vehicle's parameters by itself.
"""

from __future__ import annotations

__all__ = ["fence_parameters", "parameter_file_text"]


def fence_parameters(vehicle: str) -> list[tuple[str, float, str]]:
    """(name, value, why) for a boat's or a plane's fence and rally points."""
    common = [
        ("FENCE_ENABLE", 1, "enforce the fence (default 0: off)"),
        (
            "FENCE_TYPE",
            4,
            "polygon and circle zones only: the default adds a FENCE_RADIUS circle round home "
            "(Rover 6: circle + polygon) that a large lake breaches",
        ),
    ]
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


def parameter_file_text(vehicle: str) -> str:
    """``fence.param``: Mission Planner's parameter file of :func:`fence_parameters`."""
    lines = ["# Recommended by mission-planner for the fence and rally points; not set by upload."]
    for name, value, why in fence_parameters(vehicle):
        lines += [f"# {why}", f"{name},{value:g}"]
    return "\n".join(lines) + "\n"
