"""``plan``'s swath options: the width given, or derived from a camera (planes) or a multibeam
fan (boats) by :mod:`mission_planner.sensor`, with the derived figures said in one line and
kept in plan.json."""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from typing import Any

from mission_planner.errors import InvalidOption
from mission_planner.mission.profiles import PROFILES
from mission_planner.sensor import (
    CAMERAS,
    DEFAULT_OVERLAP,
    camera_figures,
    multibeam_swath_m,
    parse_camera,
)

__all__ = ["DerivedSwath", "add_swath_options", "resolve_swath"]


def add_swath_options(p: argparse.ArgumentParser) -> None:
    """``--swath-width``, or ``--camera`` (with ``--altitude``, ``--sidelap``, ``--frontlap``),
    or ``--swath-angle`` with ``--depth``."""
    p.add_argument(
        "--swath-width",
        type=float,
        default=None,
        help="sensor swath width (line spacing), m; or derive it with --camera or --swath-angle",
    )
    p.add_argument(
        "--camera",
        default=None,
        metavar="SPEC",
        help="planes: the swath from a camera at --altitude, as QGroundControl's survey: "
        f"SENSOR_W_MM,FOCAL_MM,IMAGE_W_PX[,IMAGE_H_PX] or one of {', '.join(CAMERAS)}; with "
        "an image height it sets --camera-trigger too",
    )
    for flag, what in (("--sidelap", "side"), ("--frontlap", "frontal")):
        p.add_argument(
            flag,
            type=float,
            default=DEFAULT_OVERLAP * 100,
            metavar="PERCENT",
            help=f"with --camera: {what} overlap of the images, 0-85 %% (default "
            f"{DEFAULT_OVERLAP * 100:.0f}, as QGroundControl)",
        )
    p.add_argument(
        "--swath-angle",
        type=float,
        default=None,
        metavar="DEG",
        help="boats: a multibeam's fan angle; with --depth the swath is 2 depth tan(angle / 2)",
    )
    p.add_argument(
        "--depth", type=float, default=None, metavar="M", help="with --swath-angle: water depth, m"
    )


@dataclass(frozen=True)
class DerivedSwath:
    """How the swath came from a sensor: the line the CLI prints, and the record plan.json
    keeps (``parameters.swath_from``) so the plan says what it was flown for."""

    line: str
    record: dict[str, Any]


def resolve_swath(args: argparse.Namespace) -> DerivedSwath | None:
    """Set ``args.swath_width`` (and ``args.camera_trigger``, from a camera with an image
    height, unless given) from the options; say how, or None when the width was given."""
    given = [
        flag
        for flag, value in (
            ("--swath-width", args.swath_width),
            ("--camera", args.camera),
            ("--swath-angle", args.swath_angle),
        )
        if value is not None
    ]
    if len(given) != 1:
        raise InvalidOption(
            "give the swath one way: --swath-width W, --camera SPEC (planes, with --altitude) "
            "or --swath-angle DEG with --depth M (boats)"
            + (f"; got {' and '.join(given)}" if given else "")
        )
    if args.depth is not None and args.swath_angle is None:
        raise InvalidOption("--depth goes with --swath-angle (a multibeam's swath)")
    if args.camera is not None:
        return _from_camera(args)
    if args.swath_angle is not None:
        if args.vehicle != "boat":
            raise InvalidOption("--swath-angle is for boats (a multibeam echosounder)")
        if args.depth is None:
            raise InvalidOption("--swath-angle needs --depth M, the water depth")
        args.swath_width = multibeam_swath_m(args.swath_angle, args.depth)
        line = (
            f"swath from sonar    {args.swath_angle:g} deg fan at {args.depth:g} m depth: "
            f"{args.swath_width:.1f} m"
        )
        record = {"sensor": "multibeam", "fan_deg": args.swath_angle, "depth_m": args.depth}
        return DerivedSwath(line, record | {"swath_m": args.swath_width})
    return None


def _from_camera(args: argparse.Namespace) -> DerivedSwath:
    if args.vehicle != "plane":
        raise InvalidOption("--camera is for planes (the footprint at --altitude)")
    camera = parse_camera(args.camera)
    altitude = args.altitude if args.altitude is not None else PROFILES["plane"].altitude_m
    assert altitude is not None
    figures = camera_figures(camera, altitude, args.sidelap / 100.0, args.frontlap / 100.0)
    args.swath_width = figures.swath_m
    line = (
        f"swath from camera   {camera.name} at {altitude:g} m: {figures.gsd_cm_px:.2f} cm/px, "
        f"footprint {figures.footprint_side_m:.1f} m across"
    )
    if figures.footprint_frontal_m is not None:
        line += f" x {figures.footprint_frontal_m:.1f} m along"
    line += f"; {args.sidelap:g} % sidelap: swath {figures.swath_m:.1f} m"
    if figures.trigger_m is not None:
        if args.camera_trigger is None:
            args.camera_trigger = figures.trigger_m
            line += f"; {args.frontlap:g} % frontlap: a photo every {figures.trigger_m:.1f} m"
        else:
            line += f" (--camera-trigger {args.camera_trigger:g} m as given)"
    record = {"sensor": "camera", **dataclasses.asdict(camera), "altitude_m": altitude}
    record |= {"sidelap": args.sidelap / 100.0, "frontlap": args.frontlap / 100.0}
    record |= dataclasses.asdict(figures) | {"camera_trigger_m": args.camera_trigger}
    return DerivedSwath(line, record)
