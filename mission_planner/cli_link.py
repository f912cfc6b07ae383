"""The ``upload``, ``download`` and ``clear`` subcommands, and the mission options of ``plan``.

``add_link_commands`` registers the three link subcommands on the main CLI's subparsers; each
sets ``func`` to a handler ``handler(args) -> int``. Errors are raised as MissionPlannerError
(the main CLI prints one line and exits 2); a read-back that differs from what was sent prints
every difference and returns 1. ``add_mission_options`` and ``missions_from_args`` give the
``plan`` command the vehicle/mission options and the path -> missions step.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable, Sequence
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any, TextIO

from mission_planner.defaults import DEFAULT_RESERVE
from mission_planner.errors import InvalidOption, MissionPlannerError, VehicleRejected
from mission_planner.fileio import write_atomic
from mission_planner.link import BACKENDS, connect
from mission_planner.link.params import check_parameters, parameter_lines
from mission_planner.link.types import (
    MissionClient,
    ProtocolTiming,
    UploadReport,
    VerificationFailed,
)
from mission_planner.mission import (
    END_ACTIONS,
    PROFILES,
    MissionItem,
    check_item_limit,
    mission_file_text,
    read_mission,
    write_mission_file,
)
from mission_planner.mission.files import items_waypoints_text, read_mission_safety
from mission_planner.mission.geofence import fence_from_items, rally_from_items, rally_items
from mission_planner.mission.mavlink_enums import MavMissionType
from mission_planner.mission.params import vehicle_parameters
from mission_planner.missions import MissionOptions

if TYPE_CHECKING:
    from mission_planner.geofence import FenceOptions

__all__ = [
    "add_link_commands",
    "add_mission_options",
    "clear_command",
    "download_command",
    "main",
    "mission_options",
    "upload_command",
]


# ------------------------------------------------------------------------ mission options


def add_mission_options(parser: argparse.ArgumentParser) -> None:
    """Vehicle and mission-item options for ``plan``.

    An option the parser already has (``plan`` owns ``--turn-radius`` and may own ``--speed``)
    is left as it is and read from the same ``args`` attribute.
    """
    group = parser.add_argument_group("mission")

    def add(*flags: str, **kw: Any) -> None:
        with contextlib.suppress(argparse.ArgumentError):  # the command defines it already
            group.add_argument(*flags, **kw)

    add(
        "--vehicle",
        choices=sorted(PROFILES),
        default="boat",
        help="ArduPilot vehicle the mission is for (default: boat)",
    )
    add(
        "--max-items",
        type=int,
        default=None,
        metavar="N",
        help="mission items the autopilot stores, home included "
        "(default 655, ArduPilot on 16 KB-storage boards; e.g. 1312)",
    )
    add(
        "--arc-tolerance",
        type=float,
        default=None,
        metavar="M",
        help="largest distance between a Dubins arc and its chords (default: a 60th of the "
        "swath, 0.1 to 1 m, a boat's at most a fifth of its shore margin)",
    )
    add(
        "--camera-trigger",
        type=float,
        default=None,
        metavar="M",
        help="trigger the camera every M metres on passes (DO_SET_CAM_TRIGG_DIST)",
    )
    add(
        "--pass-markers",
        action="store_true",
        help="a JUMP_TAG at each pass start and end (2 items a pass; ArduPilot 4.4+), so "
        "`simulate` and sitl_scripts can tell passes from turns (--camera-trigger marks them too)",
    )
    add(
        "--single-mission",
        action="store_true",
        help="one mission per vehicle or an error: refuse a survey over the item limit instead "
        "of flying it as sorties",
    )
    add(
        "--endurance",
        type=float,
        default=None,
        metavar="HOURS",
        help="how long one battery lasts at --speed (default: boat 4 h, plane 1 h); every "
        "sortie, out and back included, fits it less --reserve",
    )
    add(
        "--reserve",
        type=float,
        default=DEFAULT_RESERVE,
        metavar="F",
        help=f"share of the endurance held back (default {DEFAULT_RESERVE:g})",
    )
    add(
        "--max-length",
        type=float,
        default=None,
        metavar="M",
        help="longest sortie in metres, if shorter than the endurance allows",
    )
    add(
        "--altitude",
        type=float,
        default=None,
        metavar="M",
        help="plane survey altitude above home (default 100 m)",
    )
    add(
        "--speed",
        type=float,
        default=None,
        metavar="M/S",
        help="survey speed (default: boat 2 m/s ground speed, plane 18 m/s airspeed)",
    )
    add(
        "--acceptance-radius",
        type=float,
        default=None,
        metavar="M",
        help="waypoint acceptance radius (default: boat 2 m, plane 10 m)",
    )
    add(
        "--end",
        choices=END_ACTIONS,
        default=None,
        help="after the survey: rtl, hold where it ends (the launch point unless --finish "
        "anywhere), or land (plane); default: boat rtl (hold with --finish anywhere), plane land",
    )
    add(
        "--land-heading",
        type=float,
        default=None,
        metavar="DEG",
        help="plane landing direction, compass degrees (default: straight in)",
    )


def mission_options(args: argparse.Namespace) -> MissionOptions:
    """The mission options in ``args`` (from :func:`add_mission_options`) as the library's
    value, so the library, not argparse, decides what they mean."""
    return MissionOptions(
        vehicle=args.vehicle,
        max_items=args.max_items,
        arc_tolerance_m=args.arc_tolerance,
        camera_trigger_m=args.camera_trigger,
        pass_markers=getattr(args, "pass_markers", False),
        single_mission=args.single_mission,
        max_length_m=args.max_length,
        endurance_h=args.endurance,
        reserve=args.reserve,
        launches=getattr(args, "launches", None),
        altitude_m=args.altitude,
        speed_m_s=args.speed,
        acceptance_radius_m=args.acceptance_radius,
        end=args.end,
        land_heading_deg=args.land_heading,
        turn_radius_m=getattr(args, "turn_radius", None),
        geofence=_geofence_options(args),
    )


def _geofence_options(args: argparse.Namespace) -> FenceOptions | None:
    """The ``plan`` command's fence options; None where there are none (``--no-geofence``,
    or a command without them)."""
    if getattr(args, "no_geofence", True):
        return None
    from mission_planner.geofence import FenceOptions

    return FenceOptions(
        args.fence_margin,
        args.fence_points,
        args.rally_points,
        recut=not args.no_fence_recut,
        sd_fence_kb=args.fence_sd_kb,
    )


# ------------------------------------------------------------------------ link commands


def _add_link_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--connection",
        required=True,
        help="udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT or a serial device",
    )
    p.add_argument("--baud", type=int, default=None, help="serial baud rate (default 57600)")
    p.add_argument(
        "--backend",
        choices=sorted(BACKENDS),
        default="pymavlink",
        help="MAVLink library (default pymavlink; mavsdk needs the mavsdk extra)",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=120.0,
        metavar="S",
        help="give up on the whole operation after S seconds (default 120)",
    )
    p.add_argument(
        "--heartbeat-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="wait this long for the autopilot's heartbeat (default 10)",
    )
    p.add_argument(
        "--retry",
        type=float,
        default=1.5,
        metavar="S",
        help="resend MISSION_COUNT and other requests after S seconds (default 1.5)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=5,
        metavar="N",
        help="resend MISSION_COUNT (and other requests) up to N times (default 5)",
    )
    p.add_argument(
        "--item-retry",
        type=float,
        default=0.5,
        metavar="S",
        help="re-request an item while reading back after S seconds (default 0.5)",
    )
    p.add_argument(
        "--idle-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="fail when the vehicle is silent this long mid-transfer (default 10)",
    )
    p.add_argument(
        "--target-system",
        type=int,
        default=None,
        metavar="ID",
        help="talk to the autopilot with this system id (default: the first seen)",
    )
    p.add_argument(
        "-q", "--quiet", action="store_true", default=argparse.SUPPRESS, help="no progress output"
    )


def add_link_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``upload``, ``download`` and ``clear`` (each sets ``func``)."""
    up = subparsers.add_parser(
        "upload",
        help="put a mission file on the vehicle and verify it by reading it back",
        description="Upload a .plan, .waypoints or .geojson mission, then download it again "
        "and compare item by item; any real difference fails the upload (exit 1).",
    )
    up.add_argument("file", help="mission file (.plan, .waypoints, .geojson)")
    _add_link_options(up)
    up.add_argument(
        "--max-items",
        type=int,
        default=None,
        metavar="N",
        help="refuse before sending when the file has more items (default: send, and let the "
        "vehicle say how many it stores)",
    )
    up.add_argument("--no-verify", action="store_true", help="skip the read-back comparison")
    params = up.add_mutually_exclusive_group()
    params.add_argument(
        "--set-params",
        action="store_true",
        help="set the vehicle parameters the mission relies on where they are wrong (e.g. "
        "ArduPlane's RTL_AUTOLAND to 2 for a mission with DO_LAND_START), verified by read-back",
    )
    params.add_argument(
        "--no-param-check",
        action="store_true",
        help="do not read the parameters the mission relies on (they are still listed)",
    )
    up.add_argument(
        "--any-vehicle",
        action="store_true",
        help="send even if the vehicle type differs from the one planned for",
    )
    up.add_argument(
        "--no-fence",
        action="store_true",
        help="leave the vehicle's fence as it is (default: send the fence the .plan carries, "
        "or <stem>.fence.waypoints / fence.waypoints beside the mission file)",
    )
    up.add_argument(
        "--no-rally", action="store_true", help="leave the vehicle's rally points as they are"
    )
    up.set_defaults(func=upload_command)

    down = subparsers.add_parser("download", help="read the vehicle's mission into a file")
    _add_link_options(down)
    down.add_argument("--out", required=True, help="file to write (.plan, .waypoints, .geojson)")
    down.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    _add_type_option(down, "mission", "what to read: fence and rally as .waypoints, all as .plan")
    down.set_defaults(func=download_command)

    clear = subparsers.add_parser("clear", help="delete the mission (fence, rally) on the vehicle")
    _add_link_options(clear)
    _add_type_option(clear, "mission", "what to delete")
    clear.set_defaults(func=clear_command)


