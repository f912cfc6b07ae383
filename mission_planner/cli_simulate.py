"""The ``simulate`` subcommand: fly a mission file with the simulated vehicle, report as flown.

No MAVLink: the mission is read from its file (.plan, .waypoints, .geojson), flown by
``sim.vehicle`` over the lake's UTM frame, and judged by ``flown.flown_report``, the
same report ``sitl_scripts/fly_mission.py`` prints for ArduPilot SITL. Exit 0 when the flight
ran to the end of the mission, 1 when it did not (time limit), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from mission_planner.defaults import FLOWN_VEHICLES

__all__ = ["add_simulate_command", "parse_vector", "run_simulate"]


def parse_vector(text: str) -> tuple[float, float]:
    """``E,N`` in m/s (the velocity of the water or air: where it flows to)."""
    try:
        east, north = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected E,N in m/s, got {text!r}") from None
    if not (math.isfinite(east) and math.isfinite(north)):
        raise argparse.ArgumentTypeError(f"expected finite E,N in m/s, got {text!r}")
    return east, north


def _percent(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a percentage, got {text!r}") from None
    if not 0 <= value < 100:
        raise argparse.ArgumentTypeError(f"expected 0 <= PCT < 100, got {text!r}")
    return value / 100.0


def add_flown_options(p: argparse.ArgumentParser) -> None:
    """Options shared with the SITL script: inputs, report and output files."""
    p.add_argument("mission", help="mission file: .plan, .waypoints or .geojson")
    p.add_argument("--lake", required=True, help="the lake's GeoJSON outline (lon/lat)")
    p.add_argument("--swath-width", type=float, required=True, help="sensor swath width, m")
    p.add_argument(
        "--vehicle",
        choices=FLOWN_VEHICLES,
        default=None,
        help="boat or plane (default: what the mission file says; .waypoints do not say)",
    )
    p.add_argument(
        "--loss-threshold",
        type=_percent,
        default=0.05,
        metavar="PCT",
        help="a pass whose own strip is covered less than 100 - PCT %% is reported (default 5)",
    )
    p.add_argument("--out", default=None, help="write track.geojson and flown.png here")
    p.add_argument("--overwrite", action="store_true", help="replace existing files in --out")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def add_simulate_command(sub: argparse._SubParsersAction) -> None:
    """Register ``simulate`` on the main parser's subcommands."""
    p = sub.add_parser(
        "simulate",
        help="fly a mission file with a simulated ArduPilot boat or plane; coverage as flown",
        description="Fly a mission the way ArduPilot does (WP_RADIUS; a plane's L1 tracking, "
        "a boat's S-curve target and position controller; bounded turn rate, current or wind) "
        "and compare the coverage achieved with the planned one.",
    )
    add_flown_options(p)
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        metavar="M/S",
        help="fly at this speed (default: the mission's DO_CHANGE_SPEED)",
    )
    p.add_argument(
        "--cruise-speed",
        type=float,
        default=None,
        metavar="M/S",
        help="the vehicle's own speed (Rover WP_SPEED, Plane AIRSPEED_CRUISE), flown until the "
        "autopilot accepts a DO_CHANGE_SPEED (a boat refuses one before its first waypoint); "
        "default: boat 2 m/s, plane 18 m/s",
    )
    p.add_argument(
        "--turn-radius",
        type=float,
        default=None,
        metavar="M",
        help="the vehicle's tightest turn (default: boat 8 m, plane 50 m)",
    )
    p.add_argument(
        "--wp-radius",
        type=float,
        default=None,
        metavar="M",
        help="WP_RADIUS (default: boat 2 m, plane 10 m; a plane waypoint's own param2 wins)",
    )
    p.add_argument(
        "--l1-period",
        type=float,
        default=None,
        metavar="S",
        help="a plane's NAVL1_PERIOD (default 17 s; a boat steers by ArduRover's position "
        "controller, not L1)",
    )
    flow = p.add_mutually_exclusive_group()
    flow.add_argument(
        "--current",
        type=parse_vector,
        default=None,
        metavar="E,N",
        help="steady water current, m/s east and north (where it flows to); write "
        "--current=E,N when E is negative",
    )
    flow.add_argument(
        "--wind",
        type=parse_vector,
        default=None,
        metavar="E,N",
        help="steady wind, m/s east and north (where it blows to); --wind=E,N when E < 0",
    )
    p.add_argument(
        "--fence-action",
        type=int,
        choices=range(7),
        default=None,
        metavar="N",
        help="FENCE_ACTION on a breach of the mission's fence (the .plan's, or the fence files "
        "beside the mission): 0 report, 1 RTL, 2 Hold, 3/4 SmartRTL (not simulated: RTL / "
        "Hold), 5 disarm (default: fence.param's, boat 4, plane 1)",
    )
    p.add_argument("--no-fence", action="store_true", help="fly without the mission's fence")
    p.set_defaults(func=run_simulate)


