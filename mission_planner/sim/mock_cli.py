"""The mock autopilot's command line: ``python -m mission_planner.sim.mock_autopilot``.

Listens on loopback (or ``--host``) until Ctrl-C, with the faults, timing, parameters and
flight the options give (see :class:`~mission_planner.sim.mock_autopilot.MockAutopilot`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import replace

from mission_planner.sim.mock_autopilot import VEHICLES, Faults, MockAutopilot, MockTiming
from mission_planner.sim.mock_flight import FlightSim

__all__ = ["main"]


def _parse_host_port(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit():
        raise argparse.ArgumentTypeError(f"expected HOST:PORT, got {text!r}")
    return host, int(port)


def _parse_home(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"expected LAT,LON[,ALT], got {text!r}")
    vals = [float(v) for v in parts]
    return (vals[0], vals[1], vals[2] if len(vals) == 3 else 0.0)


def _parse_param(text: str) -> tuple[str, float]:
    name, _, value = text.partition("=")
    try:
        return name.strip().upper(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}") from None


def main(argv: Sequence[str] | None = None) -> int:
    """Run a mock autopilot until Ctrl-C."""
    ap = argparse.ArgumentParser(
        prog="python -m mission_planner.sim.mock_autopilot",
        description="A mock ArduPilot boat or plane speaking the MAVLink mission protocol.",
    )
    ap.add_argument("--vehicle", choices=sorted(VEHICLES), default="boat")
    ap.add_argument("--host", default="127.0.0.1", help="address to listen on")
    ap.add_argument("--port", type=int, default=14550, help="UDP port to listen on (0: any)")
    ap.add_argument("--tcp-port", type=int, default=None, help="also accept TCP on this port")
    ap.add_argument(
        "--udp-out",
        type=_parse_host_port,
        default=None,
        metavar="HOST:PORT",
        help="also send to a GCS listening there (udpin)",
    )
    ap.add_argument("--max-items", type=int, default=655)
    ap.add_argument("--request-int", action="store_true", help="ask with MISSION_REQUEST_INT")
    ap.add_argument("--home", type=_parse_home, default=(45.0, 10.0, 200.0), metavar="LAT,LON,ALT")
    ap.add_argument("--drop", type=float, default=0.0, help="packet loss each way, 0..1")
    ap.add_argument("--duplicate", type=float, default=0.0)
    ap.add_argument("--delay", type=float, default=0.0, help="seconds added to every reply")
    ap.add_argument("--jitter", type=float, default=0.0, help="random extra seconds per reply")
    ap.add_argument("--reorder", type=float, default=0.0)
    ap.add_argument(
        "--reboot-after",
        type=int,
        default=None,
        metavar="N",
        help="reboot once N items of an upload are stored",
    )
    ap.add_argument("--rerequest", type=float, default=1.0, help="re-request after (s)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--fly",
        action="store_true",
        help="fly the stored mission when armed in AUTO (place --home at the mission's home)",
    )
    ap.add_argument("--speedup", type=float, default=1.0, help="simulated time per wall second")
    ap.add_argument(
        "--position-hz", type=float, default=4.0, help="GLOBAL_POSITION_INT per simulated second"
    )
    ap.add_argument(
        "--param",
        type=_parse_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a vehicle parameter (repeatable), e.g. RTL_AUTOLAND=2 for a plane that lands",
    )
    ap.add_argument(
        "--boot-s",
        type=float,
        default=0.0,
        metavar="S",
        help="initialise for S seconds first, as SITL does (NO_SPACE 'Only 0 items')",
    )
    args = ap.parse_args(argv)
    faults = Faults(
        drop_in=args.drop,
        drop_out=args.drop,
        duplicate=args.duplicate,
        delay_s=args.delay,
        jitter_s=args.jitter,
        reorder=args.reorder,
        reboot_after_items=args.reboot_after,
    )
    mock = MockAutopilot(
        args.vehicle,
        host=args.host,
        udp_port=args.port,
        tcp_port=args.tcp_port,
        udp_out=args.udp_out,
        max_items=args.max_items,
        request_int=args.request_int,
        home=args.home,
        faults=faults,
        timing=replace(MockTiming(), rerequest_s=args.rerequest, boot_s=args.boot_s),
        seed=args.seed,
        flight=FlightSim(speedup=args.speedup, position_hz=args.position_hz) if args.fly else None,
        params=dict(args.param),
    )
    where = f"udp {args.host}:{mock.udp_port}"
    if args.tcp_port is not None:
        where += f", tcp {args.host}:{mock.tcp_port}"
    print(f"mock {mock.firmware} ({args.vehicle}) on {where}; Ctrl-C stops", file=sys.stderr)
    try:
        mock.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        mock.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
