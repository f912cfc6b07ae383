#!/usr/bin/env python3
"""Fly a mission on ArduPilot SITL (or any MAVLink vehicle) and report the coverage as flown.

    python sitl_scripts/fly_mission.py MISSION --lake LAKE.geojson --swath-width W
        (--sitl PATH --model motorboat|plane | --connection URL)
        [--speedup N] [--time-limit S] [--set-params] [--out DIR] [--overwrite] [--json]
        [--quiet]

With ``--sitl`` it starts the binary at the mission's home (facing its first leg), with the
model's default parameters from the ArduPilot tree it was built in, and stays alive while SITL
runs; with ``--connection`` (udpin:/udpout:/tcp:) it flies whatever answers there, e.g. the
project's mock: ``python -m mission_planner.sim.mock_autopilot --fly --home LAT,LON,0``.
Once the vehicle has finished initialising, the mission is uploaded and verified with the
project's uploader, the parameters it relies on are read (a plane with DO_LAND_START needs
RTL_AUTOLAND 1 or 2; ``--set-params`` sets it), the vehicle is put in AUTO (retried until
ArduRover has a position), armed and started, and its GLOBAL_POSITION_INT track is recorded
until the last item is reached (or the time limit); the report is the one ``mission-planner
simulate`` prints. SITL talks to us on loopback only and its scratch folder is removed.

Exit codes: 0 the mission ran to its end; 1 it did not (time limit, disarmed early);
2 bad input or a link error; 3 no SITL binary (the message says how to build one).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Sequence
from pathlib import Path

from mission_planner.cli_simulate import add_flown_options
from mission_planner.errors import LinkError, MissionPlannerError
from mission_planner.flown.fly import default_time_limit_s, position_rate_hz, upload_and_fly
from mission_planner.flown.run import finish_flight, load_inputs, reserve_outputs
from mission_planner.link.sitl import (
    EXIT_NO_SITL,
    HOW_TO_GET_SITL,
    SITL_MODELS,
    SitlProcess,
    default_params_for,
    free_udp_port,
    is_executable,
    mission_home,
    sitl_command,
)
from mission_planner.mission import get_profile

EXIT_REFUSED = 2


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="sitl_scripts/fly_mission.py",
        description="Fly a mission on ArduPilot SITL or a MAVLink vehicle; coverage as flown.",
    )
    add_flown_options(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument("--sitl", default=None, metavar="PATH", help="ardurover or arduplane")
    where.add_argument(
        "--connection", default=None, metavar="URL", help="udpin:, udpout: or tcp:HOST:PORT"
    )
    p.add_argument("--model", choices=sorted(SITL_MODELS), default="motorboat")
    p.add_argument(
        "--defaults",
        default=None,
        metavar="FILE[,FILE]",
        help="SITL parameter files (default: the model's, from Tools/autotest/default_params)",
    )
    p.add_argument("--speedup", type=float, default=10.0, help="SITL speed-up (default 10)")
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="stop after S seconds of vehicle time (default: 3 x the mission at its speed + 600)",
    )
    p.add_argument(
        "--heartbeat-timeout",
        type=float,
        default=30.0,
        metavar="S",
        help="wait this long for the vehicle's first heartbeat (default 30)",
    )
    p.add_argument(
        "--set-params",
        action="store_true",
        help="set the vehicle parameters the mission relies on where they are wrong (ArduPlane's "
        "RTL_AUTOLAND to 2 for a mission with DO_LAND_START), verified by read-back",
    )
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0) and EXIT_REFUSED
    no_binary = args.sitl is None or not is_executable(Path(args.sitl))
    if args.connection is None and no_binary:
        if args.sitl is not None:
            print(f"fly_mission: no executable SITL binary at {args.sitl}", file=sys.stderr)
        print(HOW_TO_GET_SITL, file=sys.stderr)
        return EXIT_NO_SITL
    try:
        return _run(args)
    except MissionPlannerError as exc:
        print(f"fly_mission: error: {exc}", file=sys.stderr)
        return EXIT_REFUSED
    except KeyboardInterrupt:
        print("fly_mission: interrupted; nothing was written", file=sys.stderr)
        return 130


def _run(args: argparse.Namespace) -> int:
    say = (lambda _text: None) if args.quiet else (lambda text: print(text, file=sys.stderr))
    outputs = reserve_outputs(args.out, args.overwrite)
    model = SITL_MODELS[args.model] if args.sitl else None
    vehicle = args.vehicle or (model.vehicle if model else None)
    inputs = load_inputs(args.mission, args.lake, args.swath_width, vehicle)
    speed = inputs.mission.speed_m_s or get_profile(inputs.vehicle).speed_m_s
    limit = args.time_limit or default_time_limit_s(inputs.mission, speed)
    with contextlib.ExitStack() as stack:
        if args.sitl:
            binary = Path(args.sitl)
            defaults = (
                [Path(f) for f in args.defaults.split(",")]
                if args.defaults
                else default_params_for(binary, args.model)
            )
            port = free_udp_port()
            command = sitl_command(
                binary,
                args.model,
                mission_home(inputs.mission),
                speedup=args.speedup,
                defaults=defaults,
                serial0=f"udpclient:127.0.0.1:{port}",
            )
            say("starting " + " ".join(command))
            sitl = stack.enter_context(SitlProcess(command))
            connection = f"udpin:127.0.0.1:{port}"
            source = f"ArduPilot SITL {binary.name} --model {args.model}, speed-up {args.speedup:g}"
        else:
            sitl = None
            connection = args.connection
            source = f"the vehicle on {connection}"
        try:
            _, log = upload_and_fly(
                connection,
                inputs.mission,
                time_limit_s=limit,
                position_hz=position_rate_hz(speed),
                heartbeat_timeout_s=args.heartbeat_timeout,
                progress=say,
                set_params=args.set_params,
            )
        except LinkError as exc:
            if sitl is not None and not sitl.alive:
                raise LinkError(
                    f"{exc}; SITL exited with code {sitl.returncode}:\n{sitl.log_tail()}"
                ) from None
            raise
    track = log.track(inputs.area.from_lonlat_xy)
    _, text, written = finish_flight(
        inputs,
        track,
        source=source,
        outputs=outputs,
        loss_threshold=args.loss_threshold,
        as_json=args.json,
    )
    print(text)
    if written:
        print("wrote " + ", ".join(str(p) for p in written))
    return 0 if log.completed else 1


if __name__ == "__main__":
    sys.exit(main())
