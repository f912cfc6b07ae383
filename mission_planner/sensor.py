"""The swath from the sensor: a mapping camera's footprint (planes), a multibeam's fan (boats).

A camera's figures follow QGroundControl's survey (``CameraCalc::_recalcTriggerDistance``):
the ground sample distance is ``altitude x sensor width / (image width x focal length)``; the
image's footprint across the track is its width in pixels (its height, in portrait) times
that; the line spacing (our swath width) is the footprint less the side overlap, and the
trigger distance the frontal footprint (image height times the same sample distance: square
pixels) less the frontal overlap. Overlaps are 0-85 %, 70 % by default, as QGC's
``CameraCalc.FactMetaData.json``. A multibeam echosounder covers ``2 x depth x tan(angle / 2)``
of a flat bottom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mission_planner.errors import InvalidOption

__all__ = [
    "CAMERAS",
    "DEFAULT_OVERLAP",
    "Camera",
    "CameraFigures",
    "camera_figures",
    "multibeam_swath_m",
    "parse_camera",
]

#: QGC's default side and frontal overlap (share of the footprint), and its upper bound.
DEFAULT_OVERLAP = 0.70
MAX_OVERLAP = 0.85


@dataclass(frozen=True)
class Camera:
    """What the footprint needs: sensor width (mm), focal length (mm), image size (px), and
    whether the image's long side lies across the track (landscape, as QGC's default)."""

    name: str
    sensor_width_mm: float
    focal_mm: float
    image_width_px: int
    image_height_px: int | None = None
    landscape: bool = True


#: A few cameras flown on mapping planes, with the figures QGroundControl's camera list gives
#: (its ``FirmwarePlugin`` camera table).
CAMERAS = {
    "sony-ilce-qx1": Camera("Sony ILCE-QX1, 16 mm", 23.2, 16.0, 5456, 3632),
    "sony-ilx-lr1-35mm": Camera("Sony ILX-LR1, 35 mm", 35.81, 35.0, 7360, 4912),
    "canon-s100": Camera("Canon S100 PowerShot", 7.6, 5.2, 4000, 3000),
    "canon-g9x": Camera("Canon G9 X PowerShot", 13.2, 10.2, 5488, 3680),
    "canon-eos-m-22mm": Camera("Canon EOS-M, 22 mm", 22.3, 22.0, 5184, 3456),
}


@dataclass(frozen=True)
class CameraFigures:
    """A camera's survey figures at one altitude (metres, and cm per pixel as QGC shows it)."""

    gsd_cm_px: float
    footprint_side_m: float
    footprint_frontal_m: float | None
    swath_m: float  # line spacing: the side footprint less the side overlap
    trigger_m: float | None  # the frontal footprint less the frontal overlap


def parse_camera(text: str) -> Camera:
    """A camera from ``--camera``: a name of :data:`CAMERAS`, or
    ``SENSOR_W_MM,FOCAL_MM,IMAGE_W_PX[,IMAGE_H_PX]``."""
    key = text.strip().lower()
    if key in CAMERAS:
        return CAMERAS[key]
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (3, 4):
        raise InvalidOption(
            f"--camera {text!r}: expected SENSOR_W_MM,FOCAL_MM,IMAGE_W_PX[,IMAGE_H_PX] or one "
            f"of {', '.join(CAMERAS)}"
        )
    try:
        width_mm, focal_mm = float(parts[0]), float(parts[1])
        pixels = [int(p) for p in parts[2:]]
    except ValueError:
        raise InvalidOption(
            f"--camera {text!r}: sensor and focal in mm, image size in whole pixels"
        ) from None
    if not (width_mm > 0 and focal_mm > 0 and all(p > 0 for p in pixels)):
        raise InvalidOption(f"--camera {text!r}: every figure must be > 0")
    height = pixels[1] if len(pixels) == 2 else None
    return Camera(
        f"{width_mm:g} mm sensor, {focal_mm:g} mm lens", width_mm, focal_mm, pixels[0], height
    )


def camera_figures(
    camera: Camera,
    altitude_m: float,
    side_overlap: float = DEFAULT_OVERLAP,
    frontal_overlap: float = DEFAULT_OVERLAP,
) -> CameraFigures:
    """The survey figures of ``camera`` at ``altitude_m`` above the surface (see module)."""
    if not (math.isfinite(altitude_m) and altitude_m > 0):
        raise InvalidOption(f"--altitude must be > 0 m for a camera swath, got {altitude_m}")
    for name, share in (("--sidelap", side_overlap), ("--frontlap", frontal_overlap)):
        if not (0.0 <= share <= MAX_OVERLAP):
            raise InvalidOption(
                f"{name} must be 0-{MAX_OVERLAP * 100:.0f} % (as QGroundControl), got "
                f"{share * 100:g} %"
            )
    gsd_m = altitude_m * camera.sensor_width_mm / (camera.image_width_px * camera.focal_mm)
    across, along = camera.image_width_px, camera.image_height_px
    if not camera.landscape:
        across, along = along, across
    if across is None:
        raise InvalidOption(f"{camera.name}: a portrait camera needs its image height")
    side = across * gsd_m
    frontal = None if along is None else along * gsd_m
    return CameraFigures(
        gsd_cm_px=gsd_m * 100.0,
        footprint_side_m=side,
        footprint_frontal_m=frontal,
        swath_m=side * (1.0 - side_overlap),
        trigger_m=None if frontal is None else frontal * (1.0 - frontal_overlap),
    )


def multibeam_swath_m(angle_deg: float, depth_m: float) -> float:
    """The width a multibeam fan of ``angle_deg`` covers on a flat bottom ``depth_m`` down."""
    if not (0.0 < angle_deg < 180.0):
        raise InvalidOption(f"--swath-angle must be between 0 and 180 degrees, got {angle_deg}")
    if not (math.isfinite(depth_m) and depth_m > 0):
        raise InvalidOption(f"--depth must be > 0 m, got {depth_m}")
    return 2.0 * depth_m * math.tan(math.radians(angle_deg) / 2.0)