def _fence(args: argparse.Namespace, inputs: Any) -> tuple[Any, int]:
    """The mission's fence as the simulated vehicle enforces it (None: none, or
    ``--no-fence``), and FENCE_ACTION."""
    from mission_planner.geofence.params import fence_parameters
    from mission_planner.mission.files import read_mission_safety
    from mission_planner.sim.fence_guard import FenceGuard

    recommended = {n: v for n, v, _ in fence_parameters(inputs.vehicle)}
    action = int(recommended["FENCE_ACTION"]) if args.fence_action is None else args.fence_action
    if args.no_fence:
        return None, action
    fence, rally, _ = read_mission_safety(args.mission)
    if not fence.zones:
        return None, action
    return FenceGuard.from_zones(fence.zones, rally, inputs.area.from_lonlat_xy), action


def _fence_text(result: Any, inputs: Any, action: int) -> str:
    """One line: the breach and what was done, or the track's least distance to the fence."""
    if result.fence_breach is None:
        return (
            f"fence: no breach; the track came within {result.fence_clearance_m:.2f} m of it "
            f"(FENCE_ACTION {action})"
        )
    import numpy as np

    t, x, y, seq, where = result.fence_breach
    lon, lat = inputs.area.to_lonlat(np.array([x]), np.array([y]))
    return (
        f"fence: BREACHED at item {seq}, {lon[0]:.6f},{lat[0]:.6f} after {t:.0f} s ({where}); "
        f"flight: {result.track.end_reason}"
    )


def run_simulate(args: argparse.Namespace) -> int:
    """Fly, print the report, write the files; 0 if the mission ran to its end, 1 if not."""
    from mission_planner.flown.run import finish_flight, load_inputs, reserve_outputs
    from mission_planner.sim.vehicle import SimParams, simulate

    outputs = reserve_outputs(args.out, args.overwrite)
    inputs = load_inputs(args.mission, args.lake, args.swath_width, args.vehicle)
    flow = args.current or args.wind or (0.0, 0.0)
    params = SimParams.for_vehicle(
        inputs.vehicle,
        speed_m_s=args.speed,
        cruise_speed_m_s=args.cruise_speed,
        turn_radius_m=args.turn_radius,
        wp_radius_m=args.wp_radius,
        l1_period_s=args.l1_period,
        current_m_s=flow,
    )
    guard, action = _fence(args, inputs)
    result = simulate(
        inputs.mission, params, inputs.area.from_lonlat_xy, fence=guard, fence_action=action
    )
    speed = (
        f"{params.speed_m_s:g} m/s"
        if params.speed_m_s
        else f"mission speed, {params.cruise_speed_m_s:g} m/s until it takes"
    )
    medium = "wind" if inputs.vehicle == "plane" else "current"
    steering = (
        f"L1 period {params.l1_period_s:g} s"
        if inputs.vehicle == "plane"
        else "ArduRover's position controller"
    )
    source = (
        f"simulated {inputs.vehicle} ({speed}, turn radius {params.turn_radius_m:g} m, "
        f"WP_RADIUS {params.wp_radius_m:g} m, {steering}, {medium} {flow[0]:g},{flow[1]:g} m/s)"
    )
    _, text, written = finish_flight(
        inputs,
        result.track,
        source=source,
        outputs=outputs,
        loss_threshold=args.loss_threshold,
        as_json=args.json,
    )
    print(text)
    for note in result.notes:
        print(f"note: {note}")
    if guard is not None:
        print(_fence_text(result, inputs, action))
    if written:
        print("wrote " + ", ".join(str(p) for p in written))
    return 0 if result.completed else 1
