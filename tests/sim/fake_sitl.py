"""A stand-in for an ArduPilot SITL binary: the same command line, the flying mock behind it.

It accepts what ``sitl_scripts/fly_mission.py`` passes to ardurover/arduplane (``-w --model M
--home LAT,LON,ALT,HDG --speedup N --defaults A,B --serial0 udpclient:HOST:PORT --serial1 none
--serial2 none``; anything else, ``-S`` included, is an error), loads the parameter files into
the mock, and serves it sending to that UDP port until terminated, as SITL does. It starts up
as ArduPilot SITL was recorded doing: 1.2 s of "initialising" heartbeats (NO_SPACE "Only 0
items are supported" to an upload), then a boat that refuses AUTO for a second more, until
its EKF has a position.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mission_planner.sim.mock_autopilot import FlightSim, MockAutopilot, MockTiming

_VEHICLE = {"motorboat": "boat", "plane": "plane"}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("-w", action="store_true")
    ap.add_argument("--model", required=True, choices=sorted(_VEHICLE))
    ap.add_argument("--home", required=True)
    ap.add_argument("--speedup", type=float, required=True)
    ap.add_argument("--defaults", required=True)
    ap.add_argument("--serial0", required=True)
    ap.add_argument("--serial1", choices=["none"], required=True)  # no TCP 5762 on all interfaces
    ap.add_argument("--serial2", choices=["none"], required=True)  # nor 5763
    args = ap.parse_args()
    missing = [p for p in args.defaults.split(",") if not Path(p).is_file()]
    if missing:
        print(f"fake SITL: no such defaults file {missing}", file=sys.stderr)
        return 1
    params = {}
    for name in args.defaults.split(","):
        for line in Path(name).read_text().splitlines():
            fields = line.split("#")[0].replace(",", " ").split()
            if len(fields) == 2:
                params[fields[0]] = float(fields[1])
    kind, _, where = args.serial0.partition(":")
    host, _, port = where.rpartition(":")
    if kind != "udpclient":
        print(f"fake SITL: --serial0 {args.serial0} is not udpclient:HOST:PORT", file=sys.stderr)
        return 1
    lat, lon, alt, _heading = (float(v) for v in args.home.split(","))
    mock = MockAutopilot(
        _VEHICLE[args.model],
        udp_port=0,
        tcp_port=None,
        udp_out=(host, int(port)),
        home=(lat, lon, alt),
        flight=FlightSim(
            speedup=args.speedup, position_hz=2.0, position_after_s=2.5 * args.speedup
        ),
        params=params,
        timing=MockTiming(boot_s=1.2, heartbeat_s=0.4),
    )
    print(f"fake SITL {args.model} at {args.home}, sending to {host}:{port}", flush=True)
    try:
        mock.serve_forever()
    finally:
        mock.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