#: MAV_MISSION_TYPE of each ``--type``.
MISSION_TYPES = {
    "mission": MavMissionType.MISSION,
    "fence": MavMissionType.FENCE,
    "rally": MavMissionType.RALLY,
    "all": MavMissionType.ALL,
}


def _add_type_option(p: argparse.ArgumentParser, default: str, why: str) -> None:
    p.add_argument(
        "--type", choices=tuple(MISSION_TYPES), default=default, help=f"{why} (default {default})"
    )


def _timing(args: argparse.Namespace) -> ProtocolTiming:
    return ProtocolTiming(
        heartbeat_timeout_s=args.heartbeat_timeout,
        retry_s=args.retry,
        retries=args.retries,
        item_retry_s=args.item_retry,
        idle_timeout_s=args.idle_timeout,
    )


def _progress(args: argparse.Namespace, stream: TextIO) -> Callable[[str, int, int], None] | None:
    if getattr(args, "quiet", False):
        return None
    last: dict[str, int] = {}
    live = bool(getattr(stream, "isatty", lambda: False)())  # a log gets the last count only

    def show(phase: str, done: int, total: int) -> None:
        step = max(1, total // 50)
        if done == total or (live and done - last.get(phase, -step) >= step):
            last[phase] = done
            end = "\n" if done == total else ""
            print(f"\r{phase}: {done}/{total} items", end=end, file=stream, flush=True)

    return show


def _say(args: argparse.Namespace, text: str) -> None:
    print(text, file=sys.stdout, flush=True)


def upload_command(args: argparse.Namespace) -> int:
    """Upload a mission file; 0 when the vehicle holds exactly the mission, 1 when it differs."""
    mission = read_mission(args.file)
    if args.max_items is not None:
        check_item_limit(len(mission.items), args.max_items, limit_name="--max-items")
    needs = vehicle_parameters(mission)
    net = _safety_net_files(args)
    with _connect(args) as client:
        if (net[0] or net[1]) and getattr(client, "upload_items", None) is None:
            raise InvalidOption(  # before the mission goes up, not after
                f"the {client.backend} backend does not send fences or rally points: use "
                "--backend pymavlink, or --no-fence --no-rally"
            )
        try:
            report = client.upload(
                mission,
                timeout_s=args.timeout,
                progress=_progress(args, sys.stderr),
                verify=not args.no_verify,
                check_vehicle=not args.any_vehicle,
            )
        except VerificationFailed as err:
            print(f"upload FAILED verification: {err}", file=sys.stderr)
            for line in err.report.differences:
                print(f"  {line}", file=sys.stderr)
            return 1
        if args.no_param_check:
            lines = [
                f"vehicle parameter: the mission needs {r.name} {r.wanted} ({r.why})" for r in needs
            ]
        else:
            lines = parameter_lines(check_parameters(client, needs, set_params=args.set_params))
        _say(args, _summary(report, args.connection))
        for line in lines:
            _say(args, line)
        return _upload_safety_net(args, client, net)


def _safety_net_files(
    args: argparse.Namespace,
) -> tuple[list[MissionItem], list[MissionItem], dict[str, str]]:
    """The fence and rally items to send with the mission (empty where skipped or absent),
    and the files they came from."""
    fence, rally, where = read_mission_safety(args.file)
    return (
        [] if args.no_fence else fence.mission_items(),
        [] if args.no_rally else rally_items(rally),
        where,
    )


def _upload_safety_net(
    args: argparse.Namespace,
    client: MissionClient,
    net: tuple[list[MissionItem], list[MissionItem], dict[str, str]],
) -> int:
    """Send the fence, then the rally points, each verified; a refusal is an error of its own
    (the mission is already reported, and stays on the vehicle)."""
    fence, rally, where = net
    if not fence and not rally:
        if not (args.no_fence and args.no_rally):
            _say(args, "no fence or rally points to send with this mission")
        return 0
    send = client.upload_items  # type: ignore[attr-defined]  # checked before the mission
    for name, items, mission_type in (
        ("fence", fence, MavMissionType.FENCE),
        ("rally", rally, MavMissionType.RALLY),
    ):
        if not items:
            continue
        try:
            report = send(items, mission_type, timeout_s=args.timeout, verify=not args.no_verify)
        except (VehicleRejected, VerificationFailed) as err:
            print(
                f"{name} upload FAILED (the mission above is on the vehicle): {err}",
                file=sys.stderr,
            )
            return 1
        checked = "verified by read-back" if report.verified else "NOT verified (--no-verify)"
        count = f"{report.items} item{'' if report.items == 1 else 's'}"
        _say(args, f"uploaded the {name} from {where[name]}: {count}, {checked}")
    return 0


def _summary(report: UploadReport, where: str) -> str:
    text = (
        f"uploaded {report.items} items to {where} in {report.transfer_s:.1f} s "
        f"(ack {report.ack}, {report.retransmissions} items re-sent, backend {report.backend})"
    )
    if report.verified:
        text += f"; verified by read-back in {report.verify_s:.1f} s: the vehicle holds the mission"
        if report.notes:
            text += " (tolerated: " + "; ".join(report.notes) + ")"
    else:
        text += "; NOT verified (--no-verify)"
    return text


def _connect(args: argparse.Namespace) -> MissionClient:
    """The link the command's connection options describe."""
    return connect(
        args.connection,
        backend=args.backend,
        baud=args.baud,
        timing=_timing(args),
        target_system=args.target_system,
    )


def download_command(args: argparse.Namespace) -> int:
    """Read the vehicle's mission (fence, rally, all) and write it to ``--out`` (never over a
    file unasked): a fence or rally as .waypoints, all three as a .plan."""
    out = FsPath(args.out)
    if out.exists() and not args.overwrite:
        raise InvalidOption(f"{args.out} exists; pass --overwrite to replace it")
    suffix = out.suffix.lower()
    if args.type in ("fence", "rally") and suffix not in (".waypoints", ".txt"):
        raise InvalidOption(f"--type {args.type} is written as .waypoints, not {suffix!r}")
    if args.type == "all" and suffix != ".plan":
        raise InvalidOption(
            f"--type all is written as a .plan (mission, fence, rally), not {suffix!r}"
        )
    with _connect(args) as client:
        if args.type in ("fence", "rally"):
            items = _download_kept(client, MISSION_TYPES[args.type], args.timeout)
            write_atomic(out, items_waypoints_text(items))
            _say(args, f"downloaded {len(items)} {args.type} items from {args.connection} to {out}")
            return 0
        mission = client.download(timeout_s=args.timeout, progress=_progress(args, sys.stderr))
        if args.type == "all":
            fence_items = _download_kept(client, MavMissionType.FENCE, args.timeout)
            fence = fence_from_items(fence_items, "the vehicle's fence")
            rally_items = _download_kept(client, MavMissionType.RALLY, args.timeout)
            rally = rally_from_items(rally_items, "its rally points")
            write_atomic(out, mission_file_text(mission, ".plan", fence, rally))
            _say(
                args,
                f"downloaded {len(mission.items)} mission items, {fence.item_count} fence items "
                f"and {len(rally)} rally points from {args.connection} to {out}",
            )
            return 0
    target = write_mission_file(mission, args.out)
    _say(args, f"downloaded {len(mission.items)} items from {args.connection} to {target}")
    return 0


def _download_kept(client: MissionClient, mission_type: int, timeout_s: float) -> list[MissionItem]:
    read = getattr(client, "download_items", None)
    if read is None:
        raise InvalidOption(f"the {client.backend} backend does not read fences or rally points")
    return read(mission_type, timeout_s=timeout_s)


def clear_command(args: argparse.Namespace) -> int:
    """Delete the vehicle's mission, fence, rally points or all three."""
    with _connect(args) as client:
        if args.type == "mission":
            client.clear(timeout_s=args.timeout)
        elif getattr(client, "upload_items", None) is None:
            raise InvalidOption(f"the {client.backend} backend clears only the mission")
        else:
            client.clear(timeout_s=args.timeout, mission_type=MISSION_TYPES[args.type])  # type: ignore[call-arg]
    what = {"all": "the mission, fence and rally points"}.get(args.type, f"the {args.type}")
    _say(args, f"cleared {what} on {args.connection}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """The link commands on their own: ``python -m mission_planner.cli_link upload ...``."""
    parser = argparse.ArgumentParser(prog="mission-planner", description=__doc__)
    add_link_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except MissionPlannerError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
